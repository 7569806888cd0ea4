"""Rigid transforms, ROS-free: 4x4 homogeneous matrices from tf's translation and quaternion."""
import numpy as np
from scipy.spatial.transform import Rotation


def transform(translation, quaternion):
    """4x4 homogeneous transform from a translation and an (x, y, z, w) quaternion."""
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat(quaternion).as_matrix()
    T[:3, 3] = translation
    return T
