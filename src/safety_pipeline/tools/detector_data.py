"""Seeded scenes of the embedded simulator for training and evaluating the person detector.

A scene is a random crowd (standing people, social-force walkers stepped for a few seconds, dense
groups), a ground texture seed, a vehicle pose (altitude, heading, a small tilt) and a lighting
change (exposure, colour temperature, gamma, sensor noise) applied to both images alike. The
boxes are the pixel extents of each person's body solids (the renderer's own geometry) in the left
image; people cut by the image border get the box of the part of their solids inside it (their
outlines are kept, for the training crops to do the same), and are marked ``ignore`` when that box
is less than half of their whole one.
"""
import math
from dataclasses import dataclass

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from safety_pipeline.core.detection import box_area
from safety_pipeline.core.geometry import transform
from safety_pipeline.sim.camera import StereoCamera, optical_pose
from safety_pipeline.sim.renderer import HEAD_RADIUS, OUTLINE, StereoRenderer
from safety_pipeline.sim.spec import PersonSpec
from safety_pipeline.sim.social_force import Crowd

MOUNT_XYZ = (0.01, 0.025, -0.035)  # sim_world's default camera mount
VISIBLE = 0.5       # share of a box inside the image below which a person is "ignore"
MIN_SIDE = 2.0      # px: smaller visible boxes are "ignore"
MIN_SPACING = 0.6   # m between two people's feet
# the head's outline: a 32-gon of unit radius, with vertices at its left, right, top and bottom
HEAD_POLYGON = np.stack([np.cos(np.arange(32) * np.pi / 16), np.sin(np.arange(32) * np.pi / 16)], axis=1)


@dataclass
class Scene:
    left: np.ndarray          # BGR uint8
    right: np.ndarray
    boxes: np.ndarray         # (n, 4) x_min, y_min, x_max, y_max in the left image
    outlines: list            # (n,) each person's solids as convex polygons (``person_outlines``)
    ignore: np.ndarray        # (n,) bool: too little of the person inside the image
    positions: np.ndarray     # (n, 2) feet on the ground, map frame
    T_map_optical: np.ndarray  # 4x4, left optical frame
    camera: StereoCamera


def _crowd(rng, centre, half_extent):
    """Positions of a random crowd over a footprint: scattered people plus 0-3 dense groups."""
    kind = rng.choice(["empty", "sparse", "medium", "dense"], p=[0.05, 0.3, 0.4, 0.25])
    count = {"empty": 0, "sparse": rng.integers(1, 6), "medium": rng.integers(6, 25),
             "dense": rng.integers(25, 70)}[kind]
    points = []
    groups = [(centre + rng.uniform(-1, 1, 2) * half_extent, rng.uniform(0.8, 3.0))
              for _ in range(rng.integers(0, 4))]
    for _ in range(count * 20):
        if len(points) == count:
            break
        if groups and rng.random() < 0.5:
            middle, spread = groups[rng.integers(len(groups))]
            p = middle + rng.normal(0.0, spread, 2)
        else:
            p = centre + rng.uniform(-1.15, 1.15, 2) * half_extent
        if all(np.hypot(*(p - q)) >= MIN_SPACING for q in points):
            points.append(p)
    return points


def _people(rng, centre, half_extent):
    people = []
    for i, p in enumerate(_crowd(rng, centre, half_extent)):
        spec = PersonSpec(name=f"p{i}", position=(float(p[0]), float(p[1])), yaw=float(rng.uniform(-np.pi, np.pi)))
        if rng.random() < 0.35:
            spec.waypoints = [tuple(p + rng.uniform(-8, 8, 2)) for _ in range(2)]
            spec.velocity = float(rng.uniform(0.6, 1.5))
            spec.radius = 0.4
        people.append(spec)
    return people


def _lighting(rng, images):
    """The same exposure, white balance, gamma and noise level for both images of a pair."""
    gain = rng.uniform(0.55, 1.35) * rng.uniform(0.9, 1.1, 3)
    gamma = rng.uniform(0.75, 1.3)
    sigma = rng.uniform(0.0, 5.0)
    out = []
    for image in images:
        x = (image.astype(np.float32) / 255.0) ** gamma * gain * 255.0
        x += rng.normal(0.0, sigma, x.shape).astype(np.float32)
        out.append(np.clip(x, 0, 255).astype(np.uint8))
    return out


def person_outlines(renderer, T_map_optical, positions, yaws, ids):
    """Per person the image outlines of its solids in the left camera of ``renderer``: a list of
    convex polygons (k, 2) (legs, torso: the hulls of their rings; the head: a 32-gon of its
    radius), or ``None`` for a person behind or too near the camera (not drawn).

    Uses the renderer's body solids (``StereoRenderer._body_points``; the renderer has no public
    call for it) projected through the left camera.
    """
    camera = renderer.camera
    points = renderer._body_points(np.asarray(positions, float).reshape(-1, 2), np.asarray(yaws, float), ids)
    if len(points) == 0:
        return []
    R_cw = T_map_optical[:3, :3].T
    p = points @ R_cw.T - R_cw @ T_map_optical[:3, 3]
    depth = np.maximum(p[..., 2], 1e-3)
    uv = np.stack([camera.fx * p[..., 0] / depth + camera.K[0, 2], camera.fx * p[..., 1] / depth + camera.K[1, 2]], axis=2)
    scale = np.array([renderer.look(int(i))[0] for i in ids])
    head = camera.fx * HEAD_RADIUS * scale / depth[:, -2]
    rings = 2 * OUTLINE  # points of the legs, then of the torso (a bottom and a top ring each)
    outlines = []
    for i in range(len(points)):
        if p[i, :, 2].min() <= 0.2:
            outlines.append(None)
            continue
        solids = [cv2.convexHull(uv[i, k:k + rings].astype(np.float32)).reshape(-1, 2) for k in (0, rings)]
        outlines.append(solids + [(uv[i, -2] + head[i] * HEAD_POLYGON).astype(np.float32)])
    return outlines


def visible_box(outline, window):
    """The box (x0, y0, x1, y1) of what of a person's ``outline`` lies inside ``window`` (x0, y0, x1,
    y1): the solids clipped to it, so a person cut by the border gets the box of its visible part
    (not its whole box clipped, which for a person lying across the border covers empty ground);
    NaNs if nothing is inside."""
    rect = np.array([[window[0], window[1]], [window[2], window[1]], [window[2], window[3]], [window[0], window[3]]],
                    np.float32)
    low, high = [], []
    for polygon in outline:
        if (polygon.min(0) < window[:2]).any() or (polygon.max(0) > window[2:]).any():  # cut by the window
            _area, polygon = cv2.intersectConvexConvex(polygon, rect)
            if polygon is None or len(polygon) < 3:
                continue
            polygon = polygon.reshape(-1, 2)
        low.append(polygon.min(0))
        high.append(polygon.max(0))
    return np.concatenate([np.min(low, 0), np.max(high, 0)]) if low else np.full(4, np.nan)


class SceneMaker:
    """Seeded scenes; ground renderers are cached per ground seed (``ground_seeds`` of them)."""

    def __init__(self, ground_seeds, camera=StereoCamera()):
        self.camera = camera
        self.ground_seeds = list(ground_seeds)
        self._renderers = {}

    def _renderer(self, seed):
        if seed not in self._renderers:
            self._renderers[seed] = StereoRenderer(self.camera, seed)
        return self._renderers[seed]

    def make(self, seed, altitude=(5.0, 30.0), tilt_deg=4.0):
        """One scene from ``seed``; ``altitude`` a range (m) or a number."""
        rng = np.random.default_rng(seed)
        lo, hi = (altitude, altitude) if np.isscalar(altitude) else altitude
        z = rng.uniform(lo, hi)
        xy = rng.uniform(-20.0, 20.0, 2)
        roll, pitch = np.radians(rng.uniform(-tilt_deg, tilt_deg, 2))
        T_map_base = transform((xy[0], xy[1], z), Rotation.from_euler("xyz", [roll, pitch, rng.uniform(-math.pi, math.pi)]).as_quat())
        T_map_optical = optical_pose(T_map_base, MOUNT_XYZ)
        half_extent = z * np.array([math.tan(self.camera.hfov / 2.0)] * 2)
        people = _people(rng, T_map_optical[:2, 3], half_extent)
        crowd = Crowd(people)
        for _ in range(rng.integers(0, 60)):  # walkers walk up to 3 s
            crowd.step(0.05)
        renderer = self._renderer(self.ground_seeds[rng.integers(len(self.ground_seeds))])
        ids = rng.choice(1 << 20, len(people), replace=False)  # a fresh look per person
        left, right = _lighting(rng, renderer.render(T_map_optical, crowd.position, crowd.yaw, ids))
        outlines = person_outlines(renderer, T_map_optical, crowd.position, crowd.yaw, ids)
        image = (0, 0, self.camera.width, self.camera.height)
        boxes = np.array([visible_box(o, image) if o is not None else np.full(4, np.nan) for o in outlines]).reshape(-1, 4)
        keep = box_area(boxes) > 0  # in front of the camera and in view (NaN boxes compare False)
        boxes, outlines = boxes[keep], [o for o, k in zip(outlines, keep) if k]
        whole = np.array([visible_box(o, (-np.inf, -np.inf, np.inf, np.inf)) for o in outlines]).reshape(-1, 4)
        share = box_area(boxes) / np.maximum(box_area(whole), 1e-9)
        ignore = (share < VISIBLE) | (np.minimum(boxes[:, 2] - boxes[:, 0], boxes[:, 3] - boxes[:, 1]) < MIN_SIDE)
        return Scene(left, right, boxes, outlines, ignore, crowd.position[keep].copy(), T_map_optical, self.camera)
