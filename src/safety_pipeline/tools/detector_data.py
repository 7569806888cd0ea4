"""Seeded scenes of the embedded simulator for training and evaluating the person detector.

A scene is a random crowd (standing people, social-force walkers stepped for a few seconds, dense
groups), a ground texture seed, a vehicle pose (altitude, heading, a small tilt) and a lighting
change (exposure, colour temperature, gamma, sensor noise) applied to both images alike. The
boxes are the pixel extents of each person's body solids (the renderer's own geometry) in the left
image; people cut by the image border keep their visible part, or are marked ``ignore`` when less
than half of them is inside.
"""
import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from safety_pipeline.sim.camera import StereoCamera, optical_pose, transform
from safety_pipeline.sim.renderer import HEAD_RADIUS, StereoRenderer
from safety_pipeline.sim.spec import PersonSpec
from safety_pipeline.sim.social_force import Crowd

MOUNT_XYZ = (0.01, 0.025, -0.035)  # sim_world's default camera mount
VISIBLE = 0.5       # share of a box inside the image below which a person is "ignore"
MIN_SIDE = 2.0      # px: smaller visible boxes are "ignore"
MIN_SPACING = 0.6   # m between two people's feet


@dataclass
class Scene:
    left: np.ndarray          # BGR uint8
    right: np.ndarray
    boxes: np.ndarray         # (n, 4) x_min, y_min, x_max, y_max in the left image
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


def person_boxes(renderer, T_map_optical, positions, yaws, ids):
    """``(boxes (n, 4), visible share (n,))`` of each person in the left image of ``renderer``.

    Uses the renderer's body solids (``StereoRenderer._body_points``; the renderer has no public
    call for it) projected through the left camera, the head sphere by its radius.
    """
    camera = renderer.camera
    points = renderer._body_points(np.asarray(positions, float).reshape(-1, 2), np.asarray(yaws, float), ids)
    if len(points) == 0:
        return np.zeros((0, 4)), np.zeros(0)
    R_cw = T_map_optical[:3, :3].T
    p = points @ R_cw.T - R_cw @ T_map_optical[:3, 3]
    depth = np.maximum(p[..., 2], 1e-3)
    u = camera.fx * p[..., 0] / depth + camera.K[0, 2]
    v = camera.fx * p[..., 1] / depth + camera.K[1, 2]
    scale = np.array([renderer.look(int(i))[0] for i in ids])
    head = camera.fx * HEAD_RADIUS * scale / depth[:, -2]
    box = np.stack([np.minimum(u.min(1), u[:, -2] - head), np.minimum(v.min(1), v[:, -2] - head),
                    np.maximum(u.max(1), u[:, -2] + head), np.maximum(v.max(1), v[:, -2] + head)], axis=1)
    box[p[..., 2].min(1) <= 0.2] = np.nan  # behind or too near the camera: not drawn
    clipped = np.clip(box, 0, [camera.width, camera.height, camera.width, camera.height])
    area = lambda b: np.maximum(b[:, 2] - b[:, 0], 0) * np.maximum(b[:, 3] - b[:, 1], 0)
    share = np.nan_to_num(area(clipped) / np.maximum(area(box), 1e-9))
    return np.nan_to_num(clipped), share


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
        boxes, share = person_boxes(renderer, T_map_optical, crowd.position, crowd.yaw, ids)
        ignore = (share < VISIBLE) | (np.minimum(boxes[:, 2] - boxes[:, 0], boxes[:, 3] - boxes[:, 1]) < MIN_SIDE)
        keep = share > 0
        return Scene(left, right, boxes[keep], ignore[keep], crowd.position[keep].copy(), T_map_optical, self.camera)
