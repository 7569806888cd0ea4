"""bench_landing: the landing-zone search figures against their targets (docs/nodes/landing_commander.md).

1. random grids (2 % occupied) 64x80, 300x300, 1000x1000, 3000x3000 at 1 m and 0.25 m with a
   2 m safety radius: median ms of the stride-1 search (safety map + candidate extraction) and
   of the k-d tree build + nearest query;
2. every /projected_map of the shared bags searched by our core, next to the bag's recorded
   splitNCheckStride_time;
3. the full update (search + k-d tree + query) with the dynamic stride at target_proc_time 20 ms
   from 300x300 to 3000x3000.

One core: OpenCV is limited to one thread (numpy and scipy's k-d tree run on one anyway).
With --json the last line printed is one JSON object.
"""
import argparse
import json
import statistics
import time

import cv2
import numpy as np

from safety_pipeline.core import landing
from safety_pipeline.tools import bags

SAFETY_DIST = 2.0
SIZES = ((80, 64), (300, 300), (1000, 1000), (3000, 3000))   # (rows, cols); 64x80 is the authors' size
REPEATS = {80: 200, 300: 50, 1000: 15, 3000: 5}
DYNAMIC_SIZES = (300, 600, 1000, 2000, 3000)
TARGET_MS = 20.0


def random_grid(rows, cols, rng, occupied=0.02):
    return np.where(rng.random((rows, cols)) < occupied, 100, 0).astype(np.int8)


def timed(function, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        times.append((time.perf_counter() - start) * 1e3)
    return statistics.median(times), result


def search(grid, resolution):
    free = landing.free_mask(grid, resolution, SAFETY_DIST)
    return landing.sample_candidates(free, 1, offset=landing.kernel_radius(SAFETY_DIST, resolution))


def kdtree_and_query(flat, resolution, grid):
    index = landing.CandidateIndex(flat, grid.shape, resolution, 0.0, 0.0)
    return landing.rank_targets(index, 0.3 * grid.shape[1] * resolution, 0.4 * grid.shape[0] * resolution,
                                20, landing.passable_mask(grid), resolution)


def random_grids(rng, out):
    print("== 1. random grids, 2 % occupied, safety radius 2 m, stride 1 (median ms)")
    print(f"{'grid':>11} {'res m':>6} {'k':>3} {'candidates':>11} {'search':>9} {'kdtree+query':>13}")
    for rows, cols in SIZES:
        for resolution in (1.0, 0.25):
            grid = random_grid(rows, cols, rng)
            repeats = REPEATS[rows]
            search_ms, flat = timed(lambda: search(grid, resolution), repeats)
            kd_ms, _ = timed(lambda: kdtree_and_query(flat, resolution, grid), max(3, repeats // 5))
            name = f"{cols}x{rows}"
            print(f"{name:>11} {resolution:>6.2f} {landing.kernel_radius(SAFETY_DIST, resolution):>3} "
                  f"{len(flat):>11} {search_ms:>9.3f} {kd_ms:>13.3f}")
            out[f"search_ms_median_{name}_res{resolution:g}"] = search_ms
            out[f"kdtree_query_ms_median_{name}_res{resolution:g}"] = kd_ms
    out["search_ms_median_1000x1000"] = max(out["search_ms_median_1000x1000_res1"],
                                            out["search_ms_median_1000x1000_res0.25"])


def bag_grids(out):
    print("\n== 2. the shared bags' /projected_map, our stride-1 search vs the recorded splitNCheckStride_time")
    print(f"{'bag':>18} {'maps':>5} {'largest':>8} {'recorded ms':>12} {'ours ms':>9} {'speedup':>8}")
    all_recorded, all_ours = [], []
    per_bag = {}
    paths = bags.shared_bags()
    if not paths:
        print(f"no bags found in {bags.SHARED_BAGS}")
    for path in paths:
        data = bags.read_topics(path, ("/projected_map", "/Landing_Commander_Debug"))
        recorded = [m.splitNCheckStride_time for _, m in data["/Landing_Commander_Debug"]]
        ours, largest = [], (0, 0)
        for _, msg in data["/projected_map"]:
            grid, meta = bags.grid(msg)
            largest = max(largest, grid.shape[::-1], key=lambda s: s[0] * s[1])
            ours.append(timed(lambda: search(grid, meta.resolution), 5)[0])
        rec, our = statistics.median(recorded), statistics.median(ours)
        per_bag[path.name] = rec / our
        all_recorded += recorded
        all_ours += ours
        print(f"{path.name:>18} {len(ours):>5} {largest[0]:>3}x{largest[1]:<4} {rec:>12.3f} {our:>9.4f} {rec / our:>7.0f}x")
    if all_ours:
        speedup = statistics.median(all_recorded) / statistics.median(all_ours)
        print(f"{'all bags':>18} {len(all_ours):>5} {'':>8} {statistics.median(all_recorded):>12.3f} "
              f"{statistics.median(all_ours):>9.4f} {speedup:>7.0f}x")
        out["authors_speedup"] = speedup
        out["authors_speedup_min_bag"] = min(per_bag.values())
        out["authors_speedup_per_bag"] = per_bag
    else:
        out["authors_speedup"] = None


def dynamic_stride(rng, out, updates=25, warmup=5):
    print(f"\n== 3. full update (search + k-d tree + query) with the dynamic stride, target {TARGET_MS:g} ms, 1 m cells")
    print(f"{'grid':>11} {'stride':>7} {'candidates':>11} {'median ms':>10} {'/ target':>9}")
    ratios = {}
    for size in DYNAMIC_SIZES:
        grid = random_grid(size, size, rng)
        search_ = landing.LandingSearch(landing.SearchConfig(
            safety_dist=SAFETY_DIST, dynamic_stride=True, target_proc_time=TARGET_MS))
        totals = []
        for _ in range(updates):
            result = search_.update(grid, 1.0, 0.0, 0.0, 0.3 * size, 0.4 * size)
            totals.append(result.timings["total_ms"])
        median = statistics.median(totals[warmup:])
        ratios[f"{size}x{size}"] = median / TARGET_MS
        print(f"{size:>5}x{size:<5} {result.stride:>7} {result.candidates:>11} {median:>10.2f} {median / TARGET_MS:>9.2f}")
    out["dynamic_stride_flatness"] = max(ratios.values())
    out["dynamic_stride_ratio_per_size"] = ratios
    print(f"flatness (largest median / target): {out['dynamic_stride_flatness']:.2f}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--json", action="store_true", help="end with one JSON line of the figures")
    args = parser.parse_args(argv)
    cv2.setNumThreads(1)
    rng = np.random.default_rng(20240601)
    out = {}
    random_grids(rng, out)
    bag_grids(out)
    dynamic_stride(rng, out)
    if args.json:
        print(json.dumps(out))
    return 0
