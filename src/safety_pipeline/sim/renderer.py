"""OpenCV renderer of the stereo pair: a procedural ground and people drawn from their 3-D extent.

The ground plane z = 0 carries a periodic procedural texture (grass, dry patches, soil; seeded)
kept at a few resolutions; each image is one ``cv2.warpPerspective`` of the level whose texel is
closest to the ground footprint of a pixel, through the plane's homography ``K [r1 r2 t]``.

A person is three solids about 1.7 m tall (scaled 0.92-1.08 per person) seen by the pinhole
model of each camera: legs and torso are vertical elliptic cylinders (the convex hull of their
projected bottom and top outlines, sides darker than the top), the head a sphere; the colours of
skin, hair, shirt and trousers differ per person. Each casts a shadow (the hull of its body
projected along the sun onto the ground). People are painted far to near. Every point is
projected with each camera's own centre, so left and right images have the true disparity
``fx * baseline / depth``.
"""

import cv2
import numpy as np

from safety_pipeline.sim.camera import StereoCamera

TEXEL = 0.05            # m, finest texel of the ground texture
TILE = 1024             # texels: the texture repeats every TILE * TEXEL = 51.2 m
LEVELS = 4              # texture resolutions: TEXEL * 2**level
NEAR = 0.2              # m: parts of a person closer to a camera are not drawn
MIN_HEIGHT = 0.05       # m: the lowest camera above the ground
SUN = np.array([-0.5, 0.1, -0.9])  # direction of the sunlight (the authors' worlds)
SHADE = (45.0, 45.0, 45.0, 0.0)  # BGR levels a shadow takes off the ground
SKY = (235, 206, 170)   # BGR, pixels whose ray misses the ground
SUBPIXEL = 4            # fractional bits of the polygon vertices
LIMIT = 1e6             # px: projections are clipped to +-LIMIT (within int32 with SUBPIXEL bits)
OUTLINE = 12            # vertices of an ellipse outline

# Body solids in the person's frame (x forward, y left, metres): half-axes and heights.
LEGS = (0.12, 0.17, 0.0, 0.85)
TORSO = (0.13, 0.23, 0.85, 1.45)
HEAD_CENTRE, HEAD_RADIUS = 1.59, 0.11
HAIR_CENTRE, HAIR_RADIUS = 1.63, 0.09

SHIRTS = [(40, 40, 200), (180, 80, 30), (235, 235, 235), (40, 200, 230), (60, 150, 60), (35, 35, 35),
          (30, 120, 240), (140, 50, 120), (130, 130, 130), (150, 150, 40), (90, 60, 200), (200, 170, 120)]
TROUSERS = [(110, 60, 30), (30, 30, 30), (120, 170, 190), (90, 90, 90), (40, 60, 90), (60, 40, 20)]
SKIN = [(160, 190, 230), (120, 160, 210), (90, 130, 180), (60, 90, 140), (45, 65, 100)]
HAIR = [(20, 20, 20), (30, 50, 80), (60, 120, 170), (150, 150, 150), (30, 60, 130)]


def appearance(seed, person_id):
    """``(height scale, skin, hair, shirt, trousers)`` of a person, fixed by seed and id."""
    rng = np.random.default_rng([seed, person_id])
    pick = [palette[rng.integers(len(palette))] for palette in (SKIN, HAIR, SHIRTS, TROUSERS)]
    return (float(rng.uniform(0.92, 1.08)), *pick)


def _periodic_noise(rng, cells, size):
    """Smooth noise in [0, 1) of ``cells`` x ``cells`` random values, ``size`` px, periodic."""
    values = np.pad(rng.random((cells, cells), dtype=np.float32), 2, mode="wrap")
    scale = size // cells
    big = cv2.resize(values, ((cells + 4) * scale,) * 2, interpolation=cv2.INTER_CUBIC)
    return big[2 * scale:2 * scale + size, 2 * scale:2 * scale + size]


def ground_texture(seed, size=TILE):
    """A periodic BGR ground tile (uint8, size x size): grass with dry patches and bare soil."""
    rng = np.random.default_rng(seed)
    patches = _periodic_noise(rng, 8, size) * 0.7 + _periodic_noise(rng, 32, size) * 0.3
    soil = _periodic_noise(rng, 16, size)
    detail = sum(_periodic_noise(rng, cells, size) * weight
                 for cells, weight in ((64, 0.35), (128, 0.35), (256, 0.3)))
    grass, dry, earth = (np.array(c, dtype=np.float32) for c in ((60, 125, 75), (95, 160, 175), (70, 95, 125)))
    mix = np.clip((patches - 0.35) * 3.0, 0.0, 1.0)[..., None]
    colour = grass * (1 - mix) + dry * mix
    bare = np.clip((soil - 0.72) * 6.0, 0.0, 1.0)[..., None]
    colour = colour * (1 - bare) + earth * bare
    shade = 0.65 + 0.7 * detail[..., None] + rng.normal(0.0, 0.06, (size, size, 1)).astype(np.float32)
    return np.clip(colour * shade, 0, 255).astype(np.uint8)


class StereoRenderer:
    """Renders the left and right images of a :class:`StereoCamera` over a crowd."""

    def __init__(self, camera=StereoCamera(), seed=0):
        self.camera = camera
        self.seed = seed
        tile = ground_texture(seed)
        self.levels = []  # (texel size, texture tiled 2 x 2 so a footprint under one period never wraps)
        for level in range(LEVELS):
            size = TILE >> level
            texture = tile if level == 0 else cv2.resize(tile, (size, size), interpolation=cv2.INTER_AREA)
            self.levels.append((TEXEL * 2 ** level, np.tile(texture, (2, 2, 1))))
        self.period = TILE * TEXEL
        self._looks = {}
        self._outline = np.stack([np.cos(np.linspace(0, 2 * np.pi, OUTLINE, endpoint=False)),
                                  np.sin(np.linspace(0, 2 * np.pi, OUTLINE, endpoint=False))], axis=1)

    def look(self, person_id):
        if person_id not in self._looks:
            self._looks[person_id] = appearance(self.seed, person_id)
        return self._looks[person_id]

    def render(self, T_map_optical, positions, yaws, ids):
        """``(left, right)`` BGR images for the left camera at ``T_map_optical`` (4x4).

        ``positions`` (n, 2) feet on the ground, ``yaws`` (n,) headings, ``ids`` (n,) int ids.
        A camera lower than MIN_HEIGHT + baseline above the ground (a landed vehicle) renders from there.
        """
        centre = T_map_optical[:3, 3].copy()
        centre[2] = max(centre[2], MIN_HEIGHT + self.camera.baseline)  # both cameras above the ground
        R_cw = T_map_optical[:3, :3].T
        t_cw = -R_cw @ centre
        people = self._body_points(np.asarray(positions, float).reshape(-1, 2), np.asarray(yaws, float), ids)
        shadows = people - people[..., 2:3] * (SUN / SUN[2])  # along the sun onto z = 0
        images = []
        for shift in (0.0, self.camera.baseline):
            t = t_cw - np.array([shift, 0.0, 0.0])
            image = self._ground(R_cw, t)
            if len(people):
                self._shadows(image, R_cw, t, shadows)
                self._people(image, R_cw, t, people, ids)
            images.append(image)
        return images[0], images[1]

    # -- ground ------------------------------------------------------------------------------
    def _ground(self, R, t):
        cam = self.camera
        K = cam.K
        plane = K @ np.column_stack([R[:, 0], R[:, 1], t])  # world (x, y, 1) on z = 0 -> pixel
        corners = np.array([[0, 0, 1], [cam.width - 1, 0, 1], [0, cam.height - 1, 1],
                            [cam.width - 1, cam.height - 1, 1]], dtype=float)
        centre = -R.T @ t
        rays = (R.T @ np.linalg.inv(K) @ corners.T).T
        if np.any(rays[:, 2] >= -1e-6):
            return self._ground_with_horizon(plane, R)
        hits = centre[:2] + rays[:, :2] * (-centre[2] / rays[:, 2:3])
        low, high = hits.min(axis=0), hits.max(axis=0)
        pixel = np.max(high - low) / max(cam.width, cam.height)
        level = int(np.clip(np.floor(np.log2(max(pixel / TEXEL, 1.0))), 0, LEVELS - 1))
        texel, texture = self.levels[level]
        origin = np.floor(low / self.period) * self.period
        fits = np.all(high - origin < 2 * self.period - texel)
        border = cv2.BORDER_CONSTANT if fits else cv2.BORDER_WRAP
        to_world = np.array([[texel, 0, origin[0]], [0, texel, origin[1]], [0, 0, 1.0]])
        return cv2.warpPerspective(texture, plane @ to_world, (cam.width, cam.height),
                                   flags=cv2.INTER_LINEAR, borderMode=border)

    def _ground_with_horizon(self, plane, R):
        """The ground seen in a view that also contains the sky."""
        cam = self.camera
        texel, texture = self.levels[-1]
        to_world = np.array([[texel, 0, 0], [0, texel, 0], [0, 0, 1.0]])
        image = cv2.warpPerspective(texture, plane @ to_world, (cam.width, cam.height),
                                    flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_WRAP)
        down = (R.T @ np.linalg.inv(cam.K))[2]  # z of each pixel's ray: down[0] u + down[1] v + down[2]
        u, v = np.meshgrid(np.arange(cam.width), np.arange(cam.height))
        image[down[0] * u + down[1] * v + down[2] >= 0] = SKY
        return image

    # -- people ------------------------------------------------------------------------------
    def _body_points(self, positions, yaws, ids):
        """World points of every person's solids, (n, 4 * OUTLINE + 2, 3)."""
        n = len(positions)
        if n == 0:
            return np.zeros((0, 4 * OUTLINE + 2, 3))
        scale = np.array([self.look(int(i))[0] for i in ids])
        local = []
        for fwd, side, bottom, top in (LEGS, TORSO):
            ring = self._outline * (fwd, side)
            for z in (bottom, top):
                local.append(np.column_stack([ring, np.full(OUTLINE, z)]))
        local.append(np.array([[0.0, 0.0, HEAD_CENTRE], [0.0, 0.0, HAIR_CENTRE]]))
        local = np.concatenate(local)                                   # (m, 3)
        c, s = np.cos(yaws)[:, None], np.sin(yaws)[:, None]
        x = c * local[None, :, 0] - s * local[None, :, 1] + positions[:, 0:1]
        y = s * local[None, :, 0] + c * local[None, :, 1] + positions[:, 1:2]
        z = local[None, :, 2] * scale[:, None]
        return np.stack([x, y, z], axis=2)

    def _project(self, points, R, t):
        """``(pixels, depth, visible)`` of world ``points`` (n, m, 3) in the camera (R, t): pixels
        (n, m, 2) int32 with SUBPIXEL bits; visible: all in front and the outline overlaps the image."""
        cam = self.camera
        camera_points = points @ R.T + t
        depth = camera_points[..., 2]
        visible = np.all(depth > NEAR, axis=1)
        safe = np.where(depth > NEAR, depth, 1.0)
        K = cam.K
        u = np.clip(K[0, 0] * camera_points[..., 0] / safe + K[0, 2], -LIMIT, LIMIT)
        v = np.clip(K[1, 1] * camera_points[..., 1] / safe + K[1, 2], -LIMIT, LIMIT)
        visible &= (u.min(axis=1) < cam.width) & (u.max(axis=1) > -1) & (v.min(axis=1) < cam.height) & (v.max(axis=1) > -1)
        return np.round(np.stack([u, v], axis=2) * (1 << SUBPIXEL)).astype(np.int32), depth, visible

    def _shadows(self, image, R, t, points):
        """Darken the ground under the shadow each body casts along SUN (its points' convex hull)."""
        pixels, _depth, visible = self._project(points, R, t)
        if not visible.any():
            return
        mask = np.zeros(image.shape[:2], np.uint8)
        for i in np.flatnonzero(visible):
            cv2.fillConvexPoly(mask, cv2.convexHull(pixels[i]), 255, cv2.LINE_8, SUBPIXEL)
        cv2.subtract(image, SHADE, dst=image, mask=mask)

    def _people(self, image, R, t, points, ids):
        pixels, depth, visible = self._project(points, R, t)
        K = self.camera.K
        order = [i for i in np.argsort(-depth[:, -2]) if visible[i]]   # far to near by head depth
        o = OUTLINE
        for i in order:
            scale, skin, hair, shirt, trousers = self.look(int(ids[i]))
            p = pixels[i]
            for k, colour in ((0, trousers), (2, shirt)):
                side = tuple(int(ch * 0.7) for ch in colour)
                hull = cv2.convexHull(p[k * o:(k + 2) * o])
                cv2.fillConvexPoly(image, hull, side, cv2.LINE_AA, SUBPIXEL)
                cv2.fillConvexPoly(image, p[(k + 1) * o:(k + 2) * o], colour, cv2.LINE_AA, SUBPIXEL)
            for k, colour, radius in ((4 * o, skin, HEAD_RADIUS), (4 * o + 1, hair, HAIR_RADIUS)):
                r = int(round(K[0, 0] * radius * scale / depth[i, k] * (1 << SUBPIXEL)))
                cv2.circle(image, tuple(int(c) for c in p[k]), r, colour, -1, cv2.LINE_AA, SUBPIXEL)
