"""Predicted occupancy of tracked people, ROS-free: tracks (core/tracking.py) in, grid cells and
path checks out, for the landing commander.

:func:`moving` keeps the velocity of a track only where it is at least a walking pace and
significant: a young track has a velocity so uncertain that, extrapolated until a touchdown
seconds away, noise reads as a walk. :class:`WalkingRule` applies it to the tracks seen and keeps
the decision for those coasting out of view.

:func:`predicted_cells` rasterises, for each track, the cells it may reach within a horizon: its
constant-velocity path widened by its body radius plus ``sigma`` standard deviations of the
predicted position (the covariance propagated along the path). :func:`path_cells` marks the cells
near each moving track's mean path over a time window and :func:`paths_reach` asks whether one
comes near a point (the landing commander's search and descent check until the expected
touchdown, seconds beyond what the discs cover). :class:`Sightings` keeps points for a while:
where standing people were found at a target after their tracks are lost, and the trails where
people walked, which :func:`trail_cells` rasterises.
"""
import cv2
import numpy as np

CHUNK_CELLS = 1 << 20  # cell-sample distances computed at once by predicted_cells (bounds its memory)


def predicted_cells(state, covariance, horizon, shape, resolution, origin_x, origin_y, lead=0.0,
                    person_radius=0.4, sigma=2.0, max_std=np.inf):
    """bool (h, w) grid of the cells the tracks may occupy from now until ``horizon`` s ahead.

    ``state`` (n, 4) x, y, vx, vy and ``covariance`` (n, 4, 4) of the tracks at their time;
    ``lead`` (s, >= 0) is how much older the tracks are than the grid, so the path runs over
    [0, lead + horizon] s of track time. Along each track's constant-velocity path every cell
    whose centre lies within ``person_radius + sigma * std`` of the predicted position is marked,
    std the square root of the largest eigenvalue of the propagated position covariance
    (P_pp + tau (P_pv + P_vp) + tau^2 P_vv; process noise not added), capped at ``max_std``: a
    track seen for the first times, or not seen for a second or two, has a velocity so uncertain
    that 3 s ahead its disc would cover every landing spot in sight. The path is sampled at
    steps of at most half a cell and half the body radius, so the union of the discs covers it;
    only the cells of each path's bounding box are examined.
    Grid convention of :mod:`safety_pipeline.conversions` (row = y, column = x).
    """
    height, width = shape
    mask = np.zeros((height, width), bool)
    state = np.asarray(state, dtype=float).reshape(-1, 4)
    covariance = np.asarray(covariance, dtype=float).reshape(-1, 4, 4)
    span = max(0.0, lead) + horizon
    step = min(0.5 * resolution, 0.5 * person_radius)
    for (x, y, vx, vy), P in zip(state, covariance):
        count = max(2, int(np.ceil(np.hypot(vx, vy) * span / step)) + 1)
        tau = np.linspace(0.0, span, count)
        cov = (P[None, :2, :2] + tau[:, None, None] * (P[None, :2, 2:] + P[None, 2:, :2])
               + (tau ** 2)[:, None, None] * P[None, 2:, 2:])
        radius = person_radius + sigma * np.minimum(np.sqrt(np.maximum(np.linalg.eigvalsh(cov)[:, -1], 0.0)), max_std)
        px, py = x + vx * tau, y + vy * tau
        # Only the cells of the path's bounding box (widened by the largest radius) are examined.
        reach = radius.max()
        row0, col0 = _cell(py.min() - reach, origin_y, resolution), _cell(px.min() - reach, origin_x, resolution)
        row1, col1 = _cell(py.max() + reach, origin_y, resolution), _cell(px.max() + reach, origin_x, resolution)
        row0, col0, row1, col1 = max(row0, 0), max(col0, 0), min(row1 + 1, height), min(col1 + 1, width)
        if row0 >= row1 or col0 >= col1:
            continue
        cy = origin_y + (np.arange(row0, row1) + 0.5) * resolution
        cx = origin_x + (np.arange(col0, col1) + 0.5) * resolution
        # the discs of several samples at once, in chunks of at most CHUNK_CELLS cell-sample pairs
        chunk = max(1, CHUNK_CELLS // ((row1 - row0) * (col1 - col0)))
        for k in range(0, len(tau), chunk):
            sx, sy, r = px[k:k + chunk], py[k:k + chunk], radius[k:k + chunk]
            dy2, dx2 = (cy[:, None] - sy) ** 2, (cx[:, None] - sx) ** 2   # (rows, samples), (columns, samples)
            mask[row0:row1, col0:col1] |= (dy2[:, None] + dx2[None] <= r * r).any(axis=2)
    return mask


def moving(state, covariance, min_speed, sigma):
    """``state`` (n, 4) x, y, vx, vy with the velocity of every track that does not move set to 0.
    A track moves when its speed is at least ``min_speed`` and at least ``sigma`` standard
    deviations of its velocity along its heading (``covariance`` (n, 4, 4))."""
    state = np.array(state, dtype=float).reshape(-1, 4)
    covariance = np.asarray(covariance, dtype=float).reshape(-1, 4, 4)
    speed = np.hypot(state[:, 2], state[:, 3])
    heading = state[:, 2:] / np.maximum(speed, 1e-12)[:, None]
    std = np.sqrt(np.maximum(np.einsum("ni,nij,nj->n", heading, covariance[:, 2:, 2:], heading), 0.0))
    state[(speed < max(min_speed, 1e-9)) | (speed < sigma * std), 2:] = 0.0
    return state


class WalkingRule:
    """:func:`moving` for the tracks seen in the latest cloud; a track coasting unseen keeps the
    decision made when it was last seen. Its velocity std grows while it is unseen, so the same test
    would take a walker's path away seconds after the walker leaves the camera's view, which is
    when the path matters; a standing person's track, velocity noise at the view's border
    included, stays standing."""

    def __init__(self, min_speed, sigma):
        self.min_speed, self.sigma = min_speed, sigma
        self._walked = {}   # track id -> walking when last seen

    def __call__(self, ids, state, covariance, last_seen):
        """``state`` (n, 4) with the velocity of every track that does not walk set to 0;
        ``last_seen`` (n,) s since each track's last detection (0: in this cloud)."""
        state = np.array(state, dtype=float).reshape(-1, 4)
        tested = moving(state, covariance, self.min_speed, self.sigma)
        walks = np.hypot(tested[:, 2], tested[:, 3]) > 0.0
        walked = np.array([self._walked.get(int(i), False) for i in ids], bool)
        walks = np.where(np.asarray(last_seen, dtype=float) <= 0.0, walks, walked)
        self._walked = {int(i): bool(w) for i, w in zip(ids, walks)}
        state[~walks, 2:] = 0.0
        return state


def paths_reaching(state, point, radius, start, end):
    """bool (n,): whether each track's constant-velocity mean path passes within ``radius`` of
    ``point`` (x, y) between ``start`` and ``end`` s after the tracks' time (``state`` (n, 4) x, y,
    vx, vy; a standing track is where it is)."""
    first, last = _segments(state, start, end)
    return _distance2(np.asarray(point, dtype=float)[None], first, last)[0] <= radius * radius


def paths_reach(state, point, radius, start, end):
    """Whether any track's mean path comes within ``radius`` of ``point`` (see :func:`paths_reaching`)."""
    return bool(paths_reaching(state, point, radius, start, end).any())


def path_cells(state, start, end, shape, resolution, origin_x, origin_y, radius):
    """bool (h, w) grid of the cells whose centre lies within ``radius`` of a moving track's mean
    path between ``start`` and ``end`` s after the tracks' time, standing tracks left out (the
    search's map holds them where they stand). Grid convention of
    :mod:`safety_pipeline.conversions` (row = y, column = x)."""
    height, width = shape
    mask = np.zeros((height, width), bool)
    state = np.asarray(state, dtype=float).reshape(-1, 4)
    walking = np.hypot(state[:, 2], state[:, 3]) > 0.0
    for first, last in zip(*_segments(state[walking], start, end)):
        low, high = np.minimum(first, last) - radius, np.maximum(first, last) + radius
        row0, col0 = max(_cell(low[1], origin_y, resolution), 0), max(_cell(low[0], origin_x, resolution), 0)
        row1 = min(_cell(high[1], origin_y, resolution) + 1, height)
        col1 = min(_cell(high[0], origin_x, resolution) + 1, width)
        if row0 >= row1 or col0 >= col1:
            continue
        cy, cx = np.meshgrid(origin_y + (np.arange(row0, row1) + 0.5) * resolution,
                             origin_x + (np.arange(col0, col1) + 0.5) * resolution, indexing="ij")
        centres = np.column_stack([cx.ravel(), cy.ravel()])
        near = _distance2(centres, first[None], last[None])[:, 0] <= radius * radius
        mask[row0:row1, col0:col1] |= near.reshape(cy.shape)
    return mask


class Sightings:
    """Points sighted at given stamps, each kept ``memory`` s after its sighting (0: none kept).

    The commander keeps two: where standing people were found at a landing target (a person the
    detector finds only from low altitude in a dense crowd, half hidden, is tracked during a
    descent and lost again once the vehicle climbs back; without this memory the search would
    choose the same target again and the descent would abort there again and again), and the
    trails of the people seen walking (people come back the way they went)."""

    def __init__(self, memory):
        self.memory = memory
        self._points = np.zeros((0, 3))   # stamp, x, y

    def add(self, stamp, points):
        """Sightings at ``stamp`` (s) of ``points`` (n, 2)."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        if self.memory > 0 and len(points):
            self._points = np.vstack([self._points, np.column_stack([np.full(len(points), stamp), points])])

    def at(self, stamp):
        """(n, 2) the points sighted within ``memory`` s before ``stamp``; older ones are dropped."""
        self._points = self._points[self._points[:, 0] >= stamp - self.memory]
        return self._points[self._points[:, 0] <= stamp, 1:]


def trail_cells(points, radius, shape, resolution, origin_x, origin_y):
    """bool (h, w) grid of the cells within ``radius`` of the cells that hold ``points`` (n, 2):
    a trail of positions sampled along people's walks, widened by their body radius (to within half
    a cell). Points outside the grid mark nothing. Grid convention of
    :mod:`safety_pipeline.conversions` (row = y, column = x)."""
    height, width = shape
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    if not (height and width and len(points)):
        return np.zeros((height, width), bool)
    cols = np.floor((points[:, 0] - origin_x) / resolution)
    rows = np.floor((points[:, 1] - origin_y) / resolution)
    inside = (cols >= 0) & (cols < width) & (rows >= 0) & (rows < height)
    mask = np.zeros((height, width), np.uint8)
    mask[rows[inside].astype(int), cols[inside].astype(int)] = 1
    reach = int(radius / resolution)
    offsets = np.arange(-reach, reach + 1)
    disc = (offsets[:, None] ** 2 + offsets[None] ** 2 <= (radius / resolution) ** 2).astype(np.uint8)
    return cv2.dilate(mask, disc).astype(bool)


def _segments(state, start, end):
    """(n, 2) first and last points of each track's mean path over [start, end] s."""
    state = np.asarray(state, dtype=float).reshape(-1, 4)
    return state[:, :2] + state[:, 2:] * start, state[:, :2] + state[:, 2:] * end


def _distance2(points, first, last):
    """(m, n) squared distances from points (m, 2) to the segments first (n, 2) -> last (n, 2)."""
    direction = last - first                                            # (n, 2)
    length2 = np.maximum(np.einsum("ij,ij->i", direction, direction), 1e-12)
    offset = points[:, None, :] - first[None]                           # (m, n, 2)
    along = np.clip(np.einsum("mni,ni->mn", offset, direction) / length2, 0.0, 1.0)
    gap = offset - along[..., None] * direction[None]
    return np.einsum("mni,mni->mn", gap, gap)


def _cell(value, origin, resolution):
    """Index of the cell containing ``value`` along one axis, clipped to a sane integer range."""
    return int(np.clip(np.floor((value - origin) / resolution), -2 ** 31, 2 ** 31))
