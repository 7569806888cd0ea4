"""pose_tf: the vehicle pose in tf (``~frame_id`` -> ``~child_frame_id``) from MAVROS's
``mavros/local_position/pose``, for a MAVROS that does not publish it.

Stock MAVROS (``px4_config.yaml``) ships ``local_position/tf/send: false``; without the transform
the octomap cannot place a single cloud. With ``~publish: auto`` this node watches ``/tf`` and
publishes only while no other node publishes that transform (seen within ``~other_timeout``), so
it stands by when MAVROS (``tf/send: true``) or a simulator already does; ``~publish: "true"``
publishes regardless. Each transform carries the stamp of its pose.
"""
import math

import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, TransformStamped
from tf2_msgs.msg import TFMessage

from safety_pipeline.nodes.params import Param, finite, read_params

MODES = ("auto", "true")
LOG_PERIOD = 5.0  # s between repeats of one error line
_FRAME = dict(valid=lambda v: v.strip("/") != "", expectation="a non-empty frame name")
PARAMS = (
    Param("publish", "auto", str, "`auto`: publish only while no other node publishes the transform; `true`: always",
          lambda v: v in MODES, "one of " + ", ".join(MODES)),
    Param("frame_id", "map", str, "parent frame (the MAVROS local ENU frame)", **_FRAME),
    Param("child_frame_id", "base_link", str, "the vehicle frame", **_FRAME),
    Param("other_timeout", 1.0, float, "s after the last transform of another publisher before `auto` publishes",
          finite(lambda v: v > 0), "a finite number > 0 s"),
)


class PoseTf:
    def __init__(self):
        p = read_params(PARAMS)
        self.auto = p.publish == "auto"
        self.frame_id = p.frame_id.strip("/")
        self.child_frame_id = p.child_frame_id.strip("/")
        self.other_timeout = p.other_timeout
        self.other = None          # (caller id, ROS time) of the last other publisher of the transform seen
        self.publishing = False
        self.last_stamp = rospy.Time(0)
        self.broadcaster = tf2_ros.TransformBroadcaster()
        self.pose_sub = rospy.Subscriber("mavros/local_position/pose", PoseStamped, self.on_pose, queue_size=10)
        if self.auto:
            rospy.Subscriber("/tf", TFMessage, self.on_tf, queue_size=50)

    def on_tf(self, msg):
        caller = msg._connection_header.get("callerid", "")
        if caller == rospy.get_name():
            return
        for transform in msg.transforms:
            if (transform.header.frame_id.strip("/"), transform.child_frame_id.strip("/")) == \
                    (self.frame_id, self.child_frame_id):
                self.other = (caller, rospy.get_time())
                return

    def other_publisher(self):
        """Caller id of another node publishing the transform now, or None."""
        if self.other is None or rospy.get_time() - self.other[1] > self.other_timeout:
            return None
        return self.other[0]

    def on_pose(self, msg):
        p, q = msg.pose.position, msg.pose.orientation
        if msg.header.frame_id.strip("/") not in ("", self.frame_id):
            rospy.logerr_throttle(LOG_PERIOD, f"pose_tf: ignored pose on {self.pose_sub.resolved_name}: frame "
                                              f"'{msg.header.frame_id}' is not ~frame_id '{self.frame_id}'")
            return
        if not all(math.isfinite(v) for v in (p.x, p.y, p.z, q.x, q.y, q.z, q.w)) or \
                abs(math.sqrt(q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2) - 1.0) > 0.1:
            rospy.logerr_throttle(LOG_PERIOD, f"pose_tf: ignored pose on {self.pose_sub.resolved_name}: not finite "
                                              "or not a unit quaternion")
            return
        other = self.other_publisher() if self.auto else None
        if (other is None) != self.publishing:
            self.publishing = other is None
            if self.publishing:
                rospy.loginfo("pose_tf: publishing %s -> %s from %s (no other publisher of it)", self.frame_id,
                              self.child_frame_id, self.pose_sub.resolved_name)
            else:
                rospy.loginfo("pose_tf: %s publishes %s -> %s: standing by", other, self.frame_id,
                              self.child_frame_id)
        stamp = msg.header.stamp if not msg.header.stamp.is_zero() else rospy.Time.now()
        if not self.publishing or stamp <= self.last_stamp:
            return  # tf2 refuses a repeated stamp
        self.last_stamp = stamp
        transform = TransformStamped()
        transform.header.stamp, transform.header.frame_id = stamp, self.frame_id
        transform.child_frame_id = self.child_frame_id
        transform.transform.translation.x, transform.transform.translation.y = p.x, p.y
        transform.transform.translation.z = p.z
        transform.transform.rotation = q
        self.broadcaster.sendTransform(transform)
