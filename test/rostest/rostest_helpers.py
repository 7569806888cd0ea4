"""Helpers shared by the rostest nodes (imported from beside them: rostest runs them from here)."""
import subprocess

import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped


def wait_for(condition, timeout, what):
    """Poll ``condition()`` on ROS time until it holds; AssertionError naming ``what`` after ``timeout`` s."""
    deadline = rospy.get_time() + timeout
    while not condition():
        if rospy.get_time() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        rospy.sleep(0.02)


def assert_nothing_within(span, happened, what):
    """Watch ``happened()`` for ``span`` s of ROS time, the span over which a test asserts that
    nothing happens; AssertionError naming ``what`` as soon as it holds."""
    deadline = rospy.get_time() + span
    while rospy.get_time() < deadline:
        if happened():
            raise AssertionError(f"{what} within {span} s")
        rospy.sleep(0.02)


def run_node(node_type, name, *args):
    """Run a node of the package once (``rosrun``, private ``_param:=value`` args); (exit status, output)."""
    result = subprocess.run(["rosrun", "safety_pipeline", node_type, f"__name:={name}", *args],
                            capture_output=True, text=True, timeout=30)
    return result.returncode, result.stdout + result.stderr


def static_transform(parent, child, xyz):
    """Send ``parent -> child`` (translation ``xyz``, no rotation) on /tf_static; keep the returned
    broadcaster alive while the transform is needed."""
    transform = TransformStamped()
    transform.header.stamp = rospy.Time.now()
    transform.header.frame_id, transform.child_frame_id = parent, child
    t = transform.transform.translation
    t.x, t.y, t.z = xyz
    transform.transform.rotation.w = 1.0
    broadcaster = tf2_ros.StaticTransformBroadcaster()
    broadcaster.sendTransform(transform)
    return broadcaster
