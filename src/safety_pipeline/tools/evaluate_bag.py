"""evaluate_bag: the authors' recorded figures of a bag, the IoU recomputed from its grids, and a
replay of our landing core on its maps (docs/evaluation.md: Recorded bags).

Per bag:
  recorded    last /Ground_Truth_Debug (iou, valid percentage, land points) and the median
              recorded search time (/Landing_Commander_Debug splitNCheckStride_time, ms);
  recomputed  IoU of the last /occupancy_output (cells == 100) against the last
              /Ground_Truth_Occupancy_Grid (cells == 100 or -128), aligned by their origins;
  ours        every /projected_map searched by our core (safety radius 2 m, stride 1, nearest to
              the bag's vehicle pose at that time): candidates on the last map, the share of them
              on cells that the ground truth holds free (the recorded figure's definition) and the
              median search ms (safety map + candidates).
A bag without ground truth is reported with nulls and a note. With --json the last line printed
is the JSON list of the per-bag objects.
"""
import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

from safety_pipeline.core import evaluation, landing
from safety_pipeline.tools import bags

SAFETY_DIST = 2.0  # the authors' radius: their /occupancy_output inflation is reproduced exactly with 2 m at 1 m cells
TOPICS = ("/Ground_Truth_Debug", "/Landing_Commander_Debug", "/Ground_Truth_Occupancy_Grid",
          "/occupancy_output", "/projected_map", "/mavros/local_position/pose")


def ground_truth_occupied(msg):
    grid, meta = bags.grid(msg)
    return evaluation.ground_truth_occupied(grid), meta


def recomputed_iou(data):
    if not data["/occupancy_output"] or not data["/Ground_Truth_Occupancy_Grid"]:
        return None
    grid, meta = bags.grid(data["/occupancy_output"][-1][1])
    gt, gt_meta = ground_truth_occupied(data["/Ground_Truth_Occupancy_Grid"][-1][1])
    return evaluation.iou(evaluation.occupied(grid), evaluation.aligned(gt, gt_meta, meta, grid.shape))


def replay(data):
    """Our core on every /projected_map: (land points, valid %, median search ms) of the bag."""
    poses = data["/mavros/local_position/pose"]
    search = landing.LandingSearch(landing.SearchConfig(safety_dist=SAFETY_DIST))
    times, last = [], None
    for stamp, msg in data["/projected_map"]:
        grid, meta = bags.grid(msg)
        ref = (0.0, 0.0)
        if poses:
            position = bags.latest_before(poses, stamp).pose.position
            ref = (position.x, position.y)
        start = time.perf_counter()
        result = search.update(grid, meta.resolution, meta.origin_x, meta.origin_y, *ref)
        times.append((time.perf_counter() - start) * 1e3 - result.timings["kdtree_ms"] - result.timings["query_ms"])
        last = (stamp, grid, meta, result)
    if last is None:
        return None, None, None
    stamp, grid, meta, result = last
    valid = None
    if data["/Ground_Truth_Occupancy_Grid"] and result.candidates:
        gt, gt_meta = ground_truth_occupied(bags.latest_before(data["/Ground_Truth_Occupancy_Grid"], stamp))
        truth = evaluation.aligned(gt, gt_meta, meta, grid.shape).ravel()
        valid = 100.0 * np.count_nonzero(~truth[result.index.flat]) / result.candidates
    return result.candidates, valid, statistics.median(times)


def evaluate(path):
    data = bags.read_topics(path, TOPICS)
    debug = data["/Ground_Truth_Debug"][-1][1] if data["/Ground_Truth_Debug"] else None
    recorded_times = [m.splitNCheckStride_time for _, m in data["/Landing_Commander_Debug"]]
    land_points, valid, ours_ms = replay(data)
    entry = {
        "bag": Path(path).name,
        "recorded": {"iou": debug.iou if debug else None,
                     "valid_percentage": debug.valid_percantage if debug else None,
                     "land_points": debug.land_points_sum if debug else None,
                     "search_ms_median": statistics.median(recorded_times) if recorded_times else None},
        "recomputed": {"iou": recomputed_iou(data)},
        "ours": {"land_points": land_points, "valid_percentage": valid, "search_ms_median": ours_ms},
    }
    if not data["/Ground_Truth_Occupancy_Grid"]:
        entry["note"] = "no /Ground_Truth_Occupancy_Grid in this bag: IoU and valid percentage cannot be computed"
    return entry


def _fmt(value, spec):
    return "-" if value is None else format(value, spec)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--json", action="store_true", help="end with one JSON line: the list of per-bag objects")
    parser.add_argument("bags", nargs="+", metavar="BAG", help="bag files in the authors' format")
    args = parser.parse_args(argv)
    print(f"{'bag':>18} | {'recorded: iou':>13} {'valid %':>8} {'points':>6} {'ms':>8} | {'recomputed iou':>14} |"
          f" {'ours: points':>12} {'valid %':>8} {'ms':>7}")
    results = []
    for path in args.bags:
        entry = evaluate(path)
        results.append(entry)
        rec, ours = entry["recorded"], entry["ours"]
        print(f"{entry['bag']:>18} | {_fmt(rec['iou'], '.3f'):>13} {_fmt(rec['valid_percentage'], '.1f'):>8} "
              f"{_fmt(rec['land_points'], 'd'):>6} {_fmt(rec['search_ms_median'], '.2f'):>8} | "
              f"{_fmt(entry['recomputed']['iou'], '.3f'):>14} | {_fmt(ours['land_points'], 'd'):>12} "
              f"{_fmt(ours['valid_percentage'], '.1f'):>8} {_fmt(ours['search_ms_median'], '.3f'):>7}")
        if "note" in entry:
            print(f"{'':>18}   note: {entry['note']}")
    if args.json:
        print(json.dumps(results))
    return 0
