"""Geometry, ROS-free: 4x4 homogeneous transforms from tf's translation and quaternion, and whether
points project into a pinhole camera's image."""
import numpy as np
from scipy.spatial.transform import Rotation


def transform(translation, quaternion):
    """4x4 homogeneous transform from a translation and an (x, y, z, w) quaternion."""
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat(quaternion).as_matrix()
    T[:3, 3] = translation
    return T


def in_image(points, T_map_camera, P, width, height, margin):
    """bool (n,): whether map points (n, 3), or ground points (n, 2) at z = 0, lie in front of a
    camera at ``T_map_camera`` (4x4, optical frame) with projection ``P`` (3x4) and project into its
    ``width`` x ``height`` image at least ``margin`` metres (at the point's depth) inside the border."""
    points = np.asarray(points, dtype=float)
    points = points.reshape(-1, points.shape[-1]) if points.size else np.zeros((0, 3))
    if points.shape[1] == 2:
        points = np.column_stack([points, np.zeros(len(points))])
    camera = np.linalg.inv(T_map_camera) @ np.column_stack([points, np.ones(len(points))]).T
    u, v, w = np.asarray(P, dtype=float) @ camera
    front = w > 1e-6
    w = np.where(front, w, 1.0)
    u, v, band = u / w, v / w, P[0][0] * margin / w
    return front & (u >= band) & (u <= width - band) & (v >= band) & (v <= height - band)
