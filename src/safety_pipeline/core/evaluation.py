"""Evaluation of a landing mission against ground truth (ROS-free; see README, evaluator).

Grids are ``(height, width)`` arrays with ``conversions.GridMeta`` geometry (row = y, column = x,
``[0, 0]`` at the origin corner). People are ``(N, 2)`` arrays of map-frame positions (m).

- Ground truth: a cell is occupied when its centre lies closer than the safety radius to a person
  (continuous distances), or when it holds a person; rasterised on the evaluated grid's own cells.
- IoU (the paper's Eq. 5): |predicted & truth| / |predicted | truth| over the evaluated grid.
- Valid landing points: the share of landing candidates that are truly free; for cells, free in the
  ground truth raster; for points (targets in metres), at least the safety radius from every person.
- Success: landed, and the touchdown at least the safety radius from the nearest person.
"""
import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from safety_pipeline.core.landing_fsm import LANDED_STATE_IN_AIR as IN_AIR
from safety_pipeline.core.landing_fsm import LANDED_STATE_LANDING as LANDING
from safety_pipeline.core.landing_fsm import LANDED_STATE_ON_GROUND as ON_GROUND
from safety_pipeline.core.landing_fsm import LANDED_STATE_TAKEOFF as TAKEOFF
from safety_pipeline.core.landing import OUTPUT_ACTIVE, OUTPUT_CANDIDATE, OUTPUT_INFLATED

# The authors' /occupancy_output convention, as the landing commander writes it.
OCCUPIED = OUTPUT_INFLATED
CANDIDATES = (OUTPUT_CANDIDATE, OUTPUT_ACTIVE)
# The authors' /Ground_Truth_Occupancy_Grid: occupied 100, or -128 where their evaluator marked a
# landing point on an occupied cell (-7 marks one on a free cell).
GROUND_TRUTH_OCCUPIED = (100, -128)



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


def people_raster(people, meta, shape, safety_radius):
    """Ground truth on the cells of a grid (``meta``, ``shape``): True where a cell centre is closer
    than ``safety_radius`` to a person, or the cell holds one. People outside mark what they reach."""
    people = np.asarray(people, float).reshape(-1, 2)
    out = np.zeros(shape, bool)
    if not len(people):
        return out
    reach = int(math.ceil(safety_radius / meta.resolution)) + 1
    offsets = np.arange(-reach, reach + 1)
    row0, col0 = meta.world_to_cell(people[:, 0], people[:, 1])
    rows = row0[:, None, None] + offsets[None, :, None]            # (N, K, 1)
    cols = col0[:, None, None] + offsets[None, None, :]            # (N, 1, K)
    x, y = meta.cell_centers(rows, cols)                            # (N, K, K) by broadcasting
    near = (x - people[:, 0, None, None]) ** 2 + (y - people[:, 1, None, None]) ** 2 < safety_radius ** 2
    near |= (rows == row0[:, None, None]) & (cols == col0[:, None, None])
    near &= (rows >= 0) & (rows < shape[0]) & (cols >= 0) & (cols < shape[1])
    rows, cols = np.broadcast_arrays(rows, cols)
    out[rows[near], cols[near]] = True
    return out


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


def evaluate_grid(grid, meta, people, safety_radius):
    """IoU, valid landing points and candidate count of one occupancy_output against the people."""
    truth = people_raster(people, meta, grid.shape, safety_radius)
    cand = candidates(grid)
    return GridEvaluation(iou(occupied(grid), truth), valid_percentage(~truth[cand]), int(np.count_nonzero(cand)))


def _finite_or_none(value):
    return None if value is None or not math.isfinite(value) else float(value)


class MissionEvaluator:
    """The evaluation of one mission, fed with timestamped inputs (times in s, any clock).

    Touchdown is the first ``ON_GROUND`` after the vehicle was seen airborne; the distance and the
    success are latched there. The descent is where ``landed_state`` is LANDING or the mode is
    AUTO.LAND while airborne; the smallest nearest-person distance in it is kept.
    """

    def __init__(self, safety_radius):
        self.safety_radius = safety_radius
        self.people = None              # latest ground truth, (N, 2); None before the first
        self.position = None            # latest vehicle (x, y, z)
        self.landed_state, self.mode = 0, ""
        self.grid = None                # GridEvaluation of the last map
        self.targets_valid = None       # valid % of the last map's targets
        self.airborne_seen = False
        self.touchdown = None           # {"time", "position", "distance", "success"}
        self.min_descent_distance = math.nan
        self.start_time = None
        self.evaluations = []           # (t, iou, valid %, land points, targets valid %) per map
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
        if landed_state is None:
            return False
        self.landed_state = landed_state
        if landed_state in (IN_AIR, TAKEOFF, LANDING):
            self.airborne_seen = True
        if landed_state == ON_GROUND and self.airborne_seen and self.touchdown is None:
            distance = self.nearest_distance()
            self.touchdown = {"time": t, "position": self.position, "distance": distance,
                              "success": is_success(True, distance, self.safety_radius)}
            return True
        return False

    def descending(self):
        airborne = self.landed_state in (IN_AIR, LANDING)
        return self.touchdown is None and airborne and (self.landed_state == LANDING or self.mode == "AUTO.LAND")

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
        self.grid = evaluate_grid(grid, meta, self.people, self.safety_radius)
        free = nearest_distances(targets, self.people) >= self.safety_radius
        self.targets_valid = valid_percentage(free)
        self.evaluations.append((t, self.grid.iou, self.grid.valid_percentage, self.grid.land_points,
                                 self.targets_valid))
        return self.grid

    def stats(self):
        """The figures of now (EvaluationStats' fields; NaN where undefined)."""
        nan = math.nan
        grid = self.grid or GridEvaluation(None, None, 0)
        touchdown = self.touchdown or {}
        return {
            "iou": nan if grid.iou is None else grid.iou,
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
        final = [e for e in self.evaluations if not touchdown or e[0] <= touchdown["time"]]
        last = final[-1] if final else (None, None, None, 0, None)
        ious = [e[1] for e in final if e[1] is not None]
        valids = [e[2] for e in final if e[2] is not None]
        series = list(zip(*self.evaluations)) if self.evaluations else [[]] * 5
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
            "iou_final": last[1],
            "valid_percentage": last[2],
            "land_points": last[3],
            "targets_valid_percentage": last[4],
            "iou_mean": float(np.mean(ious)) if ious else None,
            "valid_percentage_mean": float(np.mean(valids)) if valids else None,
            "evaluations": len(self.evaluations),
            "start_time": self.start_time,
            "end_time": end_time,
            "series": {"t": list(series[0]), "iou": list(series[1]), "valid_percentage": list(series[2]),
                       "land_points": list(series[3]), "targets_valid_percentage": list(series[4])},
            "trajectory": {"t": list(trajectory[0]), "x": list(trajectory[1]), "y": list(trajectory[2]),
                           "z": list(trajectory[3]),
                           "nearest_person_distance": [_finite_or_none(d) for d in trajectory[4]],
                           "landed_state": list(trajectory[5])},
        }
