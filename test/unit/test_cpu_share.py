"""cpu_share: per-program CPU shares from two readings of /proc."""
import os
import time

from safety_pipeline.tools.cpu_share import cpu_seconds, shares


def test_shares_sum_the_processes_of_a_program_over_the_reading():
    before = {"1": ("sim_world", 10.0), "2": ("point_cloud_generator", 5.0), "3": ("point_cloud_generator", 1.0)}
    after = {"1": ("sim_world", 12.0), "2": ("point_cloud_generator", 9.0), "3": ("point_cloud_generator", 3.0),
             "4": ("evaluator", 0.5)}  # started during the reading: all its time counts
    used = shares(before, after, seconds=10.0)
    assert used == {"point_cloud_generator": 60.0, "sim_world": 20.0, "evaluator": 5.0}


def test_a_busy_process_is_read_with_its_time():
    me = str(os.getpid())
    before = cpu_seconds()
    end = time.process_time() + 0.3
    while time.process_time() < end:
        pass
    after = cpu_seconds()
    assert after[me][1] - before[me][1] >= 0.25
    assert after[me][0] == before[me][0] != ""
