"""Thin rospy wrappers: one class per node, parameters, publishers and subscribers."""
