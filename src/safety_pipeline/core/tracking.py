"""People tracking, ROS-free: map-frame points in, tracks out.

Tracker
    One constant-velocity Kalman filter per person, state (x, y, vx, vy) in the map frame, all
    tracks held in stacked arrays so that a step for 50 people is a handful of numpy calls.
    Every :meth:`Tracker.step` (one point cloud at time t):

    1. drops non-finite points and merges detections closer than ``merge_radius`` (duplicates of
       one person: connected components of the close pairs, replaced by their mean; O(n log n) in
       the number of points, so a hostile cloud costs what its size costs);
    2. deletes tracks not seen for longer than ``max_age`` s, except a confirmed track whose
       predicted position lies outside the camera's view (``in_view``, when given): not seeing a
       person the camera cannot see says nothing, so it coasts on, up to ``max_coast`` s unseen
       (the sinking camera's view shrinks inside the safety radius near the ground, and a walker
       seen from higher up is still heading for the spot);
    3. predicts every track to t (white-acceleration process noise ``process_noise``); the
       standard deviations of position and velocity are then capped at ``max_position_std`` and
       ``max_velocity_std`` (P <- D P D with a diagonal D <= 1, which keeps P positive
       semi-definite), so that gaps of seconds neither blow up the covariance nor widen the gate
       without bound;
    4. associates tracks and detections by the Hungarian method
       (``scipy.optimize.linear_sum_assignment``) on the squared Mahalanobis distance, pairs
       beyond ``gate`` (Mahalanobis, in sigmas) refused;
    5. updates the matched tracks; a track matched again after more than ``max_age`` s unseen (it
       coasted out of view) restarts its velocity as a new track's (0, ``initial_velocity_std``):
       the jump from where it was last seen says nothing about how the person walked unseen, and
       carried into the velocity it made a standing person's track "walk" at 2 m/s when it took
       over a detection in a group; a tentative track that misses a cloud is deleted, one matched
       ``min_hits`` times in a row is confirmed; every unmatched detection starts a tentative
       track (so a burst of false positives only makes tentative tracks that die at once);
    6. deletes a track that has come within ``merge_radius`` of an older confirmed one (one
       person, two tracks: the older id survives).

Stamps
    The people_tracker node checks a cloud's stamp against now with ``core.stamps.stamp_problem``
    before any tf lookup (the temporal octomap's C++ core has the same rule).
"""
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import Delaunay, cKDTree

# Cost of a refused pair in the assignment (larger than any gated squared distance).
_REFUSED = 1e12


@dataclass(frozen=True)
class TrackerConfig:
    """Parameters of the tracker (the people_tracker node's ~parameters of the same names)."""

    min_hits: int = 4                 # consecutive matches that confirm a track
    max_age: float = 3.0              # s without a match before a track is deleted
    gate: float = 3.5                 # Mahalanobis distance (sigmas) beyond which a pair is refused
    merge_radius: float = 0.5         # m, detections (and tracks) closer than this are one person
    process_noise: float = 0.4        # m/s^2, std of the white acceleration of the CV model
    measurement_noise: float = 0.2    # m, std of a detection's position
    initial_velocity_std: float = 1.5  # m/s, velocity std of a new track
    max_position_std: float = 2.0     # m, cap of the position std
    max_velocity_std: float = 2.0     # m/s, cap of the velocity std
    max_coast: float = 15.0           # s an unseen confirmed track out of the camera's view is kept
    border_noise: float = 1.0         # m, std of a detection in the image's border band (may be cut by the border)

    def check(self):
        """Raise ValueError naming the first out-of-range field."""
        rules = [("min_hits", self.min_hits >= 1, ">= 1"),
                 ("max_coast", self.max_coast >= self.max_age, f">= max_age ({self.max_age})")]
        for name in ("max_age", "gate", "merge_radius", "process_noise", "measurement_noise",
                     "initial_velocity_std", "max_position_std", "max_velocity_std", "border_noise"):
            rules.append((name, getattr(self, name) > 0, "> 0"))
        for name, ok, expectation in rules:
            if not ok:
                raise ValueError(f"{name} = {getattr(self, name)!r} is out of range: must be {expectation}")


@dataclass(frozen=True)
class Tracks:
    """Snapshot of the tracks at ``time``: arrays with one row per track."""

    time: float
    ids: np.ndarray          # (n,) int64
    state: np.ndarray        # (n, 4) x, y, vx, vy (m, m/s)
    covariance: np.ndarray   # (n, 4, 4)
    hits: np.ndarray         # (n,) matches so far
    confirmed: np.ndarray    # (n,) bool
    unseen: np.ndarray       # (n,) s since the last detection

    def __len__(self):
        return len(self.ids)


def clean_points(points, merge_radius, border=None):
    """(m, 2) finite x, y of ``points`` ((N, >=2) array), detections closer than ``merge_radius``
    merged into their mean (connected components of the close pairs, in the order of their first
    point; see :func:`_components`), and (m,) bool: whether every point of a detection lies in the
    image's border band (``border``, (N,) bool; None: none does)."""
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or points.shape[1] < 2:
        raise ValueError(f"points must have shape (N, 2) or (N, 3), got {points.shape}")
    border = np.zeros(len(points), bool) if border is None else np.asarray(border, bool)
    if border.shape != (len(points),):
        raise ValueError(f"border must have shape ({len(points)},), got {border.shape}")
    finite = np.isfinite(points[:, :2]).all(axis=1)
    xy, border = points[finite, :2], border[finite]
    if len(xy) < 2:
        return xy, border
    label = _components(xy, merge_radius)
    if np.array_equal(label, np.arange(len(xy))):
        return xy, border
    _, label = np.unique(label, return_inverse=True)
    count = label.max() + 1
    sizes = np.bincount(label, minlength=count)
    merged = np.stack([np.bincount(label, xy[:, 0], count), np.bincount(label, xy[:, 1], count)], axis=1)
    return merged / sizes[:, None], np.bincount(label, border, count) == sizes


# Up to this many points every close pair is listed (at most 2016 pairs); beyond, see _components.
_FEW_POINTS = 64


def _components(xy, radius):
    """(n,) for each point of ``xy`` the smallest index in its connected component of the graph of
    the pairs at most ``radius`` apart (single linkage).

    Few points: the close pairs of a k-d tree, the smallest index propagated along them (a few
    vectorised passes, cheaper than a sparse graph for a handful). Many: coincident points are one,
    and the components are those of the Delaunay triangulation's edges no longer than ``radius``
    (the Euclidean minimum spanning tree is a subgraph of the triangulation): O(n log n), where the
    close pairs of 16,000 points on one spot (a hostile cloud) number 1.3e8.
    """
    if len(xy) <= _FEW_POINTS:
        return _pair_components(xy, radius)
    unique, inverse = np.unique(xy, axis=0, return_inverse=True)
    if len(unique) <= _FEW_POINTS:
        label = _pair_components(unique, radius)
    else:
        # QJ: joggled input, so that collinear or cocircular points still triangulate.
        simplices = Delaunay(unique, qhull_options="QJ").simplices
        edges = np.concatenate([simplices[:, [0, 1]], simplices[:, [1, 2]], simplices[:, [0, 2]]])
        gap = unique[edges[:, 0]] - unique[edges[:, 1]]
        edges = edges[np.einsum("ij,ij->i", gap, gap) <= radius * radius]
        graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(len(unique), len(unique)))
        label = connected_components(graph, directed=False)[1]
    label = label[np.ravel(inverse)]
    smallest = np.full(label.max() + 1, len(xy))
    np.minimum.at(smallest, label, np.arange(len(xy)))
    return smallest[label]


def _pair_components(xy, radius):
    """:func:`_components` for few points."""
    label = np.arange(len(xy))
    pairs = cKDTree(xy).query_pairs(radius, output_type="ndarray")
    if len(pairs) == 0:
        return label
    a, b = pairs[:, 0], pairs[:, 1]
    while True:
        low = np.minimum(label[a], label[b])
        if np.array_equal(low, label[a]) and np.array_equal(low, label[b]):
            return label
        np.minimum.at(label, a, low)
        np.minimum.at(label, b, low)


class Tracker:
    """Multi-person tracker: constant-velocity Kalman filters, Hungarian association (see module)."""

    def __init__(self, config=TrackerConfig()):
        config.check()
        self.config = config
        self.time = None
        self.next_id = 1
        self.ids = np.zeros(0, np.int64)
        self.x = np.zeros((0, 4))
        self.P = np.zeros((0, 4, 4))
        self.hits = np.zeros(0, np.int64)
        self.confirmed = np.zeros(0, bool)
        self.last_seen = np.zeros(0)
        self._cap = np.array([config.max_position_std] * 2 + [config.max_velocity_std] * 2)
        self._P0 = np.diag([0.0, 0.0] + [config.initial_velocity_std ** 2] * 2)   # + the detection's variance

    def tracks(self, confirmed_only=True):
        """The current tracks (confirmed only by default)."""
        keep = self.confirmed if confirmed_only else np.ones(len(self.ids), bool)
        now = self.time if self.time is not None else 0.0
        return Tracks(now, self.ids[keep], self.x[keep].copy(), self.P[keep].copy(), self.hits[keep].copy(),
                      self.confirmed[keep].copy(), now - self.last_seen[keep])

    def step(self, points, t, in_view=None, border=None):
        """Process one cloud of person points (map frame, (N, 2) or (N, 3)) taken at ``t`` (s);
        ``in_view``: optional function of (n, 2) map positions -> bool (n,), whether the camera of
        this cloud sees them (None: it sees every track); ``border``: optional (N,) bool, the points
        in the image's border band. A person there may be cut by the border, and its box centre, so
        its point, moves with the cut: those detections count with ``border_noise`` instead of
        ``measurement_noise``, so that a standing person cut by the border gets little velocity,
        while a person walking in through the band is tracked from its first detection.

        Returns the confirmed tracks. Raises ValueError for a time before the previous cloud's
        (the state is left as it was).
        """
        t = float(t)
        if not np.isfinite(t):
            raise ValueError(f"time is not finite: {t}")
        if self.time is not None and t < self.time:
            raise ValueError(f"time {t:.3f} s is before the previous cloud's {self.time:.3f} s")
        cfg = self.config
        z, in_border = clean_points(points, cfg.merge_radius, border)
        variance = np.where(in_border, cfg.border_noise, cfg.measurement_noise) ** 2
        unseen = t - self.last_seen
        stale = unseen > cfg.max_age
        if in_view is not None and (stale & self.confirmed).any():
            ahead = t - (self.time if self.time is not None else t)
            stale &= ~self.confirmed | np.asarray(in_view(self.x[:, :2] + ahead * self.x[:, 2:]), bool)
        self._delete(stale | (unseen > cfg.max_coast))
        if self.time is not None:
            self._predict(t - self.time)
        self.time = t
        rows, cols = self._associate(z, variance)
        self._update(rows, z[cols], variance[cols], t)
        missed = np.ones(len(self.ids), bool)
        missed[rows] = False
        self._delete(missed & ~self.confirmed)
        unmatched = np.ones(len(z), bool)
        unmatched[cols] = False
        self._birth(z[unmatched], variance[unmatched], t)
        self._suppress_duplicates()
        return self.tracks()

    # ------------------------------------------------------------------ filter steps
    def _predict(self, dt):
        if dt <= 0.0 or len(self.ids) == 0:
            return
        F = np.eye(4)
        F[0, 2] = F[1, 3] = dt
        q = self.config.process_noise ** 2
        self.x = self.x @ F.T
        P = F @ self.P @ F.T
        # White-acceleration noise of the constant-velocity model, per axis [[dt^3/3, dt^2/2], [dt^2/2, dt]].
        for i in (0, 1):
            P[:, i, i] += q * dt ** 3 / 3.0
            P[:, i, i + 2] += q * dt ** 2 / 2.0
            P[:, i + 2, i] += q * dt ** 2 / 2.0
            P[:, i + 2, i + 2] += q * dt
        std = np.sqrt(np.diagonal(P, axis1=1, axis2=2))
        scale = np.minimum(1.0, self._cap / np.maximum(std, 1e-12))
        self.P = P * scale[:, :, None] * scale[:, None, :]

    def _associate(self, z, variance):
        """(track rows, detection columns) of the accepted pairs; ``variance`` (m,) of each detection."""
        if len(self.ids) == 0 or len(z) == 0:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        S = self.P[:, None, :2, :2] + variance[None, :, None, None] * np.eye(2)   # (n, m, 2, 2)
        S_inv = np.linalg.inv(S)
        d = z[None, :, :] - self.x[:, None, :2]                      # (n, m, 2)
        cost = np.einsum("nmi,nmij,nmj->nm", d, S_inv, d)
        gate = self.config.gate ** 2
        cost = np.where(cost <= gate, cost, _REFUSED)
        rows, cols = linear_sum_assignment(cost)
        ok = cost[rows, cols] <= gate
        return rows[ok], cols[ok]

    def _update(self, rows, z, variance, t):
        if len(rows) == 0:
            return
        x, P = self.x[rows], self.P[rows]
        regained = t - self.last_seen[rows] > self.config.max_age
        x[regained, 2:] = 0.0
        P[regained, 2:, :] = P[regained, :, 2:] = 0.0
        P[regained, 2:, 2:] = self._P0[2:, 2:]
        S = P[:, :2, :2] + variance[:, None, None] * np.eye(2)
        K = P[:, :, :2] @ np.linalg.inv(S)                            # (k, 4, 2)
        self.x[rows] = x + np.einsum("kij,kj->ki", K, z - x[:, :2])
        P = P - K @ P[:, :2, :]
        self.P[rows] = 0.5 * (P + P.transpose(0, 2, 1))
        self.hits[rows] += 1
        self.last_seen[rows] = t
        self.confirmed[rows] |= self.hits[rows] >= self.config.min_hits

    def _birth(self, z, variance, t):
        n = len(z)
        if n == 0:
            return
        P0 = np.repeat(self._P0[None], n, axis=0)
        P0[:, 0, 0] = P0[:, 1, 1] = variance
        self.ids = np.concatenate([self.ids, np.arange(self.next_id, self.next_id + n)])
        self.next_id += n
        self.x = np.concatenate([self.x, np.column_stack([z, np.zeros((n, 2))])])
        self.P = np.concatenate([self.P, P0])
        self.hits = np.concatenate([self.hits, np.ones(n, np.int64)])
        self.confirmed = np.concatenate([self.confirmed, np.full(n, self.config.min_hits <= 1)])
        self.last_seen = np.concatenate([self.last_seen, np.full(n, t)])

    def _suppress_duplicates(self):
        """Delete every track within merge_radius of an older confirmed track."""
        if len(self.ids) < 2:
            return
        pairs = cKDTree(self.x[:, :2]).query_pairs(self.config.merge_radius, output_type="ndarray")
        if len(pairs) == 0:
            return
        # Rows are in birth order (ids ascending): the first of a pair is the older track.
        older, newer = pairs.min(axis=1), pairs.max(axis=1)
        doomed = np.zeros(len(self.ids), bool)
        doomed[newer[self.confirmed[older]]] = True
        self._delete(doomed)

    def _delete(self, mask):
        if not mask.any():
            return
        keep = ~mask
        self.ids, self.x, self.P = self.ids[keep], self.x[keep], self.P[keep]
        self.hits, self.confirmed, self.last_seen = self.hits[keep], self.confirmed[keep], self.last_seen[keep]
