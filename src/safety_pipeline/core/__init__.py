"""ROS-free algorithms: numpy arrays and plain data in and out; nothing below imports rospy."""
