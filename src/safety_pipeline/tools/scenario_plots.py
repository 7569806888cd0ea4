"""Figures of run_scenarios and make demo (matplotlib, Agg; docs/simulator.md: run_scenarios).

- ``fig3_landing_search.png``: the paper's Fig. 3, landing search time (core ``LandingSearch``, full
  update) against the map size, fixed stride 1 against the dynamic stride (target 20 ms), on
  random grids at 0.5 m with 0.2 % of the cells occupied, measured here and now;
- ``fig5_iou_valid.png``: the paper's Fig. 5, IoU and valid landing points over each mission (the
  evaluator's series);
- ``mission_<run>.png`` per run: the last map before touchdown (inflation, candidates, active
  target) with the ground-truth people, the trajectory and the touchdown; IoU and valid points over time.
"""
import json
import statistics
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from safety_pipeline.core import landing  # noqa: E402
from safety_pipeline.core.evaluation import CANDIDATES, OCCUPIED  # noqa: E402
from safety_pipeline.tools.bench_landing import random_grid  # noqa: E402

SIDES = (100, 200, 400, 700, 1000, 1500, 2000)
RESOLUTION = 0.5      # m, the temporal octomap's default cell
OCCUPIED_SHARE = 0.002     # share of occupied cells: a person per ~125 m^2, most of the map stays free
WARMUP = 3            # updates before timing: the dynamic stride settles from its measured times


def search_times(sides=SIDES, repeats=3, seed=0):
    """Median full-update ms (safety map, candidates, k-d tree, query) per map side, for the
    fixed stride (1) and the dynamic stride (Eq. 4, target 20 ms)."""
    rng = np.random.default_rng(seed)
    out = {"fixed": [], "dynamic": []}
    for side in sides:
        grid = random_grid(side, side, rng, OCCUPIED_SHARE)
        for label, dynamic in (("fixed", False), ("dynamic", True)):
            search = landing.LandingSearch(landing.SearchConfig(dynamic_stride=dynamic))
            times = []
            for i in range(repeats + (WARMUP if dynamic else 0)):
                start = time.perf_counter()
                search.update(grid, RESOLUTION, 0.0, 0.0, side * RESOLUTION / 3, side * RESOLUTION / 2)
                times.append((time.perf_counter() - start) * 1e3)
            out[label].append(statistics.median(times[-repeats:]))
    return out


def fig3(path, sides=SIDES):
    times = search_times(sides)
    cells = [s * s for s in sides]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(cells, times["fixed"], "o-", label="fixed stride (1)")
    ax.plot(cells, times["dynamic"], "s-", label="dynamic stride (Eq. 4, T = 20 ms)")
    ax.axhline(20.0, color="grey", ls="--", lw=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("map size (cells)")
    ax.set_ylabel("landing search time (ms)")
    ax.set_title("Landing search time vs map size")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _evaluation(row):
    try:
        return json.loads((Path(row["folder"]) / "evaluation.json").read_text())
    except (OSError, ValueError, KeyError):
        return None


def _column(values):
    return np.array([np.nan if v is None else v for v in values], float)


def _series(evaluation):
    """``(t, iou, valid %)`` arrays of the evaluator's per-map series (null as NaN)."""
    series = evaluation.get("series") or {}
    return tuple(_column(series.get(key, [])) for key in ("t", "iou", "valid_percentage"))


def _label(row):
    return f"{row['scenario']}{'/' + row['variant'] if row['variant'] else ''} seed {row['seed']}"


def fig5(rows, path):
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    for row in rows:
        evaluation = _evaluation(row)
        if not evaluation:
            continue
        t, iou, valid = _series(evaluation)
        if not len(t):
            continue
        top.plot(t, iou, lw=1, label=_label(row))
        bottom.plot(t, valid, lw=1)
    top.set_ylabel("IoU")
    top.set_ylim(0, 1)
    bottom.set_ylabel("valid landing points (%)")
    bottom.set_ylim(0, 105)
    bottom.set_xlabel("sim time (s)")
    top.set_title("IoU and valid landing points over the mission")
    if top.lines:
        top.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def mission_figure(row, path):
    """The mission figure of one run; False when the run left nothing to draw."""
    evaluation = _evaluation(row)
    snapshot = Path(row["folder"]) / "monitor.npz"
    if evaluation is None:
        return False
    fig, (ax, right) = plt.subplots(1, 2, figsize=(12, 5), gridspec_kw={"width_ratios": [1.2, 1]})
    if snapshot.is_file():
        data = np.load(snapshot)
        grid, (x0, y0), res = data["grid"], data["origin"], float(data["resolution"])
        shown = np.full(grid.shape + (3,), 0.6)                      # unknown: grey
        shown[grid == 0] = (1.0, 1.0, 1.0)                           # free
        shown[grid == OCCUPIED] = (0.2, 0.2, 0.2)                    # obstacle or safety inflation
        shown[grid == CANDIDATES[0]] = (0.6, 0.9, 0.6)               # landing candidates
        shown[grid == CANDIDATES[1]] = (0.0, 0.6, 0.0)               # active target
        extent = (x0, x0 + grid.shape[1] * res, y0, y0 + grid.shape[0] * res)
        ax.imshow(shown, origin="lower", extent=extent, interpolation="nearest")
        people = data["people"]
        if len(people):
            ax.scatter(people[:, 0], people[:, 1], s=18, c="red", label="people (ground truth)")
    trajectory = evaluation.get("trajectory") or {}
    if trajectory.get("x"):
        ax.plot(_column(trajectory["x"]), _column(trajectory["y"]), "b-", lw=1, label="trajectory")
    touchdown = evaluation.get("touchdown_position")
    if touchdown:
        ax.plot(touchdown[0], touchdown[1], "y*", ms=16, mec="k", label="touchdown")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    outcome = "not exercised" if row.get("not_exercised") else "success" if row["success"] else "failure"
    ax.set_title(f"{_label(row)}: {outcome}"
                 f" (map: black unsafe, light green candidates, green target)", fontsize=8)
    ax.legend(fontsize=7, loc="best")
    t, iou, valid = _series(evaluation)
    if len(t):
        right.plot(t, iou, "b-", label="IoU")
        right.set_ylim(0, 1)
        right.set_ylabel("IoU")
        twin = right.twinx()
        twin.plot(t, valid, "g-", label="valid landing points (%)")
        twin.set_ylim(0, 105)
        twin.set_ylabel("valid landing points (%)")
        right.set_xlabel("sim time (s)")
        right.legend(loc="lower left", fontsize=7)
        twin.legend(loc="lower right", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def write_all(rows, folder):
    """Every figure into ``folder``; returns their paths."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for row in rows:
        name = folder / f"mission_{row['scenario']}{'_' + row['variant'] if row['variant'] else ''}_{row['seed']}.png"
        if mission_figure(row, name):
            paths.append(name)
    fig5(rows, folder / "fig5_iou_valid.png")
    fig3(folder / "fig3_landing_search.png")
    return paths + [folder / "fig5_iou_valid.png", folder / "fig3_landing_search.png"]
