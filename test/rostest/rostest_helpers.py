"""Helpers shared by the rostest nodes (imported from beside them: rostest runs them from here)."""
import rospy


def wait_for(condition, timeout, what):
    """Poll ``condition()`` on ROS time until it holds; AssertionError naming ``what`` after ``timeout`` s."""
    deadline = rospy.get_time() + timeout
    while not condition():
        if rospy.get_time() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        rospy.sleep(0.02)
