"""bench_tracking: the people tracker figures against their targets (docs/nodes/people_tracker.md).

1. tracker step for 50 people (median and 95th percentile ms over the steps, one core): 50
   people walking at 0.9 m/s in a 40 m x 40 m square, detections at 10 Hz with noise, misses,
   duplicates and false positives;
2. identity keeping on the SP2 world (config/scenarios/sp2.yaml: 15 standing people, 5
   social-force walkers stepped by sim/world.py): simulated detections of everyone inside the
   ground footprint of the camera hovering at ``--altitude`` over the centre of the walkers' area
   (the bounding box of their starts and waypoints); per walker,
   the share of its time in view during which it carries the main id of that visit, and the id
   switches per minute in view;
3. velocity error (median, 90th percentile) of the walkers' confirmed tracks while they walk at
   0.7-1.1 m/s.

With --json the last line printed is one JSON object.
"""
import argparse
import json
import math
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import linear_sum_assignment

from safety_pipeline.core.tracking import Tracker, TrackerConfig
from safety_pipeline.sim.camera import StereoCamera
from safety_pipeline.sim.scenario import load_scenario
from safety_pipeline.sim.world import World

SP2 = Path(__file__).resolve().parents[3] / "config" / "scenarios" / "sp2.yaml"
MATCH_DISTANCE = 1.0   # m, a truth and a track closer than this are the same person


@dataclass(frozen=True)
class DetectionNoise:
    """How the simulated point cloud generator errs."""

    noise: float = 0.15          # m, std of a detection's position
    p_detect: float = 0.9        # chance that a person in view is detected in a frame
    p_duplicate: float = 0.05    # chance that a detection comes twice (a second box), 0.2 m apart
    false_positives: float = 0.3  # mean false positives per frame, uniform in view
    p_nan: float = 0.02          # chance of an extra NaN point (a failed triangulation)


def detections(positions, view, rng, noise=DetectionNoise()):
    """(N, 3) x, y, z points of the people at ``positions`` ((n, 2)) inside ``view`` (x0, y0, x1, y1)."""
    x0, y0, x1, y1 = view
    inside = (positions[:, 0] >= x0) & (positions[:, 0] <= x1) & (positions[:, 1] >= y0) & (positions[:, 1] <= y1)
    seen = positions[inside & (rng.random(len(positions)) < noise.p_detect)]
    twice = seen[rng.random(len(seen)) < noise.p_duplicate]
    twice = twice + rng.normal(0.0, 0.2 / math.sqrt(2.0), twice.shape)
    ghosts = rng.uniform((x0, y0), (x1, y1), (rng.poisson(noise.false_positives), 2))
    xy = np.concatenate([seen + rng.normal(0.0, noise.noise, seen.shape), twice, ghosts])
    if rng.random() < noise.p_nan:
        xy = np.concatenate([xy, [[np.nan, np.nan]]])
    return np.column_stack([xy, np.full(len(xy), 1.0)])


def match_truth(truth, tracks):
    """Per truth row, the row of its track (Hungarian within MATCH_DISTANCE) or -1."""
    out = np.full(len(truth), -1)
    if len(truth) == 0 or len(tracks) == 0:
        return out
    cost = np.linalg.norm(truth[:, None, :] - tracks.state[None, :, :2], axis=2)
    rows, cols = linear_sum_assignment(np.where(cost < MATCH_DISTANCE, cost, 1e6))
    ok = cost[rows, cols] < MATCH_DISTANCE
    out[rows[ok]] = cols[ok]
    return out


def view_of(altitude, centre, camera=StereoCamera()):
    """Ground footprint (x0, y0, x1, y1) of the downward camera at ``altitude`` over ``centre``."""
    half_w = altitude * camera.width / 2.0 / camera.fx
    half_h = altitude * camera.height / 2.0 / camera.fx
    return centre[0] - half_w, centre[1] - half_h, centre[0] + half_w, centre[1] + half_h


def track_world(world, view, duration, rate, rng, config=TrackerConfig(), noise=DetectionNoise()):
    """Step ``world`` for ``duration`` s with a cloud every 1/rate s; identity and velocity figures.

    Returns a dict: per walker ``{name: {"in_view_s", "kept_share", "switches_per_min"}}`` under
    ``walkers``, and ``velocity_errors`` (m/s, walkers at 0.7-1.1 m/s with a confirmed track).
    """
    tracker = Tracker(config)
    crowd = world.crowd
    walkers = np.flatnonzero(crowd.walking)
    every = max(1, round(1.0 / (rate * world.step_size)))
    x0, y0, x1, y1 = view
    ids = {w: [] for w in walkers}       # per walker, per cloud: track id, 0 (none) or -1 (out of view)
    errors = []
    while world.time < duration:
        for _ in range(every):
            world.step()
        tracks = tracker.step(detections(crowd.position, view, rng, noise), world.time)
        rows = match_truth(crowd.position, tracks)
        for w in walkers:
            px, py = crowd.position[w]
            if not (x0 <= px <= x1 and y0 <= py <= y1):
                ids[w].append(-1)
                continue
            ids[w].append(int(tracks.ids[rows[w]]) if rows[w] >= 0 else 0)
            speed = float(np.hypot(*crowd.velocity[w]))
            if rows[w] >= 0 and 0.7 <= speed <= 1.1:
                errors.append(float(np.hypot(*(tracks.state[rows[w], 2:] - crowd.velocity[w]))))
    period = every * world.step_size
    result = {}
    for w in walkers:
        kept, frames, switches = 0, 0, 0
        for visit in _visits(ids[w]):
            frames += len(visit)
            named = [i for i in visit if i > 0]
            if named:
                kept += Counter(named).most_common(1)[0][1]
                switches += sum(a != b for a, b in zip(named, named[1:]))
        minutes = frames * period / 60.0
        result[crowd.names[w]] = {"in_view_s": frames * period, "kept_share": kept / frames if frames else math.nan,
                                  "switches_per_min": switches / minutes if minutes else math.nan}
    return {"walkers": result, "velocity_errors": errors}


def _visits(sequence):
    """The runs of in-view entries (>= 0) of ``sequence``."""
    visit = []
    for value in sequence + [-1]:
        if value >= 0:
            visit.append(value)
        elif visit:
            yield visit
            visit = []


def walkers_centre(scenario):
    """Centre of the bounding box of the walkers' start points and waypoints."""
    points = np.array([p for s in scenario.people if s.walking for p in [s.position] + list(s.waypoints)])
    return (points.min(axis=0) + points.max(axis=0)) / 2.0


def step_timing(people, steps, rng, config=TrackerConfig()):
    """Per-step wall and CPU (this thread) times (ms) of a tracker following ``people`` walkers at 10 Hz."""
    position = rng.uniform(0.0, 40.0, (people, 2))
    heading = rng.uniform(0.0, 2.0 * math.pi, people)
    tracker = Tracker(config)
    view = (0.0, 0.0, 40.0, 40.0)
    wall, cpu = [], []
    for k in range(steps):
        heading += rng.normal(0.0, 0.05, people)
        position = np.mod(position + 0.09 * np.column_stack([np.cos(heading), np.sin(heading)]), 40.0)
        points = detections(position, view, rng)
        start, start_cpu = time.perf_counter(), time.thread_time()
        tracker.step(points, 0.1 * k)
        wall.append((time.perf_counter() - start) * 1e3)
        cpu.append((time.thread_time() - start_cpu) * 1e3)
    return np.array(wall), np.array(cpu)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the figures as one JSON object last")
    parser.add_argument("--duration", type=float, default=300.0, help="s of SP2 world simulated (default 300)")
    parser.add_argument("--altitude", type=float, default=20.0, help="m, camera altitude over the walkers' area")
    parser.add_argument("--rate", type=float, default=10.0, help="Hz of the point clouds")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)

    wall, cpu = (t[50:] for t in step_timing(50, 1000, rng))      # the first 50 steps: tracks being born
    step_median, step_p95, cpu_median = float(np.median(wall)), float(np.percentile(wall, 95)), float(np.median(cpu))
    print("== 1. tracker step, 50 people, detections at 10 Hz (noise, misses, duplicates, false positives)")
    print(f"step median {step_median:.3f} ms wall, p95 {step_p95:.3f} ms wall, median {cpu_median:.3f} ms CPU "
          f"(target <= 2 ms; CPU time is what a loaded machine does not inflate)")

    scenario = load_scenario(SP2)
    world = World(scenario)
    view = view_of(args.altitude, walkers_centre(scenario))
    figures = track_world(world, view, args.duration, args.rate, rng)
    print(f"== 2. identity keeping, SP2 world, {args.duration:.0f} s, clouds at {args.rate:.0f} Hz, view "
          f"x {view[0]:.1f}..{view[2]:.1f} y {view[1]:.1f}..{view[3]:.1f} m")
    print(f"{'walker':>10} {'in view s':>10} {'same id %':>10} {'switches/min':>13}")
    for name, w in figures["walkers"].items():
        print(f"{name:>10} {w['in_view_s']:>10.1f} {100 * w['kept_share']:>10.1f} {w['switches_per_min']:>13.2f}")
    viewed = [w for w in figures["walkers"].values() if w["in_view_s"] > 0]
    total = sum(w["in_view_s"] for w in viewed)
    kept = sum(w["kept_share"] * w["in_view_s"] for w in viewed) / total
    worst_kept = min(w["kept_share"] for w in viewed)
    worst_switches = max(w["switches_per_min"] for w in viewed)
    print(f"all walkers: same id {100 * kept:.1f} % of the time in view (worst {100 * worst_kept:.1f} %, "
          f"target >= 95 %), worst {worst_switches:.2f} switches/min (target <= 1)")
    errors = np.array(figures["velocity_errors"])
    v_median, v_p90 = float(np.median(errors)), float(np.percentile(errors, 90))
    print("== 3. velocity error, walkers at 0.7-1.1 m/s")
    print(f"median {v_median:.3f} m/s, p90 {v_p90:.3f} m/s over {len(errors)} samples (target <= 0.2 m/s median)")
    if args.json:
        nan_to_null = {name: {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in w.items()}
                       for name, w in figures["walkers"].items()}
        print(json.dumps({"step_median_ms": step_median, "step_p95_ms": step_p95, "step_cpu_median_ms": cpu_median,
                          "same_id_share": kept,
                          "worst_same_id_share": worst_kept, "worst_switches_per_min": worst_switches,
                          "velocity_error_median": v_median, "velocity_error_p90": v_p90,
                          "walkers": nan_to_null}))
    return 0
