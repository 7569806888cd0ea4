#!/usr/bin/env python3
"""pose_tf publishes map -> base_link from the MAVROS pose, stamped as the pose; stands by while
another node publishes that transform (as MAVROS with local_position/tf/send: true would) and
takes over again when it stops; a pose that is not finite never reaches tf."""
import math
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped, TransformStamped
from tf2_msgs.msg import TFMessage

from rostest_helpers import wait_for

OTHER_TIMEOUT = 1.0  # s, pose_tf's other_timeout


class TestPoseTf(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_pose_tf")

    def setUp(self):
        self.received = []  # (ROS time, stamp, x) of map -> base_link from pose_tf
        rospy.Subscriber("/tf", TFMessage, self.on_tf)
        self.pose_pub = rospy.Publisher("/mavros/local_position/pose", PoseStamped, queue_size=10)
        self.tf_pub = rospy.Publisher("/tf", TFMessage, queue_size=10)
        wait_for(lambda: self.pose_pub.get_num_connections() > 0, 10, "pose_tf's pose subscription")

    def on_tf(self, msg):
        if msg._connection_header["callerid"] != "/pose_tf":
            return
        for t in msg.transforms:
            if (t.header.frame_id, t.child_frame_id) == ("map", "base_link"):
                self.received.append((rospy.get_time(), t.header.stamp, t.transform.translation.x))

    def send_pose(self, x, other=False):
        msg = PoseStamped()
        msg.header.stamp, msg.header.frame_id = rospy.Time.now(), "map"
        msg.pose.position.x, msg.pose.position.z = x, 10.0
        msg.pose.orientation.w = 1.0
        self.pose_pub.publish(msg)
        if other:  # another publisher of the same transform
            t = TransformStamped()
            t.header, t.child_frame_id = msg.header, "base_link"
            t.transform.rotation.w = 1.0
            self.tf_pub.publish(TFMessage(transforms=[t]))

    def fly(self, seconds, x, other=False):
        end = rospy.get_time() + seconds
        while rospy.get_time() < end:
            self.send_pose(x, other)
            rospy.sleep(0.05)

    def test_publishes_stands_by_and_takes_over(self):
        self.fly(1.0, 1.0)
        self.assertTrue(self.received, "pose_tf published nothing")
        self.assertEqual(self.received[-1][2], 1.0)
        self.fly(3.0, 2.0, other=True)   # another publisher appears: pose_tf stops within a pose or two
        started = rospy.get_time() - 3.0
        late = [r for r in self.received if r[0] > started + 0.5]
        self.assertEqual(late, [], "pose_tf kept publishing beside another publisher")
        self.fly(2.0 + OTHER_TIMEOUT, 3.0)   # the other publisher stops: pose_tf takes over
        self.assertEqual(self.received[-1][2], 3.0)

    def test_ignores_poses_that_are_not_finite(self):
        self.fly(0.5, 1.0)
        count = len(self.received)
        self.fly(0.5, math.nan)
        self.assertEqual(len(self.received), count)
        self.assertTrue(all(math.isfinite(x) for _t, _s, x in self.received))


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "pose_tf_behaviour", TestPoseTf)
