"""MAVROS and PX4 names, ROS-free: the PX4 flight modes (mavros_msgs/State.mode strings) and
mavros_msgs/ExtendedState's landed states, for the cores that read or request them."""

OFFBOARD, AUTO_LAND = "OFFBOARD", "AUTO.LAND"
FAILSAFE_LOITER = "AUTO.LOITER"  # PX4 (and the emulator) on a lost OFFBOARD stream, no RC
# mavros_msgs/ExtendedState.LANDED_STATE_* (the one copy of these values in core/)
LANDED_STATE_UNDEFINED, LANDED_STATE_ON_GROUND, LANDED_STATE_IN_AIR, LANDED_STATE_TAKEOFF, LANDED_STATE_LANDING = range(5)
