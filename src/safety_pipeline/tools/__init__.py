"""Command-line tools (benchmarks, bag evaluation): ROS message I/O around the core."""
