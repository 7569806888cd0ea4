"""param_tables: each node's config YAML and documentation table, written from its declaration.

A Python node declares its parameters once, as ``PARAMS`` in ``nodes/NODE.py`` (``Param``); the
C++ temporal_octomap prints its table as JSON (``temporal_octomap --print-parameters``). From
that declaration this tool writes ``config/NODE.yaml`` (every parameter with its default, its doc
as a comment) and the tables between ``<!-- parameters begin -->`` and ``<!-- parameters end -->``
in ``docs/nodes/*.md``. A begin marker may name the node and group it lists
(``<!-- parameters begin landing_commander: Predicted occupancy -->``); without, the page's node
and all its groups. ``--check`` writes nothing and exits 1 naming every file that differs.
"""
import argparse
import importlib
import json
import re
import subprocess
import sys
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[3]
PYTHON_NODES = ("evaluator", "landing_commander", "mavros_bridge", "message_validator", "mission_driver",
                "mission_monitor", "people_tracker", "point_cloud_generator", "pose_tf", "sim_world",
                "static_transform", "vehicle_emulator")
CPP_NODES = ("temporal_octomap",)
MARKERS = re.compile(r"(<!-- parameters begin ?(?P<spec>[^>]*?) ?-->\n)(?P<body>.*?)(<!-- parameters end -->)",
                     re.DOTALL)
KIND_NAMES = {object: "any"}
COMMENT_COLUMN = 30


def python_rows(node):
    """The declaration of a Python node as rows (dicts with the keys of ``Param``)."""
    module = importlib.import_module(f"safety_pipeline.nodes.{node}")
    return [dict(name=p.name, default=p.default, kind=KIND_NAMES.get(p.kind, p.kind.__name__), doc=p.doc,
                 expectation=p.expectation, aliases=[a.name for a in p.aliases], group=p.group,
                 in_config=p.in_config, default_note=p.default_note) for p in module.PARAMS]


def cpp_rows(node):
    """The declaration printed by the C++ node's ``--print-parameters`` (found with catkin_find)."""
    binary = subprocess.run(["catkin_find", "--first-only", "safety_pipeline", node], capture_output=True, text=True,
                            check=True).stdout.split()[0]
    dumped = json.loads(subprocess.run([binary, "--print-parameters"], capture_output=True, text=True,
                                       check=True, timeout=30).stdout)
    return [dict(dict(expectation="", aliases=[], group="", in_config=True, default_note=""), **row)
            for row in dumped]


def rows_of(node):
    return cpp_rows(node) if node in CPP_NODES else python_rows(node)


def by_group(rows):
    """(group, rows) in the order the groups first appear."""
    groups = {}
    for row in rows:
        groups.setdefault(row["group"], []).append(row)
    return list(groups.items())


def yaml_value(value):
    return yaml.safe_dump({"v": value}, default_flow_style=True, sort_keys=False, width=10 ** 6).strip()[4:-1]


def plain(text):
    return text.replace("`", "")


def meaning(row):
    text = row["doc"] + (f" ({row['expectation']})" if row["expectation"] else "")
    if row["aliases"]:
        text += ("; older name " if len(row["aliases"]) == 1 else "; older names ") + ", ".join(
            f"`{a}`" for a in row["aliases"])
    return text


def config_text(node, rows):
    lines = [f"# {node} parameters, each with its default (docs/nodes/{node}.md). Written by",
             "# scripts/param_tables from the declaration in the node's source: change it there."]
    for group, members in by_group(rows):
        if group:
            lines.append(f"# {group}")
        for row in members:
            setting = f"{row['name']}: {yaml_value(row['default'])}"
            comment = plain(meaning(row))
            if not row["in_config"]:
                setting, comment = "# " + setting, comment + f"; default: {plain(row['default_note'])}"
            lines.append(f"{setting.ljust(COMMENT_COLUMN - 2)}  # {comment}")
    return "\n".join(lines) + "\n"


def table_default(row):
    if not row["in_config"]:
        return row["default_note"]
    value = row["default"]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"`{yaml_value(value)}`"
    return repr(value)


def table_text(rows, headings):
    parts = []
    for group, members in by_group(rows):
        if headings and group:
            parts.append(f"{group}:\n")
        parts.append("| name | type | default | meaning |\n|---|---|---|---|\n" + "".join(
            f"| `{r['name']}` | {r['kind']} | {table_default(r)} | {meaning(r)} |\n" for r in members))
    return "\n".join(parts)


def docs_text(page, text, rows_cache):
    def body(match):
        spec = match.group("spec").strip() or page
        node, _, group = (part.strip() for part in spec.partition(":"))
        rows = [r for r in rows_cache(node) if not group or r["group"] == group]
        return match.group(1) + "\n" + table_text(rows, headings=not group) + "\n" + match.group(4)

    return MARKERS.sub(body, text)


def expected_files():
    """{path: text} of every generated config YAML and of every documentation page with markers."""
    cache = {}

    def rows_cache(node):
        if node not in cache:
            cache[node] = rows_of(node)
        return cache[node]

    files = {REPO / "config" / f"{node}.yaml": config_text(node, rows_cache(node))
             for node in PYTHON_NODES + CPP_NODES}
    for page in sorted((REPO / "docs" / "nodes").glob("*.md")):
        text = page.read_text()
        if MARKERS.search(text):
            files[page] = docs_text(page.stem, text, rows_cache)
    return files


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 naming every file that differs")
    args = parser.parse_args(argv)
    differing = []
    for path, text in expected_files().items():
        if not path.exists() or path.read_text() != text:
            differing.append(path)
            if not args.check:
                path.write_text(text)
    for path in differing:
        print(f"{path.relative_to(REPO)}: {'differs from' if args.check else 'written from'} the declaration")
    return 1 if args.check and differing else 0
