"""Embedded simulator (world, crowds, stereo renderer, vehicle emulator); ROS-free."""
