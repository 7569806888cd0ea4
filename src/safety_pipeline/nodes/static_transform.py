"""static_transform: one static tf transform from parameters (the camera mount, the optical frame).

Debian's ROS has no ``static_transform_publisher``; this node plays its part in the launch files:
``~frame_id`` -> ``~child_frame_id`` at translation ``~xyz`` (m) and rotation ``~rpy`` (rad, roll
about x, then pitch about y, then yaw about z, all in the parent's fixed axes, as in URDF), sent
once on the latched ``/tf_static``.
"""
import math

import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped
from scipy.spatial.transform import Rotation

from safety_pipeline.nodes.params import Param, read_params


def _three_finite(value):
    return len(value) == 3 and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                                   for v in value)


_FRAME = dict(valid=lambda v: v.strip("/") != "", expectation="a non-empty frame name")
PARAMS = (
    Param("frame_id", "base_link", str, "parent frame", **_FRAME),
    Param("child_frame_id", "", str, "child frame", **_FRAME),
    Param("xyz", [0.0, 0.0, 0.0], list, "m, translation", _three_finite,
          "[x, y, z]: 3 finite numbers (m)"),
    Param("rpy", [0.0, 0.0, 0.0], list, "rad, roll about x, then pitch about y, then yaw about z, in the parent's "
          "fixed axes (as in URDF)", _three_finite, "[roll, pitch, yaw]: 3 finite numbers (rad)"),
)


class StaticTransform:
    def __init__(self):
        p = read_params(PARAMS)
        parent, child, xyz, rpy = p.frame_id.strip("/"), p.child_frame_id.strip("/"), p.xyz, p.rpy
        msg = TransformStamped()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id, msg.child_frame_id = parent, child
        t, q = msg.transform.translation, msg.transform.rotation
        t.x, t.y, t.z = (float(v) for v in xyz)
        q.x, q.y, q.z, q.w = Rotation.from_euler("xyz", rpy).as_quat()
        self.broadcaster = tf2_ros.StaticTransformBroadcaster()
        self.broadcaster.sendTransform(msg)
        rospy.loginfo("static_transform: %s -> %s at xyz (%g, %g, %g) m, rpy (%g, %g, %g) rad",
                      parent, child, *xyz, *rpy)
