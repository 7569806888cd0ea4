"""The one rule every node applies to a message's times before it uses them (ROS-free).

A stamp far ahead of now (a clock ahead, a hostile sender) would make stale data look fresh, wipe
a map or delete every track, and tf2 crashes on stamps of 2^31 s and beyond; a stamp far behind
now is another clock's (a bag replayed without ``--clock``). Both are refused, naming the
parameter that bounds them.
"""
import math


def stamp_problem(now, stamp, max_lead, max_age, load_time=0.0):
    """``(observed_at, None)`` for a message whose times are plausible at ``now`` (s), else
    ``(None, why)``. ``stamp`` is its header.stamp (s; zero: not set, refused), ``load_time`` an
    OccupancyGrid's info.map_load_time (0: not given). A time more than ``max_lead`` ahead of now
    (~max_stamp_lead), or an age now - min(times) beyond ``max_age`` (~max_stamp_age), is refused;
    ``observed_at`` is that oldest time."""
    if stamp == 0.0:
        return None, "header.stamp is zero (not set): stamp the message with the time of its data"
    times = {"header.stamp": stamp, **({"info.map_load_time": load_time} if load_time else {})}
    for name, value in times.items():
        if not math.isfinite(value):
            return None, f"{name} {value} s is not finite"
        if value - now > max_lead:
            return None, (f"{name} {value:.3f} s is {value - now:.3f} s ahead of now ({now:.3f} s), more than "
                          f"~max_stamp_lead = {max_lead} s: check the sender's clock (with use_sim_time, that "
                          "/clock runs)")
    name = min(times, key=times.get)
    if now - times[name] > max_age:
        return None, (f"{name} {times[name]:.3f} s is {now - times[name]:.3f} s behind now ({now:.3f} s), more "
                      f"than ~max_stamp_age = {max_age} s: a stamp of another clock? (replay a bag with "
                      "use_sim_time true and rosbag play --clock)")
    return times[name], None
