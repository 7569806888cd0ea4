"""Command-line tools (benchmarks, bag evaluation, scenario campaigns): ROS message I/O around the
core; and the mission-test harness's bookkeeping (:mod:`.monitor`, ROS-free)."""
