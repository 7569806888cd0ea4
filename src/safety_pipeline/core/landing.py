"""Landing-zone search (paper section III-C), ROS-free: numpy arrays in, candidates out.

Grid convention (see ``safety_pipeline.conversions``): ``grid[row, col]``, row = y, column = x,
values -1 unknown, 0..100 occupancy.

Safety map (Eq. 1-2)
    The paper convolves the obstacle indicator f with a mean kernel kappa: g = kappa * f. Here the
    kernel has side 2k+1 with k = ceil(safety_dist / resolution) (the paper's 3x3 is k = 1). A cell
    with g = 0 is free; 0 < g <= 1 has an obstacle within the kernel. For a binary f, {g > 0} is
    exactly the dilation of f by the (2k+1)x(2k+1) square; what runs is its complement, the
    erosion of the passable cells (OpenCV's separable SIMD morphology). The ``clearance`` mode
    uses the Euclidean distance instead: a cell is unsafe when its distance transform (distance
    from its centre to the nearest obstacle centre) is <= safety_dist, i.e. the dilation by the
    disc of that radius (thresholding the distance transform without computing all of it).
    Obstacles are occupied cells (>= occupied_threshold), unknown cells unless ``unknown_is_free``,
    and always everything beyond the map border (unseen): cells within the safety radius of an
    unknown cell or of the border are never candidates.

Candidates
    Every free cell on a lattice of the given stride (stride 1 = every cell), as flat indices into
    the grid (np.flatnonzero of the free mask); no Python loop over cells. Beyond
    ``max_candidates`` the stride is raised until the lattice holds at most that many (counted
    without building any index array), so the cost of the k-d tree is bounded whatever the map. With a
    ``selection_margin`` the candidates are the cells free within ``safety_dist + selection_margin``
    while a chosen target stays valid (and the descent goes on) as long as it is free within
    ``safety_dist``: a hysteresis, so that a person standing just outside the radius, whose points
    scatter by a few tenths of a metre, does not abort descent after descent.

Dynamic stride (Eq. 3-4): see :func:`stride_eq4` and :class:`StrideController`.

k-d tree: :class:`CandidateIndex` (scipy cKDTree over candidate cell centres in metres).

Grid bounds: :func:`grid_size_problem` and :func:`grid_origin_problem` refuse a grid whose
resolution, extent, cell count or position lies outside :class:`GridLimits`, before any work on it.
"""
import math
import time
from dataclasses import dataclass, field, replace

import cv2
import numpy as np
from scipy.spatial import cKDTree

SAFETY_MODES = ("kernel", "clearance")
SELECTIONS = ("nearest", "score")

# Float guard for ceil(): 2.0 / 0.25 must give 8, not 9.
_EPS = 1e-9


# The temporal octomap's remembered free cells (~memory > ~lifetime: seen free, but not within the
# lifetime): free for the search, not for beginning a descent.
REMEMBERED = 1

# The authors' /occupancy_output convention: safety inflation 100, candidates -120, active target
# -150, which does not fit int8: their grids carry it wrapped (two's complement, 106), so do ours.
OUTPUT_INFLATED, OUTPUT_CANDIDATE, OUTPUT_ACTIVE = 100, -120, -150 + 256
# Ours, with prediction: the cells people may reach and their safety inflation, where the map's own
# inflation does not reach (a keep-out of the plan, not a map of where people are: 99 is cyan in
# rviz's costmap colour scheme, 100 purple).
OUTPUT_PREDICTED = 99


def kernel_radius(safety_dist, resolution):
    """k = ceil(safety_dist / resolution): the kernel half side in cells."""
    return max(0, math.ceil(safety_dist / resolution - _EPS))


def safety_element(safety_dist, resolution, mode="kernel"):
    """uint8 structuring element of side 2k+1: the full square (kernel) or the disc (clearance)."""
    if mode not in SAFETY_MODES:
        raise ValueError(f"safety mode must be one of {', '.join(SAFETY_MODES)}, got {mode!r}")
    k = kernel_radius(safety_dist, resolution)
    if mode == "kernel":
        return np.ones((2 * k + 1, 2 * k + 1), np.uint8)
    radius = safety_dist / resolution
    dr, dc = np.mgrid[-k:k + 1, -k:k + 1]
    return (dr * dr + dc * dc <= radius * radius + _EPS).astype(np.uint8)


def passable_mask(grid, occupied_threshold=50, unknown_is_free=False):
    """bool (h, w): cells that are neither occupied (>= occupied_threshold) nor, unless
    ``unknown_is_free``, unknown (< 0). The obstacle indicator f of Eq. 1 is its complement."""
    grid = np.asarray(grid, dtype=np.int8)
    if unknown_is_free:
        return grid < occupied_threshold
    # Read as uint8, every negative value (unknown) becomes >= 128: one comparison does both tests.
    return grid.view(np.uint8) < occupied_threshold


def free_cells(passable, element, outside_blocked):
    """bool (h, w): cells whose whole element neighbourhood is passable, i.e. g = 0 in Eq. 2.

    The erosion of the passable cells by the element (the complement of the dilation of the
    obstacles); ``outside_blocked`` counts everything beyond the border as an obstacle.
    """
    mask = np.ascontiguousarray(passable, dtype=bool).view(np.uint8)
    if mask.size == 0:
        return np.zeros(mask.shape, bool)
    out = cv2.erode(mask, element, borderType=cv2.BORDER_CONSTANT, borderValue=int(not outside_blocked))
    return out.view(bool)


def free_mask(grid, resolution, safety_dist, mode="kernel", occupied_threshold=50, unknown_is_free=False):
    """bool (h, w): landing-safe cells (g = 0, known unless unknown_is_free, away from the border)."""
    passable = passable_mask(grid, occupied_threshold, unknown_is_free)
    element = safety_element(safety_dist, resolution, mode)
    return free_cells(passable, element, outside_blocked=True)


def sample_candidates(free, stride=1, offset=0):
    """Flat indices (int64, into ``free``) of the free cells on the lattice ``offset + i * stride``."""
    if stride < 1:
        raise ValueError(f"stride must be >= 1, got {stride}")
    offset = offset % stride
    if stride == 1:
        return np.flatnonzero(free)
    lattice = free[offset::stride, offset::stride]
    rows, cols = np.divmod(np.flatnonzero(lattice), max(lattice.shape[1], 1))
    return (offset + rows * stride) * free.shape[1] + offset + cols * stride


def budget_stride(free, stride, offset, max_candidates):
    """A stride >= ``stride`` whose lattice holds at most ``max_candidates`` free cells (``stride``
    itself when it does). Candidates thin as ~1/stride^2, so each try scales the stride by
    sqrt(count / budget), rounded up; the lattice cells are only counted (a strided view, no index
    array)."""
    while True:
        lattice = free[offset % stride::stride, offset % stride::stride]
        count = np.count_nonzero(lattice)
        if count <= max_candidates:
            return stride
        stride = max(stride + 1, math.ceil(stride * math.sqrt(count / max_candidates)))


def occupied_ratio(grid, occupied_threshold=50):
    """Share of occupied cells (the r of Eq. 3-4)."""
    grid = np.asarray(grid)
    return float(np.count_nonzero(grid >= occupied_threshold)) / grid.size if grid.size else 0.0


def stride_eq4(coef, kernel_side, height, width, ratio, target_ms):
    """Eq. 4 as printed: s = a * sqrt((b^2 h w - h w r) / T).

    b = kernel side (cells), h x w map size, r occupied ratio, T target time (ms), a = ``coef``.
    Note: Eq. 3 models the work as b^2 h w (1 - r) (only free cells are checked, each with a
    b x b kernel), whose solution would be s = a sqrt(b^2 h w (1 - r) / T); the printed Eq. 4
    subtracts h w r without the b^2 factor. This follows Eq. 4 as printed.
    """
    work = kernel_side * kernel_side * height * width - height * width * ratio
    return coef * math.sqrt(max(work, 0.0) / target_ms)


class StrideController:
    """The dynamic stride: Eq. 4, with the coefficient a taken from the measured times.

    The first update uses a = ``stride_coef``. A strided search costs ~1/s^2, so an update that
    took t ms at stride s would have met the target T at s* = s * sqrt(t / T); after every update
    a is set to the value for which Eq. 4 gives s* (changing by at most 2x per update, so one
    outlier cannot swing it). The stride is Eq. 4 rounded up, never below ``minimum_stride``: the
    smallest integer stride expected to meet the target (rounding to nearest would alternate
    between a stride that is too slow and one that is needlessly sparse).
    """

    def __init__(self, stride_coef, target_ms, minimum_stride=1):
        if stride_coef <= 0 or target_ms <= 0 or minimum_stride < 1:
            raise ValueError("stride_coef and target_ms must be > 0 and minimum_stride >= 1")
        self.coef = float(stride_coef)
        self.target_ms = float(target_ms)
        self.minimum_stride = int(minimum_stride)
        self.last_stride = self.minimum_stride
        self.last_scale = 0.0

    def stride(self, kernel_side, height, width, ratio):
        self.last_scale = stride_eq4(1.0, kernel_side, height, width, ratio, self.target_ms)
        value = self.coef * self.last_scale
        self.last_stride = max(self.minimum_stride, math.ceil(value - _EPS))
        return self.last_stride

    def record(self, measured_ms, stride=None):
        """Feed the measured time (ms) of the update that used ``last_stride`` (or ``stride``, when
        the candidate budget raised it)."""
        if self.last_scale <= 0.0:
            return
        ideal = (stride or self.last_stride) * math.sqrt(max(measured_ms, 1e-6) / self.target_ms)
        self.coef = min(2.0 * self.coef, max(0.5 * self.coef, ideal / self.last_scale))


def cell_centres(rows, cols, resolution, origin_x, origin_y):
    """(n, 2) map-frame (x, y) of the centres of cells (rows, cols)."""
    x = origin_x + (np.asarray(cols, np.float64) + 0.5) * resolution
    y = origin_y + (np.asarray(rows, np.float64) + 0.5) * resolution
    return np.column_stack([x, y])


def clearance(passable, rows, cols, resolution, cap):
    """Distance (m) from each cell centre to the nearest obstacle centre, capped at ``cap``.

    A vectorised look-up of the disc of radius ``cap`` around the few given cells (the published
    targets, the score pool): O(n * cap^2), not a distance transform of the whole map. Beyond the
    border counts as an obstacle (unseen).
    """
    rows = np.asarray(rows, np.int64)
    cols = np.asarray(cols, np.int64)
    reach = max(1, int(math.ceil(cap / resolution)))
    dr, dc = np.mgrid[-reach:reach + 1, -reach:reach + 1]
    dist = np.hypot(dr, dc).ravel() * resolution
    order = np.argsort(dist, kind="stable")
    dr, dc, dist = dr.ravel()[order], dc.ravel()[order], dist[order]
    keep = dist <= cap
    dr, dc, dist = dr[keep], dc[keep], dist[keep]
    r = rows[:, None] + dr[None, :]
    c = cols[:, None] + dc[None, :]
    height, width = passable.shape
    inside = (r >= 0) & (r < height) & (c >= 0) & (c < width)
    hit = ~inside
    hit[inside] = ~passable[r[inside], c[inside]]
    found = hit.any(axis=1)
    first = hit.argmax(axis=1)
    return np.where(found, dist[first], cap)


class CandidateIndex:
    """k-d tree over candidate cell centres (metres); nearest and next-nearest queries.

    ``flat``: candidate flat indices into a grid of ``shape`` (what sample_candidates returns).
    """

    def __init__(self, flat, shape, resolution, origin_x, origin_y):
        self.flat = np.asarray(flat, np.int64)
        self.rows, self.cols = np.divmod(self.flat, max(shape[1], 1))
        self.points = cell_centres(self.rows, self.cols, resolution, origin_x, origin_y)
        # Unbalanced and non-compact: built ~2.5x faster (measured here on 600k cells: 61 ms vs 162 ms).
        self.tree = cKDTree(self.points, balanced_tree=False, compact_nodes=False) if len(self.points) else None

    def __len__(self):
        return len(self.points)

    def nearest(self, x, y, count):
        """(indices, distances) of the ``count`` candidates nearest (x, y), nearest first."""
        if self.tree is None or count < 1:
            return np.empty(0, np.int64), np.empty(0)
        count = min(count, len(self.points))
        dist, idx = self.tree.query([x, y], k=count)
        return np.atleast_1d(idx).astype(np.int64), np.atleast_1d(dist).astype(np.float64)


def rank_targets(index, ref_x, ref_y, count, passable, resolution, selection="nearest",
                 clearance_weight=2.0, clearance_goal=4.0, pool=64):
    """Best ``count`` targets as (indices into ``index``, distances, clearances), best first.

    Clearances are capped at ``clearance_goal`` (a capped value means "at least").
    ``nearest``: by distance to the reference. ``score``: among the ``max(pool, count)`` nearest,
    by score = distance + clearance_weight * max(0, clearance_goal - clearance), i.e. every metre
    of clearance short of ``clearance_goal`` costs ``clearance_weight`` metres of extra flight.
    """
    if selection not in SELECTIONS:
        raise ValueError(f"selection must be one of {', '.join(SELECTIONS)}, got {selection!r}")
    size = count if selection == "nearest" else max(pool, count)
    idx, dist = index.nearest(ref_x, ref_y, size)
    clear = clearance(passable, index.rows[idx], index.cols[idx], resolution, clearance_goal)
    if selection == "score":
        score = dist + clearance_weight * np.maximum(0.0, clearance_goal - clear)
        order = np.argsort(score, kind="stable")[:count]
        idx, dist, clear = idx[order], dist[order], clear[order]
    return idx[:count], dist[:count], clear[:count]


@dataclass(frozen=True)
class SearchConfig:
    """Parameters of one landing-zone search (the node's ~parameters of the same names)."""

    safety_dist: float = 2.0
    safety_mode: str = "kernel"
    occupied_threshold: int = 50
    unknown_is_free: bool = False
    selection: str = "nearest"
    max_targets: int = 20
    score_clearance_weight: float = 2.0
    score_clearance_goal: float = 4.0
    score_pool: int = 64
    dynamic_stride: bool = False
    stride_coef: float = 0.02
    target_proc_time: float = 20.0
    minimum_stride: int = 1
    selection_margin: float = 0.0
    max_candidates: int = 1_000_000


@dataclass(frozen=True)
class GridLimits:
    """Bounds of an acceptable grid (the node's ~parameters of the same names)."""

    min_resolution: float = 0.05     # m
    max_resolution: float = 10.0     # m
    max_extent: float = 5000.0       # m: side of the grid, and distance of every corner from the frame origin
    max_cells: int = 9_000_000       # width x height


def grid_size_problem(width, height, resolution, limits):
    """None when a grid of ``width`` x ``height`` cells of ``resolution`` m fits ``limits``, else
    the text naming the bound broken and its parameter. Reads the numbers only: call it before
    touching the data (non-finite values fail every bound)."""
    if width * height > limits.max_cells:
        return (f"{width} x {height} = {width * height} cells exceed ~max_cells = {limits.max_cells} "
                "(raise it or publish a coarser grid)")
    if not limits.min_resolution <= resolution <= limits.max_resolution:
        return (f"resolution {resolution} m is outside ~min_resolution..~max_resolution = "
                f"{limits.min_resolution}..{limits.max_resolution} m")
    if not max(width, height) * resolution <= limits.max_extent:
        return (f"extent {width * resolution:.6g} x {height * resolution:.6g} m exceeds ~max_extent = "
                f"{limits.max_extent} m")
    return None


def grid_origin_problem(origin_x, origin_y, width, height, resolution, limits):
    """None when the whole grid (origin corner at (origin_x, origin_y) in the target frame) lies
    within ``max_extent`` of that frame's origin, else the text naming the bound."""
    corners = (origin_x, origin_y, origin_x + width * resolution, origin_y + height * resolution)
    if not all(abs(v) <= limits.max_extent for v in corners):
        return (f"grid origin ({origin_x:.6g}, {origin_y:.6g}) m puts cells farther than ~max_extent = "
                f"{limits.max_extent} m from the frame origin")
    return None


@dataclass
class SearchResult:
    """One map update: the free mask, the candidates, the ranked targets and the timings (ms)."""

    free: np.ndarray             # bool (h, w): free within safety_dist (a chosen target stays valid)
    passable: np.ndarray
    obstacles: np.ndarray        # bool (h, w): observed occupied cells (unknown is not an obstacle)
    remembered: np.ndarray       # bool (h, w): free cells not observed within the map's lifetime (REMEMBERED)
    element: np.ndarray          # the safety element of the search
    index: CandidateIndex
    stride: int
    targets: np.ndarray          # (n, 2) x, y in metres, best first
    distances: np.ndarray
    clearances: np.ndarray
    timings: dict = field(default_factory=dict)
    avoided: bool = False        # the search kept its ``avoided`` cells out (LandingSearch.update)

    resolution: float = 1.0
    origin_x: float = 0.0
    origin_y: float = 0.0

    def is_free(self, x, y):
        """Whether map point (x, y) lies in a landing-safe cell of this map (False outside it)."""
        col = int(math.floor((x - self.origin_x) / self.resolution))
        row = int(math.floor((y - self.origin_y) / self.resolution))
        height, width = self.free.shape
        return 0 <= row < height and 0 <= col < width and bool(self.free[row, col])

    def unobstructed(self, x, y):
        """Whether no observed obstacle of this map lies within the safety element around (x, y).

        Unknown cells and the map border do not count: the descent's re-check uses this, because a
        sinking camera's footprint shrinks and the cells at the edge of the safety radius expire to
        unknown without anything having been seen there."""
        return not self._any_within(self.obstacles, x, y)

    def seen_afresh(self, x, y):
        """Whether no cell within the safety element around (x, y) is only remembered free (seen free
        before the map's lifetime): the descent begins on fresh evidence only."""
        return not self._any_within(self.remembered, x, y)

    def _any_within(self, mask, x, y):
        col = int(math.floor((x - self.origin_x) / self.resolution))
        row = int(math.floor((y - self.origin_y) / self.resolution))
        k = self.element.shape[0] // 2
        height, width = mask.shape
        r0, r1, c0, c1 = max(row - k, 0), min(row + k + 1, height), max(col - k, 0), min(col + k + 1, width)
        if r0 >= r1 or c0 >= c1:
            return False
        element = self.element[r0 - row + k:r1 - row + k, c0 - col + k:c1 - col + k].astype(bool)
        return bool((mask[r0:r1, c0:c1] & element).any())

    @property
    def candidates(self):
        return len(self.index)


class LandingSearch:
    """Safety map -> candidates (stride) -> k-d tree -> ranked targets, timed per stage."""

    def __init__(self, config=SearchConfig()):
        self.config = config
        self.stride_controller = (StrideController(config.stride_coef, config.target_proc_time,
                                                   config.minimum_stride) if config.dynamic_stride else None)

    def update(self, grid, resolution, origin_x, origin_y, ref_x, ref_y, predicted=None, avoided=None):
        """``predicted``: optional bool (h, w) of cells people are predicted to reach. They block the
        choice of targets (free, candidates, clearance) but are no obstacles of the descent's
        re-check (``unobstructed``): a predicted path sweeps metres ahead of a walker, and in a
        crossing stream it reached every target during the descent (every descent aborted).
        ``avoided``: optional bool (h, w) of cells blocked in the same way only while a candidate is
        left off them (people's trails); where none is, the search ignores them
        (``SearchResult.avoided`` False; its timings add up both searches)."""
        if avoided is None or not np.any(avoided):
            return self._search(grid, resolution, origin_x, origin_y, ref_x, ref_y, predicted)
        blocked = np.asarray(avoided, bool) if predicted is None else np.asarray(predicted, bool) | avoided
        first = self._search(grid, resolution, origin_x, origin_y, ref_x, ref_y, blocked)
        if len(first.targets):
            return replace(first, avoided=True)
        result = self._search(grid, resolution, origin_x, origin_y, ref_x, ref_y, predicted)
        result.timings = {key: value + first.timings[key] for key, value in result.timings.items()}
        return result

    def _search(self, grid, resolution, origin_x, origin_y, ref_x, ref_y, blocked):
        cfg = self.config
        grid = np.asarray(grid)
        t0 = time.perf_counter()
        passable = passable_mask(grid, cfg.occupied_threshold, cfg.unknown_is_free)
        if blocked is not None:
            passable &= ~np.asarray(blocked, bool)
        element = safety_element(cfg.safety_dist, resolution, cfg.safety_mode)
        free = free_cells(passable, element, outside_blocked=True)
        if cfg.selection_margin > 0:
            selection_element = safety_element(cfg.safety_dist + cfg.selection_margin, resolution, cfg.safety_mode)
            selectable = free_cells(passable, selection_element, outside_blocked=True)
        else:
            selection_element, selectable = element, free
        t1 = time.perf_counter()
        k = selection_element.shape[0] // 2
        if self.stride_controller:
            ratio = occupied_ratio(grid, cfg.occupied_threshold)
            stride = self.stride_controller.stride(selection_element.shape[0], *grid.shape, ratio)
        else:
            stride = cfg.minimum_stride
        stride = budget_stride(selectable, stride, k, cfg.max_candidates)
        flat = sample_candidates(selectable, stride, offset=k)
        t2 = time.perf_counter()
        index = CandidateIndex(flat, grid.shape, resolution, origin_x, origin_y)
        t3 = time.perf_counter()
        idx, dist, clear = rank_targets(
            index, ref_x, ref_y, cfg.max_targets, passable, resolution, cfg.selection,
            cfg.score_clearance_weight, cfg.score_clearance_goal, cfg.score_pool)
        t4 = time.perf_counter()
        timings = {"safety_map_ms": (t1 - t0) * 1e3, "candidates_ms": (t2 - t1) * 1e3,
                   "kdtree_ms": (t3 - t2) * 1e3, "query_ms": (t4 - t3) * 1e3, "total_ms": (t4 - t0) * 1e3}
        if self.stride_controller:
            self.stride_controller.record(timings["total_ms"], stride)
        obstacles = ~passable_mask(grid, cfg.occupied_threshold, unknown_is_free=True)
        return SearchResult(free=free, passable=passable, obstacles=obstacles, remembered=grid == REMEMBERED,
                            element=element, index=index,
                            stride=stride,
                            targets=index.points[idx], distances=dist, clearances=clear, timings=timings,
                            resolution=resolution, origin_x=origin_x, origin_y=origin_y)


def occupancy_output(grid, result, occupied_threshold, active_cell=None, predicted=None):
    """int8 (h, w): ``grid`` with the safety inflation of its observed obstacles as 100, the
    candidates of ``result`` as -120 and the active target's cell (row, col) as the wrapped -150;
    given ``predicted`` (bool (h, w), the cells people may reach), those cells and their safety
    inflation as OUTPUT_PREDICTED where the map's own inflation does not reach."""
    out = np.array(grid, dtype=np.int8)
    inflated = ~free_cells(out < occupied_threshold, result.element, outside_blocked=False)
    if predicted is not None:
        out[~free_cells(~np.asarray(predicted, bool), result.element, outside_blocked=False)] = OUTPUT_PREDICTED
    out[inflated] = OUTPUT_INFLATED
    out.ravel()[result.index.flat] = OUTPUT_CANDIDATE
    if active_cell is not None:
        row, col = active_cell
        if 0 <= row < out.shape[0] and 0 <= col < out.shape[1]:
            out[row, col] = OUTPUT_ACTIVE
    return out
