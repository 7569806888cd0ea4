"""Evaluation of a landing mission against ground truth (ROS-free; docs/evaluation.md).

Grids are ``(height, width)`` arrays with ``conversions.GridMeta`` geometry (row = y, column = x,
``[0, 0]`` at the origin corner). People are ``(N, 2)`` arrays of map-frame positions (m).

- Ground truth: the cells holding a person, inflated by the landing commander's own safety element
  (``landing.safety_element``: the square of the paper's kernel, as the authors' evaluator drew it,
  or the disc of ``clearance``), on the evaluated grid's own cells; so the IoU measures the map, not
  a difference of shapes.
- IoU (the paper's Eq. 5): |predicted & truth| / |predicted | truth| over the evaluated grid; the
  observed IoU is the same over the cells the map has observed (not unknown): the grid never
  shrinks and its cells expire, so the whole-grid IoU also counts people the map has forgotten.
- Valid landing points: the share of landing candidates that are truly free; for cells, free in the
  ground truth raster; for points (targets in metres), at least the safety radius from every person.
- Success: landed, and the touchdown at least the safety radius from the nearest person.
- Hostile input: ``grid_geometry_error`` refuses a grid from its header alone (resolution, extent,
  origin, a cell budget for the grid and the safety element) before anything is allocated (stamps:
  ``core.stamps.stamp_problem``, every node's rule).
"""
import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from safety_pipeline.core.landing import OUTPUT_ACTIVE, OUTPUT_CANDIDATE, OUTPUT_INFLATED, kernel_radius, safety_element
from safety_pipeline.core.mavros import AUTO_LAND
from safety_pipeline.core.mavros import LANDED_STATE_IN_AIR as IN_AIR
from safety_pipeline.core.mavros import LANDED_STATE_LANDING as LANDING
from safety_pipeline.core.mavros import LANDED_STATE_ON_GROUND as ON_GROUND
from safety_pipeline.core.mavros import LANDED_STATE_TAKEOFF as TAKEOFF

# The authors' /occupancy_output convention, as the landing commander writes it.
OCCUPIED = OUTPUT_INFLATED
CANDIDATES = (OUTPUT_CANDIDATE, OUTPUT_ACTIVE)
# The authors' /Ground_Truth_Occupancy_Grid: occupied 100, free 0, and a landing target marked
# -128 on an occupied cell, -7 on a free one.
GT_OCCUPIED, GT_FREE, GT_TARGET_OCCUPIED, GT_TARGET_FREE = 100, 0, -128, -7
GROUND_TRUTH_OCCUPIED = (GT_OCCUPIED, GT_TARGET_OCCUPIED)
UNKNOWN = -1

# Sane grid geometry: cell sizes from 1 cm to 100 m, every corner within 1000 km of the map origin.
MIN_RESOLUTION, MAX_RESOLUTION = 0.01, 100.0
MAX_COORDINATE = 1e6


def occupied(grid):
    """Cells of an occupancy_output that the pipeline holds unsafe (obstacles and inflation)."""
    return np.asarray(grid) == OCCUPIED


def candidates(grid):
    """Cells of an occupancy_output marked as landing candidates (the active target included)."""
    return np.isin(grid, CANDIDATES)


def ground_truth_occupied(grid):
    """Occupied cells of a ground-truth grid recorded by the authors' evaluator."""
    return np.isin(grid, GROUND_TRUTH_OCCUPIED)


def aligned(gt, gt_meta, meta, shape):
    """The ground-truth occupancy on the cells of a grid with ``meta`` and ``shape`` (outside: free).

    Both grids must share the resolution; their origins are matched to the nearest whole cell.
    """
    if abs(gt_meta.resolution - meta.resolution) > 1e-9:
        raise ValueError(f"ground truth resolution {gt_meta.resolution} differs from {meta.resolution}")
    r0 = int(round((meta.origin_y - gt_meta.origin_y) / meta.resolution))
    c0 = int(round((meta.origin_x - gt_meta.origin_x) / meta.resolution))
    out = np.zeros(shape, bool)
    rows = slice(max(0, -r0), min(shape[0], gt.shape[0] - r0))
    cols = slice(max(0, -c0), min(shape[1], gt.shape[1] - c0))
    if rows.start < rows.stop and cols.start < cols.stop:
        out[rows, cols] = gt[rows.start + r0:rows.stop + r0, cols.start + c0:cols.stop + c0]
    return out


def iou(predicted, truth):
    """Eq. 5 on two boolean grids of one shape; None when both are empty."""
    predicted, truth = np.asarray(predicted, bool), np.asarray(truth, bool)
    if predicted.shape != truth.shape:
        raise ValueError(f"IoU of grids of different shapes {predicted.shape} and {truth.shape}")
    union = np.count_nonzero(predicted | truth)
    return float(np.count_nonzero(predicted & truth)) / union if union else None


def people_raster(people, meta, shape, safety_radius, safety_mode="kernel"):
    """Ground truth on the cells of a grid (``meta``, ``shape``): the cells holding a person, dilated
    by ``safety_element(safety_radius, resolution, safety_mode)``. People outside mark what they reach.

    The element is stamped around each person's cell (the dilation of those cells, in time and
    memory proportional to people x element, whatever the grid's size)."""
    people = np.asarray(people, float).reshape(-1, 2)
    element = safety_element(safety_radius, meta.resolution, safety_mode).astype(bool)
    k = element.shape[0] // 2
    out = np.zeros(shape, bool)
    rows, cols = meta.world_to_cell(people[:, 0], people[:, 1])
    for r, c in set(zip(np.ravel(rows).tolist(), np.ravel(cols).tolist())):
        r0, r1, c0, c1 = max(r - k, 0), min(r + k + 1, shape[0]), max(c - k, 0), min(c + k + 1, shape[1])
        if r0 < r1 and c0 < c1:
            out[r0:r1, c0:c1] |= element[r0 - r + k:r1 - r + k, c0 - c + k:c1 - c + k]
    return out


def grid_geometry_error(width, height, resolution, origin, max_cells, safety_radius):
    """Why a grid of this header cannot be evaluated (text naming the limit), or None.

    ``origin``: the (x, y, z) of its origin corner. Checked before any allocation: a finite
    resolution in [MIN_RESOLUTION, MAX_RESOLUTION], every corner finite and within MAX_COORDINATE,
    at most ``max_cells`` cells in the grid and in the safety element of ``safety_radius``."""
    if not (math.isfinite(resolution) and MIN_RESOLUTION <= resolution <= MAX_RESOLUTION):
        return f"grid resolution {resolution:g} m is outside [{MIN_RESOLUTION:g}, {MAX_RESOLUTION:g}] m"
    far = (origin[0] + width * resolution, origin[1] + height * resolution)
    if not all(math.isfinite(v) and abs(v) <= MAX_COORDINATE for v in (*origin, *far)):
        return (f"grid origin {tuple(origin)} with extent {width * resolution} x {height * resolution} m reaches "
                f"beyond {MAX_COORDINATE:g} m of the map origin (or is not finite)")
    if width * height > max_cells:
        return (f"grid of {width} x {height} = {width * height} cells exceeds the cell budget "
                f"max_cells = {max_cells} (raise the parameter max_cells to evaluate such grids)")
    side = 2 * kernel_radius(safety_radius, resolution) + 1
    if side * side > max_cells:
        return (f"safety element of {side} x {side} cells (safety radius {safety_radius:g} m at {resolution:g} m "
                f"cells) exceeds the cell budget max_cells = {max_cells} (coarser cells, or raise max_cells)")
    return None


def gazebo_people(names, positions, prefixes, world_offset=(0.0, 0.0)):
    """(N, 2) map-frame positions of the models whose names start with one of ``prefixes``:
    ``positions`` (x, y) in Gazebo's world frame, less ``world_offset`` (the map origin in it)."""
    people = [xy for name, xy in zip(names, positions) if name.startswith(tuple(prefixes))]
    return np.asarray(people, float).reshape(-1, 2) - np.asarray(world_offset, float)[:2]


def ground_truth_square(meta, size):
    """(meta, shape) of the authors' ground-truth grid: the square of side ``size`` m centred on the
    map origin, on the cells of the grid of ``meta`` (its resolution and frame; its origin moved by
    whole cells, so that the two grids' cells coincide)."""
    res = meta.resolution
    shift_x = round((-size / 2 - meta.origin_x) / res) * res
    shift_y = round((-size / 2 - meta.origin_y) / res) * res
    n = int(round(size / res))
    return dataclasses.replace(meta, origin_x=meta.origin_x + shift_x, origin_y=meta.origin_y + shift_y), (n, n)


def ground_truth_grid(people, meta, shape, safety_radius, safety_mode="kernel", targets=()):
    """int8 grid in the authors' /Ground_Truth_Occupancy_Grid convention on the cells (``meta``,
    ``shape``): GT_OCCUPIED where ``people_raster`` holds a person, GT_FREE elsewhere, and each
    target (x, y) inside marked GT_TARGET_OCCUPIED or GT_TARGET_FREE."""
    truth = people_raster(people, meta, shape, safety_radius, safety_mode)
    grid = np.where(truth, GT_OCCUPIED, GT_FREE).astype(np.int8)
    targets = np.asarray(targets, float).reshape(-1, 2)
    rows, cols = meta.world_to_cell(targets[:, 0], targets[:, 1])
    inside = (rows >= 0) & (rows < shape[0]) & (cols >= 0) & (cols < shape[1])
    rows, cols = rows[inside], cols[inside]
    grid[rows, cols] = np.where(truth[rows, cols], GT_TARGET_OCCUPIED, GT_TARGET_FREE)
    return grid


def nearest_distances(points, people):
    """Horizontal distance (m) from each point ``(M, 2)`` to the nearest person; inf without people."""
    points = np.asarray(points, float).reshape(-1, 2)
    people = np.asarray(people, float).reshape(-1, 2)
    if not len(people):
        return np.full(len(points), math.inf)
    return cKDTree(people).query(points)[0]


def valid_percentage(free):
    """Percentage of True in a boolean array of per-candidate 'truly free' flags; None when empty."""
    free = np.asarray(free, bool)
    return 100.0 * np.count_nonzero(free) / free.size if free.size else None


def is_success(landed, distance, safety_radius):
    """The mission's rule: landed, and the touchdown at least the safety radius from every person."""
    return bool(landed) and bool(distance >= safety_radius)


@dataclass(frozen=True)
class GridEvaluation:
    iou: float                  # None when neither grid has an occupied cell
    valid_percentage: float     # None without candidates
    land_points: int
    iou_observed: float = None  # over the observed (not unknown) cells; None when both are empty there


def evaluate_grid(grid, meta, people, safety_radius, safety_mode="kernel"):
    """IoU (whole grid and observed cells), valid landing points and candidate count of one
    occupancy_output against the people."""
    grid = np.asarray(grid)
    truth = people_raster(people, meta, grid.shape, safety_radius, safety_mode)
    cand, predicted = candidates(grid), occupied(grid)
    observed = grid != UNKNOWN
    return GridEvaluation(iou(predicted, truth), valid_percentage(~truth[cand]), int(np.count_nonzero(cand)),
                          iou(predicted & observed, truth & observed))


def _mean_of(evaluations, k):
    """Mean of field ``k`` of the evaluations where it is defined; None when it never is."""
    values = [e[k] for e in evaluations if e[k] is not None]
    return float(np.mean(values)) if values else None


def _finite_or_none(value):
    return None if value is None or not math.isfinite(value) else float(value)


class MissionEvaluator:
    """The evaluation of one mission, fed with timestamped inputs (times in s, any clock).

    Touchdown is the first ``ON_GROUND`` after the vehicle was seen airborne; the distance and the
    success are latched there. The descent is where ``landed_state`` is LANDING or the mode is
    AUTO.LAND while airborne; the smallest nearest-person distance in it is kept. The *final* map
    is the last one evaluated before the last descent began (the map the landing was decided on;
    without a descent, the last one): the sinking camera sees less and less, so the maps of the
    descent itself describe the footprint under the vehicle, not the area.
    """

    def __init__(self, safety_radius, safety_mode="kernel"):
        self.safety_radius = safety_radius
        self.safety_mode = safety_mode
        self.people = None              # latest ground truth, (N, 2); None before the first
        self.position = None            # latest vehicle (x, y, z)
        self.landed_state, self.mode = 0, ""
        self.grid = None                # GridEvaluation of the last map
        self.targets_valid = None       # valid % of the last map's targets
        self.airborne_seen = False
        self.touchdown = None           # {"time", "position", "distance", "success"}
        self.min_descent_distance = math.nan
        self.descent_start = None       # time the latest descent began (None before one)
        self.in_descent = False
        self.start_time = None
        self.evaluations = []           # (t, iou, valid %, land points, targets valid %, observed iou) per map
        self.samples = []               # (t, x, y, z, nearest distance, landed_state) per sample()

    def _seen(self, t):
        if self.start_time is None:
            self.start_time = t

    def update_people(self, t, people):
        self._seen(t)
        self.people = np.asarray(people, float).reshape(-1, 2)

    def update_pose(self, t, position):
        self._seen(t)
        self.position = tuple(float(v) for v in position)
        if self.descending():
            d = self.nearest_distance()
            if not math.isnan(d) and (math.isnan(self.min_descent_distance) or d < self.min_descent_distance):
                self.min_descent_distance = d

    def update_state(self, t, landed_state=None, mode=None):
        """New landed_state and/or mode; True when this update is the touchdown."""
        self._seen(t)
        if mode is not None:
            self.mode = mode
        if landed_state is not None:
            self.landed_state = landed_state
            if landed_state in (IN_AIR, TAKEOFF, LANDING):
                self.airborne_seen = True
        if self.descending() and not self.in_descent:
            self.descent_start = t
        self.in_descent = self.descending()
        if landed_state is None:
            return False
        if landed_state == ON_GROUND and self.airborne_seen and self.touchdown is None:
            distance = self.nearest_distance()
            self.touchdown = {"time": t, "position": self.position, "distance": distance,
                              "success": is_success(True, distance, self.safety_radius)}
            return True
        return False

    def descending(self):
        airborne = self.landed_state in (IN_AIR, LANDING)
        return self.touchdown is None and airborne and (self.landed_state == LANDING or self.mode == AUTO_LAND)

    def nearest_distance(self):
        """m from the vehicle to the nearest person now; NaN without a pose or ground truth."""
        if self.position is None or self.people is None:
            return math.nan
        return float(nearest_distances(self.position[:2], self.people)[0])

    def update_grid(self, t, grid, meta, targets=()):
        """Evaluate one occupancy_output and the targets published with it; None without people."""
        self._seen(t)
        if self.people is None:
            return None
        self.grid = evaluate_grid(grid, meta, self.people, self.safety_radius, self.safety_mode)
        free = nearest_distances(targets, self.people) >= self.safety_radius
        self.targets_valid = valid_percentage(free)
        self.evaluations.append((t, self.grid.iou, self.grid.valid_percentage, self.grid.land_points,
                                 self.targets_valid, self.grid.iou_observed))
        return self.grid

    def stats(self):
        """The figures of now (EvaluationStats' fields; NaN where undefined)."""
        nan = math.nan
        grid = self.grid or GridEvaluation(None, None, 0)
        touchdown = self.touchdown or {}
        return {
            "iou": nan if grid.iou is None else grid.iou,
            "iou_observed": nan if grid.iou_observed is None else grid.iou_observed,
            "valid_percentage": nan if grid.valid_percentage is None else grid.valid_percentage,
            "land_points": grid.land_points,
            "nearest_person_distance": self.nearest_distance(),
            "touchdown_distance": touchdown.get("distance", nan),
            "landed": self.touchdown is not None,
            "success": touchdown.get("success", False),
            "targets_valid_percentage": nan if self.targets_valid is None else self.targets_valid,
            "min_descent_distance": self.min_descent_distance,
        }

    def sample(self, t):
        """Record the trajectory and distance at time t (for the summary's series); returns stats()."""
        stats = self.stats()
        if self.position is not None:
            self.samples.append((t, *self.position, stats["nearest_person_distance"], self.landed_state))
        return stats

    def summary(self, end_time):
        """JSON-ready summary of the mission; non-finite values (no person, no pose) are null."""
        touchdown = self.touchdown or {}
        flown = [e for e in self.evaluations if not touchdown or e[0] <= touchdown["time"]]
        decided = [e for e in flown if self.descent_start is None or e[0] <= self.descent_start]
        none = (None, None, None, 0, None, None)
        final = decided[-1] if decided else none
        series = list(zip(*self.evaluations)) if self.evaluations else [[]] * 6
        trajectory = list(zip(*self.samples)) if self.samples else [[]] * 6
        return {
            "landed": self.touchdown is not None,
            "success": bool(touchdown.get("success", False)),
            "safety_radius_m": self.safety_radius,
            "min_distance_m": _finite_or_none(touchdown.get("distance")),
            "touchdown_time": touchdown.get("time"),
            "touchdown_position": list(touchdown["position"]) if touchdown.get("position") else None,
            "min_descent_distance_m": _finite_or_none(self.min_descent_distance),
            "people": None if self.people is None else len(self.people),
            "final_map_time": final[0],
            "descent_start": self.descent_start,
            "iou_final": final[1],
            "iou_observed_final": final[5],
            "valid_percentage": final[2],
            "land_points": final[3],
            "targets_valid_percentage": final[4],
            "iou_touchdown": flown[-1][1] if flown else None,
            "iou_mean": _mean_of(flown, 1),
            "iou_observed_mean": _mean_of(flown, 5),
            "valid_percentage_mean": _mean_of(flown, 2),
            "evaluations": len(self.evaluations),
            "start_time": self.start_time,
            "end_time": end_time,
            "series": {"t": list(series[0]), "iou": list(series[1]), "valid_percentage": list(series[2]),
                       "land_points": list(series[3]), "targets_valid_percentage": list(series[4]),
                       "iou_observed": list(series[5])},
            "trajectory": {"t": list(trajectory[0]), "x": list(trajectory[1]), "y": list(trajectory[2]),
                           "z": list(trajectory[3]),
                           "nearest_person_distance": [_finite_or_none(d) for d in trajectory[4]],
                           "landed_state": list(trajectory[5])},
        }
