"""The downward stereo camera: intrinsics, projection matrices and its frames on the vehicle.

Frames (REP 103): ``base_link`` (FLU) -> ``stereo_cam`` (camera body, x along the view, pitched
+90 degrees so it looks down) -> ``stereo_cam_optical`` (z along the view, x right, y down: the
left camera). Image up is the vehicle's forward direction, image right the vehicle's right.
The right camera sits ``baseline`` metres along the optical x axis; both images are rectified
(identity R), so ``P_right[0, 3] = -fx * baseline`` as in sensor_msgs/CameraInfo.
"""
import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from safety_pipeline.core.geometry import transform

# Rotations as (x, y, z, w) quaternions, the order of geometry_msgs and scipy.
BASE_TO_CAMERA = tuple(Rotation.from_euler("y", math.pi / 2).as_quat())
CAMERA_TO_OPTICAL = tuple(Rotation.from_euler("xyz", [-math.pi / 2, 0.0, -math.pi / 2]).as_quat())


@dataclass(frozen=True)
class StereoCamera:
    """A rectified pinhole stereo pair; defaults resemble the authors' Gazebo camera."""
    width: int = 640
    height: int = 480
    hfov: float = 1.65          # rad, horizontal field of view
    baseline: float = 0.08      # m

    @property
    def fx(self):
        return (self.width / 2.0) / math.tan(self.hfov / 2.0)

    @property
    def K(self):
        return np.array([[self.fx, 0.0, (self.width - 1) / 2.0],
                         [0.0, self.fx, (self.height - 1) / 2.0],
                         [0.0, 0.0, 1.0]])

    def P(self, right=False):
        """3x4 projection of points in the left optical frame into the left or right image."""
        P = np.hstack([self.K, np.zeros((3, 1))])
        if right:
            P[0, 3] = -self.fx * self.baseline
        return P


def optical_pose(T_map_base, mount_xyz):
    """``T_map_optical`` of the left camera for a vehicle at ``T_map_base`` (4x4)."""
    return T_map_base @ transform(mount_xyz, BASE_TO_CAMERA) @ transform((0.0, 0.0, 0.0), CAMERA_TO_OPTICAL)


def vehicle_pose(x, y, z, yaw):
    """``T_map_base`` of a level vehicle at (x, y, z) heading ``yaw`` (rad, ENU)."""
    return transform((x, y, z), Rotation.from_euler("z", yaw).as_quat())
