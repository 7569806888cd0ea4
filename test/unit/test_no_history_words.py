"""The shipped files speak of the package, not of how it was made.

Walks the shipped tree (README, changelog, docs, models, config, launch, src, scripts, test,
include, msg, CMakeLists.txt, package.xml) and fails naming file:line for every development-history
phrase: a work session's number, "lead, session N", an issue number or "the ... issue", a CI run,
"this machine", "the previous commit", and the merge markers of the README (HTML comments on a line
of their own) and of CMakeLists.txt (``# == ... ==``). Build outputs, the virtualenv, binary files
and model weights are skipped. The patterns are narrow on purpose: "mislead", "leader", "lead time"
or a prediction's lead, "issue a command" and a CI log are ordinary words.
"""
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SHIPPED = ["README.md", "CHANGELOG.rst", "CMakeLists.txt", "package.xml",
           "docs", "models", "config", "launch", "src", "scripts", "test", "include", "msg"]
SKIP_DIRS = {".git", ".ws", ".venv", "build", "devel", "install", "__pycache__", ".pytest_cache",
             "artifacts", "node_modules"}
SKIP_SUFFIXES = {".pt", ".pth", ".onnx", ".bin", ".ckpt", ".safetensors", ".npz", ".npy", ".bag",
                 ".png", ".jpg", ".jpeg", ".gif", ".pdf", ".so", ".o", ".a", ".pyc", ".gz", ".zip"}
# This file spells the patterns out in its examples; every other file is checked.
SELF = Path(__file__).resolve()

PATTERNS = [
    ("a work session", re.compile(r"\bsessions?[ -]?\d+", re.I)),
    ("lead of a session", re.compile(r"\blead\s*,\s*session\b|\(lead\)|\blead session\b", re.I)),
    ("a development helper", re.compile(r"\bhelper[ -](session|engineer|agent|run)s?\b", re.I)),
    ("an issue number", re.compile(r"\bissues?\s*#?\d+|\bissue-\d+|#\d+\b(?=.*\bissue)", re.I)),
    ("an issue", re.compile(r"\b(the|this|see|per) (([\w-]+ ){0,2})issue('s)?\b(?! a\b)", re.I)),
    ("a CI run", re.compile(r"\bCI runs?\b|\bin CI\b|\bCI (saw|failed|flaked)\b")),
    ("this machine", re.compile(r"\bthis (machine|sandbox|session)\b", re.I)),
    ("a commit of the history", re.compile(r"\b(the )?(previous|earlier|last) commit\b", re.I)),
]
# scripts/param_tables' own markers (a generated parameter table) are not merge markers.
MARKDOWN_MARKER = re.compile(r"^\s*<!--(?!\s*parameters (begin|end)\b)\s*[\w .:+()-]*\s*-->\s*$")
CMAKE_MARKER = re.compile(r"^\s*#\s*==.*==\s*$")


def problems(text, name="file.txt"):
    """(line number, what, line) of every history phrase or merge marker in ``text``."""
    markdown, cmake = name.endswith((".md", ".rst")), name == "CMakeLists.txt" or name.endswith(".cmake")
    found = []
    for number, line in enumerate(text.splitlines(), 1):
        for what, pattern in PATTERNS:
            if pattern.search(line):
                found.append((number, what, line.strip()))
        if markdown and MARKDOWN_MARKER.match(line):
            found.append((number, "an HTML merge marker", line.strip()))
        if cmake and CMAKE_MARKER.match(line):
            found.append((number, "a CMake merge marker", line.strip()))
    return found


def shipped_files():
    for entry in SHIPPED:
        path = REPO / entry
        if path.is_file():
            yield path
        elif path.is_dir():
            for child in sorted(path.rglob("*")):
                parts = set(child.relative_to(REPO).parts)
                if child.is_file() and not parts & SKIP_DIRS and not any(p.endswith(".egg-info") for p in parts) \
                        and child.suffix.lower() not in SKIP_SUFFIXES and child.resolve() != SELF:
                    yield child


def read_text(path):
    """The file's text, or None for a binary file (a NUL byte, or not UTF-8)."""
    data = path.read_bytes()
    if b"\0" in data[:8192]:
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return None


@pytest.mark.parametrize("text", [
    "Measured here (lead, session 8: images stamped at their pose)",
    "the session-11 detector weights",
    "what failed a session-11 CI run",
    "(lead) the shipped defaults",
    "the figures of issue 4",
    "the targets of the simulator issue",
    "see the issue for the targets",
    "the real-stack issue's section",
    "a run in CI once came up late",
    "differs from this machine's byte order",
    "as the previous commit did",
    "measured by the helper session",
])
def test_history_phrases_are_found(text):
    assert problems(text), text


@pytest.mark.parametrize("text", [
    "do not mislead the pilot",
    "the leader of the group",
    "lead time of the tracks",
    "lead = how much older the tracks are than the map",
    "predicted_cells against a brute-force disc sweep (lead, uncertainty, empty input)",
    "a rospy session of the node",
    "issue a command to the FCU",
    "so that a CI log's tail says why",
    "the host's byte order",
    "a helper function that converts a grid",
    "<!-- frames -->",
])
def test_ordinary_words_are_not_found(text):
    assert problems(text) == [], text


def test_merge_markers_are_found_where_they_are_markers():
    assert problems("text\n<!-- landing_commander -->\nmore", "README.md")
    assert problems("# == temporal octomap (C++) ==", "CMakeLists.txt")
    assert problems("  <!-- frames -->", "safety_pipeline.launch") == []   # a launch file's comment
    assert problems("# == 2. the shared bags ==", "bench.py") == []       # a section heading in code


def test_shipped_files_carry_no_development_history():
    checked, found = 0, []
    for path in shipped_files():
        text = read_text(path)
        if text is None:
            continue
        checked += 1
        relative = path.relative_to(REPO).as_posix()
        found += [f"{relative}:{number}: {what}: {line}" for number, what, line in problems(text, path.name)]
    assert checked > 100, f"only {checked} files checked: is the tree there?"
    assert not found, "development history in shipped files:\n" + "\n".join(found)
