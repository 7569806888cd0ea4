"""run_scenarios: simulated landing missions, J at a time, each with its own ROS master
(docs/simulator.md: run_scenarios).

Every run is ``roslaunch -p PORT safety_pipeline mission.launch`` on a free master port with its own
UDP ports, ``ROS_HOME`` in the run's folder and sim time; the evaluator's and the mission monitor's
summaries become one row. A launch that fails, exits before the mission is over or runs past its
wall-clock limit is a failed run with its reason, never a missing row. Prints a Table III-like
table and the aggregate; writes the runs' JSON (``--json``) and the figures (``--plots``).

Scenarios and suites: ``config/scenarios/suites.yaml``. A scenario there may say ``expect: hold``
(no safe spot: success = the vehicle never landed) and add mission.launch args (``args``). Seed 0
is the scenario file as it is; seed s > 0 shifts its ground texture seed by s and its engage time
by s seconds and its walkers' ``wander`` seeds by s (the walkers are elsewhere when the commander
takes over).

A mission in a world with people whose camera never had one in its image (the mission monitor's
``people_seen``, ground truth projected through the camera) is ``not_exercised``: neither a
success nor a failure (its ``success`` is null), counted apart; a failed mission stays a failure.
"""
import argparse
import concurrent.futures
import functools
import json
import math
import os
import random
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml

PACKAGE = Path(__file__).resolve().parents[3]
SUITES = PACKAGE / "config" / "scenarios" / "suites.yaml"
MODULES = ("point_cloud_generator", "temporal_octomap", "landing_commander")
# Every row has a median and a p95 of each: the modules, and the detector's network and pair age
TIMINGS = MODULES + ("detector_network", "detector_pair_age")
# The paper's commander (method:=paper) against the default, which also avoids the tracked
# people's predicted paths (``--compare paper``; docs/nodes/people_tracker.md).
PAPER_COMPARISON = [("predict", {"predict": "true"}), ("paper", {"predict": "false"})]


def comparison(text):
    """``--compare`` -> [(variant label, extra mission.launch args)]: ``paper`` or ``NAME=V1,V2[,...]``
    (a mission.launch arg and two or more values); every run of the selection is repeated per variant."""
    if text == "paper":
        return PAPER_COMPARISON
    name, equals, values = text.partition("=")
    values = [v for v in values.split(",") if v]
    if not equals or not name or len(values) < 2 or len(set(values)) < len(values):
        raise argparse.ArgumentTypeError(f"{text!r}: give paper or NAME=V1,V2 (a mission.launch arg and two "
                                         "or more distinct values)")
    return [(f"{name}={v}", {name: v}) for v in values]


STARTUP_S = 60.0   # wall s allowed for the launch to come up, on top of the mission's own limit


@dataclass
class Scenario:
    name: str
    file: Path
    expect: str = "land"            # land | hold
    max_duration: float = 240.0     # sim s
    args: dict = field(default_factory=dict)


@dataclass
class Run:
    scenario: Scenario
    seed: int
    variant: str = ""
    args: dict = field(default_factory=dict)

    @property
    def label(self):
        return f"{self.scenario.name}{'/' + self.variant if self.variant else ''}#{self.seed}"


def load_catalogue(path=SUITES):
    """``({name: Scenario}, {suite: [names]})`` from the suites file."""
    document = yaml.safe_load(Path(path).read_text())
    scenarios = {}
    for name, entry in document["scenarios"].items():
        unknown = set(entry) - {"file", "expect", "max_duration", "args"}
        if unknown:
            raise ValueError(f"{path}: scenarios.{name}: unknown key {sorted(unknown)[0]!r}")
        if entry.get("expect", "land") not in ("land", "hold"):
            raise ValueError(f"{path}: scenarios.{name}.expect: land or hold, got {entry['expect']!r}")
        scenarios[name] = Scenario(name, Path(path).parent / entry["file"], entry.get("expect", "land"),
                                   float(entry.get("max_duration", 240.0)),
                                   {str(k): str(v) for k, v in entry.get("args", {}).items()})
    suites = document["suites"]
    for suite, names in suites.items():
        missing = [n for n in names if n not in scenarios]
        if missing:
            raise ValueError(f"{path}: suites.{suite}: unknown scenario {missing[0]!r}")
    return scenarios, suites


def resolve(names, suite, catalogue):
    """The scenarios of ``--scenario`` (a catalogue name or a file) and ``--suite``."""
    scenarios, suites = catalogue
    if suite is not None and suite not in suites:
        raise SystemExit(f"run_scenarios: unknown suite {suite!r} (known: {', '.join(suites)})")
    chosen = [scenarios[n] for n in suites[suite]] if suite else []
    for name in names:
        if name in scenarios:
            chosen.append(scenarios[name])
        elif Path(name).is_file():
            chosen.append(Scenario(Path(name).stem, Path(name).resolve()))
        else:
            raise SystemExit(f"run_scenarios: {name!r} is neither a scenario of {SUITES.name} nor a file")
    if not chosen:
        raise SystemExit("run_scenarios: nothing to run: give --scenario or --suite")
    return chosen


def seeded_scenario(scenario, seed, folder):
    """The scenario file of ``seed`` (seed 0: the file itself; else a shifted copy in ``folder``)."""
    if seed == 0 or scenario.file.suffix not in (".yaml", ".yml"):
        return scenario.file
    document = yaml.safe_load(scenario.file.read_text()) or {}
    if "sdf" in document and not Path(document["sdf"]).is_absolute():
        document["sdf"] = str((scenario.file.parent / document["sdf"]).resolve())
    document.setdefault("ground", {})["seed"] = document.get("ground", {}).get("seed", 0) + seed
    for walker in document.get("walkers") or []:
        if isinstance(walker, dict) and isinstance(walker.get("wander"), dict):
            walker["wander"]["seed"] = walker["wander"].get("seed", 0) + seed
    mission = document.get("mission")
    if mission and "engage_time" in mission:
        mission["engage_time"] = float(mission["engage_time"]) + seed
    out = Path(folder) / f"{scenario.name}_seed{seed}.yaml"
    out.write_text(yaml.safe_dump(document, sort_keys=False))
    return out


# Ports handed out by free_port in this process, never handed out twice.
_given_ports, _given_ports_lock = set(), threading.Lock()


def ephemeral_low():
    """The lowest of the kernel's ephemeral ports, where every node's XML-RPC server binds."""
    try:
        return int(Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return 32768


def free_port(kind=socket.SOCK_STREAM):
    """A port free now, below the ephemeral range and not handed out before: a port of that range,
    free when chosen, may be taken by another mission's node before the master or the bridge binds
    it (roslaunch then fails with 'port ... is already in use')."""
    low = ephemeral_low()
    first = min(10000, low // 2)
    rng = random.Random()
    for _ in range(1000):
        port = rng.randrange(first, low)
        with _given_ports_lock:
            if port in _given_ports:
                continue
            with socket.socket(socket.AF_INET, kind) as s:
                try:
                    s.bind(("127.0.0.1", port))
                except OSError:
                    continue
            _given_ports.add(port)
            return port
    raise RuntimeError(f"no free port in [{first}, {low}) after 1000 tries")


def _stop(process, folder, grace=20.0):
    """SIGINT the launch's process group (roslaunch shuts its nodes down), then SIGTERM, SIGKILL;
    then the same to every process left that names the mission's ``folder``: roslaunch starts the
    master and each node in a session of its own, and one interrupted while it starts them up
    exits before them (every one has its log folder, under ``folder``, in its command line)."""
    for sig, wait in ((signal.SIGINT, grace), (signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
        if process.poll() is not None:
            break
        try:
            os.killpg(process.pid, sig)
        except ProcessLookupError:
            break
        try:
            process.wait(wait)
        except subprocess.TimeoutExpired:
            pass
    marker = f"{Path(folder).resolve()}/".encode()
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        left = _processes_naming(marker)
        for pid in left:
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                pass
        deadline = time.monotonic() + 5.0
        while left and time.monotonic() < deadline:
            time.sleep(0.1)
            left = _processes_naming(marker)
        if not left:
            return


def _processes_naming(marker):
    """PIDs of the running processes (zombies left out) with ``marker`` (bytes) in their command line."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            if (entry / "stat").read_text().rsplit(")", 1)[1].split()[0] == "Z":
                continue
            if marker in (entry / "cmdline").read_bytes():
                found.append(int(entry.name))
        except (OSError, IndexError):
            continue
    return found


def _read_json(path):
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None


class Interrupted(Exception):
    """Ctrl-C: the campaign stops; no mission starts any more."""


# The launches of the local missions under way, so that Ctrl-C (seen by the main thread alone)
# shuts them down; after it no mission starts.
_running, _running_lock, _interrupted = set(), threading.Lock(), threading.Event()


def run_mission(run, folder, real_time_factor, extra_args, preexec_fn=None):
    """Fly one mission; returns its row (a failed row with ``reason`` when it did not finish).
    ``preexec_fn`` runs in roslaunch's process before it starts (ray_runner: die with the worker)."""
    folder = Path(folder).resolve()   # ROS_HOME and the summary paths must not depend on the cwd
    folder.mkdir(parents=True, exist_ok=True)
    for stale in ("evaluation.json", "monitor.json", "monitor.npz"):   # of an earlier run in this folder
        (folder / stale).unlink(missing_ok=True)
    master = free_port()
    args = {"scenario": str(seeded_scenario(run.scenario, run.seed, folder)),
            "real_time_factor": str(real_time_factor), "max_duration": str(run.scenario.max_duration),
            "summary_path": str(folder / "evaluation.json"), "monitor_path": str(folder / "monitor.json"),
            "gcs_port": str(free_port(socket.SOCK_DGRAM)), "vehicle_port": str(free_port(socket.SOCK_DGRAM))}
    args.update(run.scenario.args)
    args.update(run.args)
    args.update(extra_args)
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{master}", ROS_HOME=str(folder),
               ROS_LOG_DIR=str(folder / "log"))
    command = ["roslaunch", "-p", str(master), "safety_pipeline", "mission.launch"] + \
        [f"{k}:={v}" for k, v in args.items()]
    limit = run.scenario.max_duration / real_time_factor * 1.5 + STARTUP_S
    start = time.monotonic()
    reason = None
    with open(folder / "launch.log", "w") as log:
        log.write(" ".join(command) + "\n")
        log.flush()
        with _running_lock:
            if _interrupted.is_set():
                raise Interrupted()
            process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, env=env,
                                       start_new_session=True, preexec_fn=preexec_fn)
            _running.add((process, folder))
        try:
            process.wait(limit)
        except subprocess.TimeoutExpired:
            reason = f"wall-clock limit of {limit:.0f} s exceeded"
        finally:   # also when interrupted (Ctrl-C, a cancelled Ray task): roslaunch shuts its nodes down
            _stop(process, folder)
            with _running_lock:
                _running.discard((process, folder))
    return make_row(run, _read_json(folder / "evaluation.json"), _read_json(folder / "monitor.json"),
                    reason, process.returncode, time.monotonic() - start, folder)


def make_row(run, evaluation, monitor, reason, returncode, wall_s, folder):
    """One JSON row from the two summaries; a missing or unfinished mission is a failure with a reason."""
    row = {"scenario": run.scenario.name, "seed": run.seed, "variant": run.variant, "expect": run.scenario.expect,
           "landed": False, "success": False, "min_distance_m": None, "iou_final": None,
           "iou_observed_final": None, "valid_percentage": None, "land_points": None, "iou_mission_mean": None,
           "min_descent_distance_m": None, "reaction_s": None, "duration_s": None,
           "wall_s": round(wall_s, 1), "end": None, "reason": reason, "folder": str(folder),
           "people": None, "people_seen": None, "not_exercised": False}
    for module in TIMINGS:
        row[f"{module}_ms"] = row[f"{module}_p95_ms"] = None
    if monitor is None:
        row["reason"] = reason or f"launch ended (status {returncode}) before the mission monitor wrote its summary"
        return row
    row["end"] = monitor["end"]
    row["duration_s"] = monitor["end_time"]
    row["people"], row["people_seen"] = monitor.get("people"), monitor.get("people_seen")
    for module in TIMINGS:
        if module in monitor["timings"]:
            figures = monitor["timings"][module]
            row[f"{module}_ms"], row[f"{module}_p95_ms"] = figures["median_ms"], figures["p95_ms"]
    if monitor.get("intrusion"):
        row["reaction_s"] = monitor["intrusion"]["reaction_s"]
        row["intrusion"] = monitor["intrusion"]
    if evaluation is None:
        row["reason"] = reason or "the evaluator wrote no summary"
        return row
    for key in ("landed", "min_distance_m", "iou_final", "iou_observed_final", "valid_percentage", "land_points",
                "min_descent_distance_m"):
        row[key] = evaluation.get(key)
    row["iou_mission_mean"] = evaluation.get("iou_mean")
    if monitor["end"] not in ("touchdown", "timeout"):
        row["reason"] = reason or f"mission interrupted ({monitor['end']})"
    elif run.scenario.expect == "hold":
        row["success"] = not row["landed"] and monitor["end"] == "timeout"
        if not row["success"]:
            row["reason"] = "landed although the scenario expects a hold (no safe spot, no map)"
    else:
        row["success"] = bool(evaluation.get("success"))
        if not row["success"]:
            row["reason"] = (f"touchdown {row['min_distance_m']:.2f} m from a person" if row["landed"]
                             and row["min_distance_m"] is not None else
                             "did not land within max_duration" if not row["landed"] else "touchdown not safe")
    if run.scenario.args.get("intruder") and row["reaction_s"] is None and row["reason"] is None:
        row["success"] = False
        row["reason"] = "intruder: no intrusion or no reaction measured"
    if reason is not None:   # the runner had to stop the launch: never a success
        row["success"], row["reason"] = False, reason
    elif row["success"] and row["people"] and row["people_seen"] == 0:
        # the camera never had any of the world's people in its image: the mission tested nothing
        row["success"], row["not_exercised"] = None, True
        row["reason"] = f"not exercised: the camera saw none of the {row['people']} people"
    return row


def summarise(rows):
    """The aggregate over all rows (the figures of TARGETS)."""
    def values(key):
        return [r[key] for r in rows if r.get(key) is not None and math.isfinite(r[key])]
    mins, ious, valid, reactions = values("min_distance_m"), values("iou_final"), values("valid_percentage"), \
        values("reaction_s")
    observed = values("iou_observed_final")
    detector, detector_p95 = values("point_cloud_generator_ms"), values("point_cloud_generator_p95_ms")
    exercised = [r for r in rows if not r.get("not_exercised")]
    return {"runs": len(rows), "not_exercised": len(rows) - len(exercised),
            "success_rate": sum(bool(r["success"]) for r in exercised) / len(exercised) if exercised else None,
            "min_distance_m_min": min(mins) if mins else None,
            "iou_mean": statistics.fmean(ious) if ious else None,
            "iou_observed_mean": statistics.fmean(observed) if observed else None,
            "valid_percentage_mean": statistics.fmean(valid) if valid else None,
            "reaction_s_median": statistics.median(reactions) if reactions else None,
            # the detector's per-mission median and p95 (ms per stereo pair), over the missions
            "detector_ms_median": statistics.median(detector) if detector else None,
            "detector_ms_max": max(detector) if detector else None,
            "detector_p95_ms_median": statistics.median(detector_p95) if detector_p95 else None}


# The package's end-to-end targets for `--suite all --seeds 5` (at least 50 missions); the detector's
# per-mission median holds with two missions sharing two cores (--jobs 2).
TARGETS = (("runs", ">=", 50), ("success_rate", ">=", 0.98), ("min_distance_m_min", ">=", 2.0),
           ("iou_mean", ">=", 0.75), ("valid_percentage_mean", ">=", 99.0), ("reaction_s_median", "<=", 0.5),
           ("detector_ms_max", "<=", 150.0))


# Why a target is missed where the cause is known (docs/evaluation.md: IoU).
MISS_REASONS = {
    "iou_mean": "the grid keeps the whole surveyed extent while its cells expire after the temporal octomap's "
                "lifetime, so people seen earlier (or never) count as misses; iou_observed_mean is over the "
                "cells the map observed",
    "valid_percentage_mean": "walkers step into cells the map last saw free (the detector lags under load); "
                             "the candidates reach the edge of the inflation",
}


def check_targets(summary):
    """Per target of TARGETS: the target, the summary's value, met, by how much it is missed, and
    why where the cause is known."""
    out = {}
    for key, op, goal in TARGETS:
        value = summary.get(key)
        met = None if value is None else (value >= goal if op == ">=" else value <= goal)
        out[key] = {"target": f"{op} {goal}", "value": value, "met": met,
                    "missed_by": None if met is not False else abs(value - goal)}
        if met is False and key in MISS_REASONS:
            out[key]["why"] = MISS_REASONS[key]
    return out


def compare(rows, variants):
    """Per variant label, the aggregate of its rows plus the mean touchdown distance."""
    out = {}
    for label, _args in variants:
        mine = [r for r in rows if r["variant"] == label]
        distances = [r["min_distance_m"] for r in mine if r["min_distance_m"] is not None
                     and math.isfinite(r["min_distance_m"])]
        out[label] = dict(summarise(mine), min_distance_m_mean=statistics.fmean(distances) if distances else None)
    return out


def _fmt(value, digits=2):
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    return f"{value:.{digits}f}" if isinstance(value, float) else str(value)


def table(rows, summary):
    """Table III-like text: one line per run, then the aggregate."""
    head = (f"{'scenario':<22} {'seed':>4} {'success':>7} {'landed':>6} {'min dist m':>10} {'IoU':>5} {'IoU obs':>7} {'IoU avg':>7} "
            f"{'valid %':>7} {'points':>6} {'react s':>7} {'det ms':>6} {'map ms':>6} {'cmd ms':>6} "
            f"{'sim s':>6}  reason")
    lines = [head, "-" * len(head)]
    for r in rows:
        name = r["scenario"] + (f"/{r['variant']}" if r["variant"] else "") + (" (hold)" if r["expect"] == "hold"
                                                                              else "")
        success = "n/e" if r.get("not_exercised") else _fmt(r["success"])
        lines.append(f"{name:<22} {r['seed']:>4} {success:>7} {_fmt(r['landed']):>6} "
                     f"{_fmt(r['min_distance_m']):>10} {_fmt(r['iou_final']):>5} {_fmt(r['iou_observed_final']):>7} {_fmt(r['iou_mission_mean']):>7} "
                     f"{_fmt(r['valid_percentage'], 1):>7} "
                     f"{_fmt(r['land_points']):>6} {_fmt(r['reaction_s']):>7} "
                     f"{_fmt(r['point_cloud_generator_ms'], 1):>6} {_fmt(r['temporal_octomap_ms'], 1):>6} "
                     f"{_fmt(r['landing_commander_ms'], 1):>6} {_fmt(r['duration_s'], 0):>6}  {r['reason'] or ''}")
    s = summary
    lines.append("-" * len(head))
    lines.append(f"runs {s['runs']}, not exercised {s['not_exercised']}, "
                 f"success {_fmt(None if s['success_rate'] is None else 100 * s['success_rate'], 1)} %, "
                 f"min touchdown distance {_fmt(s['min_distance_m_min'])} m, mean final IoU {_fmt(s['iou_mean'])} (observed cells {_fmt(s['iou_observed_mean'])}), "
                 f"mean valid points {_fmt(s['valid_percentage_mean'], 1)} %, "
                 f"median reaction {_fmt(s['reaction_s_median'])} s")
    lines.append(f"detector per mission (ms per stereo pair): median {_fmt(s['detector_ms_median'], 1)} "
                 f"(largest {_fmt(s['detector_ms_max'], 1)}), p95 {_fmt(s['detector_p95_ms_median'], 1)} "
                 f"(median over the missions)")
    return "\n".join(lines)


class Progress:
    """A one-line progress bar on stderr (a line per change when stderr is not a terminal)."""

    def __init__(self, total):
        self.total, self.done, self.running, self.failed = total, 0, 0, 0
        self.lock = threading.Lock()
        self.tty = sys.stderr.isatty()

    def update(self, started=0, row=None):
        with self.lock:
            self.running += started
            if row is not None:
                self.running -= 1
                self.done += 1
                self.failed += row["success"] is False
            width = 30
            filled = int(width * self.done / self.total)
            text = (f"[{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} done, "
                    f"{self.running} running, {self.failed} failed")
            if row is not None:
                outcome = "not exercised" if row.get("not_exercised") else "ok" if row["success"] else "FAILED"
                text += f"  last: {row['scenario']}#{row['seed']} {outcome}"
            sys.stderr.write(("\r" + text + " " * 10) if self.tty else text + "\n")
            if self.tty and self.done == self.total:
                sys.stderr.write("\n")
            sys.stderr.flush()


def folder_name(index, run):
    return f"{index:03d}_{run.label.replace('/', '_').replace('#', '_')}"


def run_all(runs, jobs, root, real_time_factor, extra_args, progress):
    rows = [None] * len(runs)
    node = {"host": socket.gethostname(), "pid": os.getpid()}

    def one(i):
        progress.update(started=1)
        run = runs[i]
        try:
            rows[i] = run_mission(run, Path(root) / folder_name(i, run), real_time_factor, extra_args)
        except Exception as error:  # a runner fault is still a row, with its reason
            rows[i] = make_row(run, None, None, f"runner error: {error!r}", None, 0.0, root)
        rows[i].update(executor="local", node=node, attempts=1, lost=[])
        progress.update(row=rows[i])

    pool = concurrent.futures.ThreadPoolExecutor(max_workers=jobs)
    try:
        list(pool.map(one, range(len(runs))))
    except KeyboardInterrupt:
        # Ctrl-C reaches this thread only (each launch has its own session): start no more
        # missions and shut the running launches down, all at once.
        with _running_lock:
            _interrupted.set()
            running = list(_running)
        pool.shutdown(wait=False, cancel_futures=True)
        stoppers = [threading.Thread(target=_stop, args=launch) for launch in running]
        for stopper in stoppers:
            stopper.start()
        for stopper in stoppers:
            stopper.join()
        raise
    pool.shutdown()
    return rows


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="run_scenarios", description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", action="append", default=[], help="scenario name (suites.yaml) or file")
    parser.add_argument("--suite", help="a suite of suites.yaml (paper, all, ...)")
    parser.add_argument("--seeds", type=int, default=1, help="seeds per scenario, 0..N-1")
    parser.add_argument("--jobs", type=int, default=1, help="missions at a time")
    parser.add_argument("--json", type=Path, help="write the runs and the summary here")
    parser.add_argument("--plots", type=Path, help="write the figures into this folder")
    parser.add_argument("--real-time-factor", type=float, default=1.0, help="sim s per wall s of every mission")
    parser.add_argument("--arg", action="append", default=[], metavar="NAME:=VALUE",
                        help="extra mission.launch arg for every run (repeatable)")
    parser.add_argument("--compare", type=comparison, metavar="paper|NAME=V1,V2",
                        help="run every mission once per variant: paper (the paper's commander against the "
                             "default) or a mission.launch arg's values")
    parser.add_argument("--out", type=Path, help="keep every run's folder (logs, summaries) here")
    parser.add_argument("--ray", nargs="?", const="auto", metavar="ADDRESS",
                        help="run each mission as a task on a Ray cluster: auto (the cluster the local host joined, "
                             "the default), ray://HOST:10001, or local (start one here); --jobs is then unused")
    parser.add_argument("--cpus-per-mission", type=float, default=2.0,
                        help="Ray CPUs a mission takes (the detector and the renderer each want a core)")
    args = parser.parse_args(argv)
    if args.seeds < 1 or args.jobs < 1 or not 0 < args.real_time_factor <= 100 or args.cpus_per_mission <= 0:
        parser.error("--seeds and --jobs must be >= 1, --real-time-factor in (0, 100], --cpus-per-mission > 0")
    if any(":=" not in a for a in args.arg):
        parser.error("--arg takes NAME:=VALUE")
    return args


def main(argv=None):
    args = parse_args(argv)
    scenarios = resolve(args.scenario, args.suite, load_catalogue())
    variants = args.compare or [("", {})]
    runs = [Run(s, seed, label, dict(extra)) for s in scenarios for seed in range(args.seeds)
            for label, extra in variants]
    extra = dict(a.split(":=", 1) for a in args.arg)
    root = args.out or Path(tempfile.mkdtemp(prefix="run_scenarios_"))
    root.mkdir(parents=True, exist_ok=True)
    progress = Progress(len(runs))
    if args.ray:
        from safety_pipeline.tools import ray_runner
        try:
            cluster = ray_runner.connect(args.ray)
        except ray_runner.RayUnavailable as error:
            print(f"run_scenarios: {error}", file=sys.stderr)
            return 2
        print(f"run_scenarios: {len(runs)} missions on Ray ({args.ray}: {cluster}), {args.cpus_per_mission:g} CPUs "
              f"each, real time factor {args.real_time_factor}, folders in {root}", flush=True)
        fly = functools.partial(ray_runner.run_all, runs, [folder_name(i, run) for i, run in enumerate(runs)], root,
                                args.real_time_factor, extra, args.cpus_per_mission, args.out is not None, progress,
                                lambda run, reason: make_row(run, None, None, reason, None, 0.0, root))
    else:
        print(f"run_scenarios: {len(runs)} missions, {args.jobs} at a time, real time factor "
              f"{args.real_time_factor}, folders in {root}", flush=True)
        fly = functools.partial(run_all, runs, args.jobs, root, args.real_time_factor, extra, progress)
    try:
        rows = fly()
    except KeyboardInterrupt:
        print(f"\nrun_scenarios: interrupted: the running missions were stopped and no more started "
              f"(folders in {root})", file=sys.stderr)
        return 130
    summary = summarise(rows)
    print(table(rows, summary))
    result = {"runs": rows, "summary": summary, "targets": check_targets(summary)}
    missed = [f"{k} {_fmt(t['value'], 3)} ({t['target']}, short by {_fmt(t['missed_by'], 3)})"
              for k, t in result["targets"].items() if t["met"] is False]
    print("targets: " + ("all met" if not missed else "missed: " + "; ".join(missed)))
    if args.compare:
        result["variants"] = compare(rows, variants)
        for label, s in result["variants"].items():
            print(f"{label}: runs {s['runs']}, not exercised {s['not_exercised']}, success "
                  f"{_fmt(None if s['success_rate'] is None else 100 * s['success_rate'], 1)} %, touchdown distance "
                  f"mean {_fmt(s['min_distance_m_mean'])} m, min {_fmt(s['min_distance_m_min'])} m, "
                  f"mean valid points {_fmt(s['valid_percentage_mean'], 1)} %")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=1))
        print(f"run_scenarios: JSON written to {args.json}")
    if args.plots:
        from safety_pipeline.tools import scenario_plots
        for path in scenario_plots.write_all(rows, args.plots):
            print(f"run_scenarios: figure {path}")
    if args.out is None:
        shutil.rmtree(root, ignore_errors=True)
    return 0 if all(r["success"] or r["not_exercised"] for r in rows) else 1
