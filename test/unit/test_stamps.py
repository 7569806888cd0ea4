"""core/stamps.py: the stamp rule every node applies before tf or its core sees a message."""
import math

from safety_pipeline.core.stamps import stamp_problem


def test_plausible_times_give_the_oldest_as_the_observation_time():
    now = 1000.0
    assert stamp_problem(now, 999.0, 0.5, 60.0) == (999.0, None)              # map_load_time zero: not given
    assert stamp_problem(now, 999.0, 0.5, 60.0, load_time=990.0) == (990.0, None)
    assert stamp_problem(now, now + 0.5, 0.5, 60.0) == (now + 0.5, None)     # within max_stamp_lead
    assert stamp_problem(0.0, 0.5, 1.0, 10.0) == (0.5, None)                 # simulated time just started


def test_a_time_ahead_of_now_is_refused_naming_the_time_and_the_parameter():
    now = 1.7e9
    for stamp, load_time, named in ((now + 0.6, 0.0, "header.stamp"), (now - 1.0, now + 1e6, "info.map_load_time")):
        observed_at, problem = stamp_problem(now, stamp, 0.5, 60.0, load_time)
        assert observed_at is None and problem.startswith(named) and "ahead of now" in problem
        assert "more than ~max_stamp_lead = 0.5 s" in problem
    _, problem = stamp_problem(now, 2.0 ** 31 + 10, 1.0, 10.0)                 # it crashed tf2
    assert "header.stamp 2147483658.000 s is 447483658.000 s ahead of now" in problem


def test_a_time_of_another_clock_no_stamp_and_non_finite_are_refused():
    now = 1000.0
    _, problem = stamp_problem(now, now - 61.0, 0.5, 60.0)
    assert "61.000 s behind now" in problem and "more than ~max_stamp_age = 60.0 s" in problem
    _, problem = stamp_problem(now, 999.0, 0.5, 60.0, load_time=900.0)           # an old map_load_time too
    assert problem.startswith("info.map_load_time 900.000 s is 100.000 s behind now")
    assert "zero" in stamp_problem(now, 0.0, 0.5, 60.0, load_time=999.0)[1]
    assert "not finite" in stamp_problem(now, math.nan, 0.5, 60.0)[1]
    assert "not finite" in stamp_problem(now, math.inf, 0.5, 60.0)[1]
