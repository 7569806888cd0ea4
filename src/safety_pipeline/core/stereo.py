"""Stereo matching of left/right detections and their triangulation (rectified pair, ROS-free).

Geometry comes from the two CameraInfo ``P`` matrices of a rectified pair: a point at depth Z
(left optical frame) appears in both images on the same row, ``fx * baseline / Z`` pixels
apart (the disparity, after removing each image's principal point). The baseline is
``|Tx_right - Tx_left| / fx`` (``Tx = P[0, 3]``): sensor_msgs/CameraInfo gives the right camera
``Tx = -fx * baseline``, some drivers the opposite sign; the right camera is taken on the left
optical frame's +x either way.

1. :func:`match_boxes` pairs detections one-to-one by the Hungarian method
   (``scipy.optimize.linear_sum_assignment``) over the pairs that satisfy the epipolar constraint
   (box centres within ``row_tolerance`` rows) and whose disparity lies in the range of depths
   ``[min_range, max_range]``; among those the cost is the row difference, the box size ratio and
   the mean-colour difference (appearance).
2. :func:`refine_disparity` measures each matched pair's disparity to a fraction of a pixel by
   normalised cross-correlation of the left box on the right image's rows, then a 1-D
   Lucas-Kanade on the colour patches, its fixed point solved in closed form (box centres from
   two separate detections are too coarse: one pixel of disparity is metres of depth at 10 m); a pair
   whose disparity cannot be measured so, or implies a depth outside the range, is not triangulated.
3. :func:`triangulate` (``cv2.triangulatePoints``); with the camera pose in the ground frame a
   triangulated point whose height above the ground lies outside ``point_heights`` (people stand
   on the ground: a wrong disparity puts it metres along the ray) counts as implausible; then
   :func:`intersect_plane` (the ground fallback: the box centre's ray on a horizontal plane; a
   fallback point within DUPLICATE_RADIUS of a point already placed is left out).
"""
from dataclasses import dataclass

import cv2
import numpy as np
from scipy.optimize import linear_sum_assignment

INFEASIBLE = 1e9
MIN_PATCH = 5      # px: smaller boxes are grown to this side before correlation
MIN_SCORE = 0.5    # correlation below which a pair's disparity counts as not measured
DUPLICATE_RADIUS = 0.5  # m: a fallback point this close to a point already placed is left out


class GeometryError(ValueError):
    """Projection matrices that do not describe a rectified stereo pair."""


@dataclass(frozen=True)
class StereoGeometry:
    P_left: np.ndarray
    P_right: np.ndarray

    @staticmethod
    def from_P(P_left, P_right):
        """Check two 3x4 projections of a rectified pair (left first); GeometryError names the fault."""
        P = []
        for side, m in (("left", P_left), ("right", P_right)):
            m = np.asarray(m, dtype=float)
            if m.size != 12 or not np.all(np.isfinite(m)):
                raise GeometryError(f"{side} P must be 12 finite numbers")
            m = m.reshape(3, 4)
            if m[0, 0] <= 0 or m[1, 1] <= 0 or not np.allclose(m[2], [0, 0, 1, 0]):
                raise GeometryError(f"{side} P is not a rectified projection (fx, fy > 0, last row 0 0 1 0): "
                                    f"{m.ravel().tolist()}")
            P.append(m)
        if not (np.isclose(P[0][0, 0], P[1][0, 0]) and np.isclose(P[0][1, 1], P[1][1, 1])
                and np.isclose(P[0][1, 2], P[1][1, 2])):
            raise GeometryError("left and right P differ in fx, fy or cy: not a rectified pair")
        fx_baseline = abs(P[1][0, 3] - P[0][0, 3])
        if fx_baseline < 1e-6 * P[0][0, 0]:
            raise GeometryError(
                f"right P[0,3] is {P[1][0, 3]} (left {P[0][0, 3]}): no stereo baseline; the right camera's "
                "P[0,3] must be -fx * baseline (m). A Gazebo stereo camera publishes 0 without hackBaseline: "
                "add <hackBaseline>BASELINE_M</hackBaseline> to its camera plugin in the SDF/URDF")
        P[1][0, 3] = P[0][0, 3] - fx_baseline  # the sign of sensor_msgs/CameraInfo
        return StereoGeometry(P[0], P[1])

    @property
    def fx_baseline(self):
        """fx * baseline (> 0)."""
        return self.P_left[0, 3] - self.P_right[0, 3]

    def disparity(self, u_left, u_right):
        return (u_left - self.P_left[0, 2]) - (u_right - self.P_right[0, 2])

    def right_u(self, u_left, disparity):
        return u_left - self.P_left[0, 2] + self.P_right[0, 2] - disparity

    def depth(self, disparity):
        with np.errstate(divide="ignore"):
            return np.where(disparity > 0, self.fx_baseline / np.maximum(disparity, 1e-12), np.inf)


# Rotation of the left optical frame (z forward, x right, y down) into the camera body frame at the
# same origin (REP 103: x forward, y left, z up): body x = optical z, y = -optical x, z = -optical y.
BODY_FROM_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
CONVENTIONS = ("optical", "body")


def frame_from_optical(convention):
    """4x4 transform left optical frame -> the images' frame of ``convention`` (one of CONVENTIONS)."""
    if convention not in CONVENTIONS:
        raise ValueError(f"camera convention {convention!r} is not one of {', '.join(CONVENTIONS)}")
    T = np.eye(4)
    if convention == "body":
        T[:3, :3] = BODY_FROM_OPTICAL
    return T


def centres(xyxy):
    xyxy = np.asarray(xyxy, dtype=float).reshape(-1, 4)
    return (xyxy[:, :2] + xyxy[:, 2:]) / 2.0


def mean_colours(image, xyxy):
    """Mean colour of the inner half of each box (n, channels): the appearance tie-breaker."""
    image = image if image.ndim == 3 else image[..., None]
    h, w, channels = image.shape
    x0, y0, x1, y1 = np.asarray(xyxy, dtype=float).reshape(-1, 4).T
    cx, cy, hw, hh = (x0 + x1) / 2, (y0 + y1) / 2, np.maximum((x1 - x0) / 4, 0.5), np.maximum((y1 - y0) / 4, 0.5)
    a, c = np.clip(np.floor(cx - hw), 0, w - 1).astype(int), np.clip(np.floor(cy - hh), 0, h - 1).astype(int)
    b = np.maximum(np.clip(np.ceil(cx + hw), 1, w).astype(int), a + 1)
    d = np.maximum(np.clip(np.ceil(cy + hh), 1, h).astype(int), c + 1)
    table = cv2.integral(image).reshape(h + 1, w + 1, channels)   # sums over every top-left rectangle
    sums = table[d, b] - table[c, b] - table[d, a] + table[c, a]
    return sums / ((b - a) * (d - c))[:, None]


def match_boxes(geometry, left, right, row_tolerance, min_range, max_range,
                colours_left=None, colours_right=None, size_weight=1.0, appearance_weight=1.0):
    """``(pairs (k, 2) of indices left/right, unmatched left indices, unmatched right indices)``.

    ``left``/``right`` are (n, 4) / (m, 4) xyxy boxes. A pair is feasible when the box centres lie
    within ``row_tolerance`` rows and their disparity, with the same tolerance, implies a depth in
    [min_range, max_range]; the feasible pairs of least total cost win (Hungarian).
    """
    left, right = np.asarray(left, float).reshape(-1, 4), np.asarray(right, float).reshape(-1, 4)
    n, m = len(left), len(right)
    if n == 0 or m == 0:
        return np.zeros((0, 2), np.int64), np.arange(n), np.arange(m)
    cl, cr = centres(left), centres(right)
    rows = np.abs(cl[:, None, 1] - cr[None, :, 1])
    disparity = geometry.disparity(cl[:, None, 0], cr[None, :, 0])
    d_min, d_max = geometry.fx_baseline / max_range, geometry.fx_baseline / min_range
    feasible = (rows <= row_tolerance) & (disparity >= d_min - row_tolerance) & (disparity <= d_max + row_tolerance)
    size_l = np.maximum(left[:, 2:] - left[:, :2], 1.0)
    size_r = np.maximum(right[:, 2:] - right[:, :2], 1.0)
    size = np.abs(np.log(size_l[:, None, :] / size_r[None, :, :])).sum(axis=2)
    cost = rows / max(row_tolerance, 1e-6) + size_weight * size
    if colours_left is not None and colours_right is not None and appearance_weight > 0:
        diff = np.linalg.norm(np.asarray(colours_left)[:, None] - np.asarray(colours_right)[None], axis=2)
        cost = cost + appearance_weight * diff / (255.0 * np.sqrt(np.asarray(colours_left).shape[1]))
    cost = np.where(feasible, cost, INFEASIBLE)
    rows_i, cols_i = linear_sum_assignment(cost)
    ok = feasible[rows_i, cols_i]
    pairs = np.column_stack([rows_i[ok], cols_i[ok]]).astype(np.int64)
    return pairs, np.setdiff1d(np.arange(n), pairs[:, 0]), np.setdiff1d(np.arange(m), pairs[:, 1])


def refine_disparity(geometry, left, right, box, disparity, search, limits=(0.0, np.inf), grays=None):
    """Sub-pixel disparity of the left ``box`` (xyxy) near ``disparity`` (+- ``search`` px, within
    ``limits``, the (min, max) disparity of the admissible depths).

    ``left``/``right`` are BGR (or mono) images, ``grays`` their grey images when the caller has
    them (:meth:`StereoMatcher.match` converts a pair once for all its boxes). The box (grown to
    MIN_PATCH) is first correlated (``cv2.TM_CCOEFF_NORMED`` on grey) along its rows of the right
    image, the peak refined by a parabola; then the Lucas-Kanade fixed point on the colour patches,
    right image sampled linearly (:func:`_subpixel_shift`), removes the parabola's pull towards
    whole pixels. Returns
    ``(disparity, score)``; ``disparity`` is NaN (not measurable: the pair is not triangulated) when the patch or the
    search window leaves the image, the patch is flat, the peak lies on the window's edge or
    scores below MIN_SCORE.
    """
    h, w = left.shape[:2]
    cx, cy = (box[0] + box[2]) / 2, (box[1] + box[3]) / 2
    half_w, half_h = max((box[2] - box[0]) / 2, MIN_PATCH / 2), max((box[3] - box[1]) / 2, MIN_PATCH / 2)
    x0, x1 = int(np.floor(cx - half_w)), int(np.ceil(cx + half_w))
    y0, y1 = max(int(np.floor(cy - half_h)), 0), min(int(np.ceil(cy + half_h)), h)
    principal = geometry.P_left[0, 2] - geometry.P_right[0, 2]
    low, high = max(disparity - search, limits[0]), min(disparity + search, limits[1])
    # right-image columns the patch may cover (u_right = u_left - principal - disparity), inside the image
    s0 = max(int(np.floor(x0 - principal - high)), 1)
    s1 = min(int(np.ceil(x1 - principal - low)), w - 1)
    if x0 < 0 or x1 > w or s1 - s0 < x1 - x0 + 2 or y1 - y0 < 3:
        return float("nan"), 0.0
    gray_l, gray_r = grays or (_gray(left), _gray(right))
    patch = gray_l[y0:y1, x0:x1]
    if float(patch.std()) < 1e-3:
        return float("nan"), 0.0
    response = cv2.matchTemplate(gray_r[y0:y1, s0:s1], patch, cv2.TM_CCOEFF_NORMED)[0]
    k = int(np.argmax(response))
    score = float(response[k])
    if score < MIN_SCORE or k == 0 or k == len(response) - 1:
        return float("nan"), score
    a, b, c = response[k - 1], response[k], response[k + 1]
    denominator = a - 2 * b + c
    offset = 0.5 * (a - c) / denominator if denominator < 0 else 0.0
    shift = x0 - (s0 + k + offset)  # how far the patch moved from left to right
    return float(_subpixel_shift(left, right, (x0, y0, x1, y1), shift) - principal), score


def _subpixel_shift(left, right, window, shift):
    """The horizontal shift, within 1 px of ``shift``, of ``window`` (x0, y0, x1, y1) of ``left`` in
    ``right`` at which the zero-mean colour patches agree to first order: the right image, sampled
    linearly between its columns, leaves a residual orthogonal to its own (central-difference)
    gradient, the fixed point of a 1-D Lucas-Kanade. ``shift`` itself when no such point lies
    within 1 px (it left the correlation peak).

    Solved in closed form rather than iterated: on each pixel interval the linear sample and its
    gradient are linear in the fraction of the way between two columns, so the condition is a
    quadratic in it, whose terms are dot products of the patch and the right image's windows at
    whole-pixel shifts (one small Gram matrix). Among several roots the one of least squared
    difference wins.
    """
    x0, y0, x1, y1 = window
    width = x1 - x0
    # whole-pixel shifts j: the interval [j - 1, j] blends the windows at shifts j and j - 1; the gradient needs j +- 2
    j_min = max(int(np.floor(shift)), x1 + 2 - right.shape[1])
    j_max = min(int(np.ceil(shift + 1)), x0 - 1)
    if j_max < j_min:
        return shift
    top = j_max + 1
    patch, strip = left[y0:y1, x0:x1], right[y0:y1, x0 - top:x1 - j_min + 2]
    stack = np.stack([patch] + [strip[:, k:k + width] for k in range(top - j_min + 3)]).reshape(
        top - j_min + 4, patch.shape[0] * width, -1)
    stack = stack.transpose(0, 2, 1).astype(np.float64, order="C")   # (vectors, channels, pixels)
    means = stack.mean(axis=2)
    # zero-mean dot products of the patch (0) and the windows at shifts top, top - 1, ..., j_min - 2 (1, 2, ...)
    gram = cv2.mulTransposed(stack.reshape(len(stack), -1), False) - stack.shape[2] * (means @ means.T)

    best, least = shift, np.inf
    for j in range(j_min, j_max + 1):
        at = {offset: 1 + top - j - offset for offset in (-2, -1, 0, 1)}   # the window at shift j + offset
        vectors = np.zeros((4, len(stack)))
        vectors[0, [0, at[0]]] = 1.0, -1.0                # error: patch - sample at fraction 0
        vectors[1, [at[-1], at[0]]] = 1.0, -1.0           # step: the sample's change to fraction 1
        vectors[2, [at[-1], at[1]]] = 0.5, -0.5           # gradient at fraction 0
        vectors[3, [at[-2], at[-1], at[0], at[1]]] = 0.5, -0.5, -0.5, 0.5   # the gradient's change
        (ee, ed, _, _), (_, dd, _, _), (ge, gd, _, _), (se, sd, _, _) = (vectors @ gram @ vectors.T).tolist()
        # <gradient + g change, error - g step> = c0 + c1 g + c2 g^2 = 0
        c0, c1, c2 = ge, se - gd, -sd
        if abs(c2) > 1e-9 * abs(c1):
            discriminant = c1 * c1 - 4 * c2 * c0
            roots = () if discriminant < 0 else [(-c1 + sign * np.sqrt(discriminant)) / (2 * c2) for sign in (1, -1)]
        else:
            roots = (-c0 / c1,) if c1 else ()
        for g in roots:
            cost = ee - 2 * g * ed + g * g * dd
            if max(j - shift - 1, 0.0) <= g <= min(j - shift + 1, 1.0) and cost < least:
                best, least = j - g, cost
    return float(best)


def triangulate(geometry, points_left, points_right):
    """(n, 3) points in the left optical frame from pixel pairs (n, 2) each (``cv2.triangulatePoints``)."""
    points_left = np.asarray(points_left, float).reshape(-1, 2)
    points_right = np.asarray(points_right, float).reshape(-1, 2)
    if len(points_left) == 0:
        return np.zeros((0, 3))
    X = cv2.triangulatePoints(geometry.P_left, geometry.P_right, points_left.T, points_right.T)
    return (X[:3] / X[3]).T


def intersect_plane(P, pixels, T_plane_camera, height):
    """Points (n, 3) in the camera frame where the rays of ``pixels`` (n, 2) meet the plane
    z = ``height`` of the frame ``T_plane_camera`` (4x4, camera -> plane frame); NaN where a ray
    runs parallel to it or away from it."""
    pixels = np.asarray(pixels, float).reshape(-1, 2)
    K, t = P[:, :3], P[:, 3]
    origin = -np.linalg.solve(K, t)
    rays = np.linalg.solve(K, np.column_stack([pixels, np.ones(len(pixels))]).T).T
    R, p = T_plane_camera[:3, :3], T_plane_camera[:3, 3]
    o_plane, d_plane = R @ origin + p, rays @ R.T
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (height - o_plane[2]) / d_plane[:, 2]
    s = np.where(np.isfinite(s) & (s > 0), s, np.nan)
    return origin + rays * s[:, None]


@dataclass
class StereoResult:
    points: np.ndarray       # (k, 3) left optical frame
    confidence: np.ndarray   # (k,)
    left_index: np.ndarray   # (k,) the left detection of each point (-1: a right-only detection)
    matched: int             # points from triangulation
    fallback: int            # points from the ground fallback


class StereoMatcher:
    """Matching, refinement, triangulation and (optionally) the ground fallback of one pair."""

    def __init__(self, row_tolerance=5.0, min_range=1.0, max_range=60.0, size_weight=1.0,
                 appearance_weight=1.0, refine_search=6.0, fallback_height=None, point_heights=(-1.0, 3.0)):
        self.row_tolerance, self.min_range, self.max_range = row_tolerance, min_range, max_range
        self.point_heights = point_heights
        self.size_weight, self.appearance_weight = size_weight, appearance_weight
        self.refine_search = refine_search
        self.fallback_height = fallback_height

    def match(self, geometry, left_image, right_image, left, right):
        """``(pairs, unmatched_left, unmatched_right, disparities of the pairs)`` for two Boxes."""
        pairs, lone_l, lone_r = match_boxes(
            geometry, left.xyxy, right.xyxy, self.row_tolerance, self.min_range, self.max_range,
            mean_colours(left_image, left.xyxy), mean_colours(right_image, right.xyxy),
            self.size_weight, self.appearance_weight)
        cl, cr = centres(left.xyxy), centres(right.xyxy)
        limits = (geometry.fx_baseline / self.max_range, geometry.fx_baseline / self.min_range)
        grays = (_gray(left_image), _gray(right_image)) if len(pairs) else None
        disparities = np.array([refine_disparity(geometry, left_image, right_image, left.xyxy[i],
                                                 geometry.disparity(cl[i, 0], cr[j, 0]), self.refine_search, limits,
                                                 grays=grays)[0]
                                for i, j in pairs])
        return pairs, lone_l, lone_r, disparities.reshape(-1)

    def points(self, geometry, left, right, pairs, lone_l, lone_r, disparities, T_ground_camera=None):
        """Triangulated pairs with a measured, plausible depth (and, given ``T_ground_camera``, height);
        the rest on the ground plane when enabled."""
        cl, cr = centres(left.xyxy), centres(right.xyxy)
        depth = geometry.depth(np.nan_to_num(disparities, nan=-1.0))
        good = (depth >= self.min_range) & (depth <= self.max_range)
        u_right = geometry.right_u(cl[pairs[good, 0], 0], disparities[good])
        points = triangulate(geometry, cl[pairs[good, 0]], np.column_stack([u_right, cl[pairs[good, 0], 1]]))
        if T_ground_camera is not None and len(points):
            height = points @ T_ground_camera[2, :3] + T_ground_camera[2, 3]
            plausible = (height >= self.point_heights[0]) & (height <= self.point_heights[1])
            good[np.flatnonzero(good)[~plausible]] = False
            points = points[plausible]
        confidence = (left.scores[pairs[good, 0]] + right.scores[pairs[good, 1]]) / 2.0
        index = pairs[good, 0]
        kept = [(p, c, i) for p, c, i in zip(points, confidence, index)]
        if self.fallback_height is not None and T_ground_camera is not None:
            lone_left = np.concatenate([lone_l, pairs[~good, 0]]).astype(np.int64)
            for P, c, scores, idx in ((geometry.P_left, cl[lone_left], left.scores[lone_left], lone_left),
                                      (geometry.P_right, cr[lone_r], right.scores[lone_r], np.full(len(lone_r), -1))):
                p = intersect_plane(P, c, T_ground_camera, self.fallback_height)
                ok = np.all(np.isfinite(p), axis=1) & (p[:, 2] >= self.min_range) & (p[:, 2] <= self.max_range)
                for k in np.flatnonzero(ok)[np.argsort(-scores[ok], kind="stable")]:
                    # a person already placed (its other image, or a second box of it) gets no second point
                    if all(np.linalg.norm(p[k] - q) > DUPLICATE_RADIUS for q, _, _ in kept):
                        kept.append((p[k], scores[k], idx[k]))
        matched = int(good.sum())
        return StereoResult(np.array([k[0] for k in kept], float).reshape(-1, 3),
                            np.array([k[1] for k in kept], np.float32),
                            np.array([k[2] for k in kept], np.int64), matched, len(kept) - matched)


def _gray(image):
    return image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
