#!/usr/bin/env python3
"""The real landing_commander against hostile input, engaged with a fake FCU (the MAVROS side of
test_landing_commander.py). For every case: the clear error on /rosout, no traceback, the node
serving the next valid map, no setpoint farther than max_target_distance (30 m here) from the
vehicle. The cases: non-finite parameters stop the node; the candidate budget thins the
candidates; absurd, oversized and far grids and grids with stamps from the future or another
clock are refused (the vehicle held at home in APPROACH: the fake FCU refuses OFFBOARD); tracks
stamped in the future are not used; the last map replayed with stamps in the future after the
temporal octomap died at the start of the descent aborts it and never lands until valid maps
return. Each case starts with the vehicle disarmed (the commander back to IDLE) and flies on from
there."""
import math
import threading
import unittest

import numpy as np
import rospy
import rostest
from mavros_msgs.srv import SetModeResponse
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Log
from std_msgs.msg import Header
from std_srvs.srv import Trigger

from safety_pipeline import conversions
from safety_pipeline.conversions import GridMeta
from safety_pipeline.msg import LandingCommanderDebug, LandingTargets, Tracks
from rostest_helpers import assert_nothing_within, run_node, wait_for
from test_landing_commander import META, META_IN_MAP, FakeMavros, MapSource, back_to_idle

MAX_TARGET_DISTANCE = 30.0
LOG_PERIOD = 5.0           # s: the node's error lines of one kind are this far apart at least
WALKER = (-15.0, -15.0)    # the tracks' person, on the map's cells (its cell in ~predicted)


class GuardedFcu(FakeMavros):
    """The fake FCU, refusing OFFBOARD while ``refuse_offboard`` (the vehicle stays where it is)."""

    def reset(self):
        super().reset()
        self.refuse_offboard = True

    def on_set_mode(self, request):
        if request.custom_mode == "OFFBOARD" and self.refuse_offboard:
            with self.lock:
                self.mode_calls.append((rospy.get_time(), request.custom_mode))
            return SetModeResponse(mode_sent=True)
        return super().on_set_mode(request)


def grid(width, height, resolution, origin_x, origin_y, stamp=None, value=0):
    return conversions.array_to_grid(np.full((height, width), value, np.int8),
                                     GridMeta(resolution, origin_x, origin_y, "map"),
                                     stamp=rospy.Time.now() if stamp is None else stamp)


class TestHostileCommander(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_hostile_commander")
        cls.logs, cls.debug, cls.predicted = [], [], []
        rospy.Subscriber("/rosout", Log, lambda m: cls.logs.append((rospy.get_time(), m.name, m.msg)), queue_size=100)
        rospy.Subscriber("/landing_commander/debug", LandingCommanderDebug, cls.debug.append)
        rospy.Subscriber("/landing_commander/predicted", OccupancyGrid, cls.predicted.append)
        cls.targets = []
        rospy.Subscriber("/Debug_Landing_Targets", LandingTargets, cls.targets.append)
        cls.tracks_pub = rospy.Publisher("/hostile/tracks", Tracks, queue_size=5)
        cls.fcu = GuardedFcu()
        rospy.wait_for_service("/landing_commander/engage", timeout=30.0)
        cls.engage = rospy.ServiceProxy("/landing_commander/engage", Trigger)
        cls.maps = MapSource()
        cls.maps.occupy(0.0, 0.0, half=2)               # people below the vehicle: the target lies a few m away
        cls.last_error = {}                              # kind -> time its error line was seen

    @classmethod
    def tearDownClass(cls):
        for timer in (cls.fcu.timer, cls.maps.timer):
            timer.shutdown()
            timer.join()

    def setUp(self):
        back_to_idle(self.fcu, self.maps, self.debug)

    # ------------------------------------------------------------------ checks
    def commander_logs(self, since=0.0):
        return [text for t, name, text in list(self.logs) if name == "/landing_commander" and t >= since]

    def expect_log(self, text, since, timeout=3.0):
        wait_for(lambda: any(text in line for line in self.commander_logs(since)), timeout, f"the log line '{text}'")

    def assert_no_traceback(self):
        for line in self.commander_logs():
            self.assertNotIn("Traceback", line)
            self.assertNotIn("unexpected", line)

    def assert_setpoints_within_reach(self):
        with self.fcu.lock:
            setpoints = [sp for _, sp in self.fcu.setpoints]
            vehicle = self.fcu.position.copy()
        self.assertTrue(np.isfinite(setpoints).all(), "a non-finite setpoint")
        far = [sp for sp in setpoints if math.hypot(sp[0] - vehicle[0], sp[1] - vehicle[1]) > MAX_TARGET_DISTANCE]
        self.assertFalse(far, f"setpoints beyond max_target_distance: {far[:3]}")

    def valid_map(self):
        return conversions.array_to_grid(self.maps.grid, META, stamp=rospy.Time.now())

    def walker_marked(self):
        """Whether the latest ~predicted marks the tracks' person."""
        return np.array(self.predicted[-1].data).reshape(40, 40)[META_IN_MAP.world_to_cell(*WALKER)] == 100

    def approach_held_at_home(self):
        """Engaged in APPROACH, the vehicle held at home (OFFBOARD refused)."""
        with self.fcu.lock:
            self.fcu.armed = True
        wait_for(lambda: self.fcu.setpoints, 5.0, "the hold stream once armed")
        response = self.engage()
        self.assertTrue(response.success, response.message)
        wait_for(lambda: self.debug and self.debug[-1].state == "APPROACH", 5.0, "APPROACH")

    def refused(self, msg, error, kind):
        """Publish ``msg`` (maps paused): the ``error`` line comes, no output for it; then one valid
        map is served. ``kind``: the error's kind, whose lines the node throttles."""
        wait = self.last_error.get(kind, -math.inf) + LOG_PERIOD + 0.2 - rospy.get_time()
        if wait > 0:
            rospy.sleep(wait)     # the node's throttle of these lines is a span of time: out of it
        before, start = len(self.debug), rospy.get_time()
        self.maps.pub.publish(msg)
        self.expect_log(error, start)
        self.last_error[kind] = rospy.get_time()
        assert_nothing_within(0.2, lambda: len(self.debug) > before, f"an update on a map with '{error}'")
        self.assertEqual(len(self.debug), before, f"a map with '{error}' was processed")
        self.maps.pub.publish(self.valid_map())
        wait_for(lambda: len(self.debug) > before, 3.0, "the next valid map served")
        self.assertEqual((self.debug[-1].map_width, self.debug[-1].map_height), (40, 40))
        self.assertEqual(self.debug[-1].state, "APPROACH")
        self.assert_setpoints_within_reach()
        self.assert_no_traceback()

    # ------------------------------------------------------------------ the cases
    def test_non_finite_parameters_stop_the_node_naming_them(self):
        for name in ("safety_dist", "map_timeout"):
            status, output = run_node("landing_commander", f"bad_{name}", f"_{name}:=.inf")
            self.assertEqual(status, 2, output)
            self.assertIn(f"parameter ~{name} = inf is out of range", output)

    def test_engaged_approach_with_the_candidate_budget(self):
        self.approach_held_at_home()
        # 34 x 34 cells are free of the border band, more than max_candidates = 400: thinned by the stride
        self.assertGreaterEqual(self.debug[-1].stride, 2)
        self.assertLessEqual(self.debug[-1].candidates, 400)
        self.assertGreater(self.debug[-1].candidates, 100)
        self.assertTrue(self.targets[-1].targets)
        self.assert_setpoints_within_reach()

    def test_absurd_oversized_far_and_badly_stamped_grids_are_refused(self):
        self.approach_held_at_home()
        last = self.maps.pause()
        wait_for(lambda: self.debug[-1].header.stamp >= last, 5.0, "the update on the last map before the pause")
        now = rospy.Time.now()
        bound = "is outside ~min_resolution..~max_resolution"
        self.refused(grid(80, 80, 1e30, -4e31, -4e31), bound, "resolution")
        self.refused(grid(600, 600, 1.0, -300.0, -300.0), "600 x 600 = 360000 cells exceed ~max_cells = 250000",
                     "cells")
        self.refused(grid(40, 40, 1.0, 1e300, 1e300), "farther than ~max_extent = 5000.0 m from the frame origin",
                     "origin")
        future = grid(40, 40, 1.0, -20.0, -20.0, stamp=now + rospy.Duration(1e6))
        self.refused(future, "header.stamp", "header")
        replay = self.valid_map()
        replay.info.map_load_time = now + rospy.Duration(1e6)
        self.refused(replay, "info.map_load_time", "load")
        old = grid(40, 40, 1.0, -20.0, -20.0, stamp=now - rospy.Duration(1e6))
        self.refused(old, "more than ~max_stamp_age = 60.0 s", "age")
        # a valid grid whose every target lies beyond max_target_distance: processed, never flown to
        before, start = len(self.debug), rospy.get_time()
        self.maps.pub.publish(grid(40, 40, 1.0, 100.0, 100.0))
        self.expect_log("from the vehicle: not candidates", start)
        wait_for(lambda: len(self.debug) > before, 3.0, "the far map processed")
        self.assertEqual(self.debug[-1].state, "HOLD")
        self.assertGreater(math.hypot(self.targets[-1].targets[0].x, self.targets[-1].targets[0].y), 100.0)
        self.assert_setpoints_within_reach()
        self.refused(grid(60, 60, 0.001, 0.0, 0.0), bound, "resolution")
        self.refused(grid(60, 60, 1e-30, 0.0, 0.0), bound, "resolution")

    def test_tracks_stamped_in_the_future_are_not_used(self):
        def tracks(stamp):
            state = np.array([[*WALKER, 0.0, 0.0]])
            header = Header(stamp=stamp, frame_id="map")
            return conversions.tracks_to_msg([3], state, np.diag([0.01] * 4)[None], [20], [0.0], header)
        start = rospy.get_time()
        self.tracks_pub.publish(tracks(rospy.Time.now() + rospy.Duration(1e6)))
        self.expect_log("dropped tracks on /hostile/tracks: header.stamp", start)
        before = len(self.predicted)
        wait_for(lambda: len(self.predicted) > before + 2, 3.0, "predicted cells of the next maps")
        self.assertFalse(self.walker_marked(), "future-stamped tracks were used")
        self.tracks_pub.publish(tracks(rospy.Time.now()))
        before = len(self.predicted)
        wait_for(lambda: len(self.predicted) > before + 1, 3.0, "predicted cells after valid tracks")
        self.assertTrue(self.walker_marked(), "valid tracks were not used")
        self.assert_no_traceback()

    def test_stale_replay_with_future_stamps_at_the_descent_aborts_and_never_lands(self):
        self.approach_held_at_home()
        before = len(self.predicted)
        wait_for(lambda: len(self.predicted) > before and not self.walker_marked(), 5.0,
                 "no tracked person in ~predicted (tracks of an earlier case stale)")
        self.fcu.refuse_offboard = False
        wait_for(lambda: self.fcu.mode_calls and self.fcu.mode_calls[-1][1] == "AUTO.LAND", 20.0, "the descent")
        self.maps.pause()                         # the temporal octomap dies: its last map replayed at 2 Hz
        last = self.valid_map()
        killed = rospy.get_time()
        stop = threading.Event()

        def replay():
            future = True
            while not stop.wait(0.5):
                msg = self.valid_map() if future else last
                if future:
                    msg.header.stamp = rospy.Time.now() + rospy.Duration(1e6)
                else:
                    msg.info.map_load_time = rospy.Time.now() + rospy.Duration(1e6)
                self.maps.pub.publish(msg)
                future = not future
        threading.Thread(target=replay, daemon=True).start()
        try:
            self.expect_log("state ABORT (map stale during descent)", killed, timeout=3.0)
            aborted = rospy.get_time()
            landings = len([m for _, m in self.fcu.mode_calls if m == "AUTO.LAND"])
            assert_nothing_within(3.0, lambda: any("state DESCEND" in line or "state LANDED" in line
                                                   for line in self.commander_logs(aborted)),
                                  "a descent on the replayed map")
            logs = self.commander_logs(aborted)
            self.assertFalse([line for line in logs if "state DESCEND" in line or "state LANDED" in line], logs)
            self.assertEqual(len([m for _, m in self.fcu.mode_calls if m == "AUTO.LAND"]), landings)
            self.assertTrue(any("info.map_load_time" in line and "ahead of now" in line for line in
                                self.commander_logs(killed)))
            self.assertTrue(any("header.stamp" in line and "ahead of now" in line for line in
                                self.commander_logs(killed)))
            self.assertGreater(self.fcu.position[2], 1.0)
        finally:
            stop.set()
        self.maps.resume()                        # valid maps again: the landing completes
        wait_for(lambda: any("state LANDED" in line for line in self.commander_logs(aborted)), 40.0, "LANDED")
        self.assert_setpoints_within_reach()
        self.assert_no_traceback()


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "hostile_commander", TestHostileCommander)
