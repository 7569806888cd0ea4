#!/usr/bin/env python3
"""Two real landing commanders on one map stream: the paper's (predict false) and the predictive
one (predict true, prediction_horizon 3 s). A walker 5 m west of home heads east at 1.5 m/s,
straight at the free cells nearest home; the map holds only its present cell (what the temporal
octomap shows). The predictive commander must keep its targets safety_dist away from the
walker's predicted path (published on ~predicted), the paper's picks a target on it; stale,
malformed and foreign-frame tracks are not used; where a second walker went, the predictive one
keeps its targets off the trail after that walker's track is gone."""
import unittest

import numpy as np
import rospy
import rostest
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Log
from std_msgs.msg import Header

from safety_pipeline import conversions
from safety_pipeline.conversions import GridMeta
from safety_pipeline.msg import LandingTargets, Tracks
from rostest_helpers import wait_for

META = GridMeta(1.0, -20.0, -20.0, "map")
WALKER = np.array([-5.0, 0.5, 1.5, 0.0])    # x, y, vx, vy
HORIZON, SAFETY = 3.0, 2.0
COVARIANCE = np.diag([0.01, 0.01, 0.01, 0.01])
# The second walker: seen at x = -6, -4, ..., 10 on y = -3 (2 m a map, 10 m/s), then gone.
TRAIL_Y, TRAIL_STEPS = -3.0, 9
TRAIL = np.column_stack([-8.0 + 2.0 * np.arange(1, TRAIL_STEPS + 1), np.full(TRAIL_STEPS, TRAIL_Y)])


def path_distance(x, y):
    """Distance from (x, y) to the walker's path over the horizon (a segment)."""
    a, d = WALKER[:2], WALKER[2:] * HORIZON
    s = np.clip(np.dot([x, y] - a, d) / np.dot(d, d), 0.0, 1.0)
    return float(np.hypot(*(a + s * d - [x, y])))


class TestPredict(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_landing_commander_predict")
        cls.targets = {"paper": [], "predictive": []}
        for name, store in cls.targets.items():
            rospy.Subscriber(f"/{name}/Debug_Landing_Targets", LandingTargets, store.append)
        cls.logs, cls.predicted = [], []
        rospy.Subscriber("/rosout", Log, lambda m: cls.logs.append(m.msg))
        rospy.Subscriber("/predictive/landing_commander/predicted", OccupancyGrid, cls.predicted.append)
        cls.map_pub = rospy.Publisher("/projected_map", OccupancyGrid, queue_size=5)
        cls.tracks_pub = rospy.Publisher("/test/tracks", Tracks, queue_size=5)
        cls.grid = np.zeros((40, 40), np.int8)
        row, col = META.world_to_cell(*WALKER[:2])
        cls.grid[row, col] = 100
        cls.tracks, cls.trail_step = "good", 0
        cls.timer = rospy.Timer(rospy.Duration(0.2), cls.publish)
        # Both commanders up (targets flowing) and the predictive one subscribed to the tracks.
        wait_for(lambda: all(cls.targets.values()) and cls.tracks_pub.get_num_connections() > 0, 30.0,
                 "both commanders")

    def setUp(self):
        type(self).tracks = "good"

    @classmethod
    def publish(cls, _event):
        now = rospy.Time.now()
        ids, state, frame = [7], WALKER[None], "map"
        if cls.tracks == "trail":
            ids, state = [7, 9], np.vstack([WALKER, [*TRAIL[cls.trail_step], 10.0, 0.0]])
            cls.trail_step += 1
            if cls.trail_step == TRAIL_STEPS:
                cls.tracks = "good"
        elif cls.tracks == "nan":
            state = np.array([[np.nan, 0.5, 1.5, 0.0]])
        elif cls.tracks == "foreign":
            frame = "elsewhere"
        if cls.tracks != "none":
            header = Header(stamp=now, frame_id=frame)
            cls.tracks_pub.publish(conversions.tracks_to_msg(ids, state, [COVARIANCE] * len(ids), [20] * len(ids),
                                                             [0.0] * len(ids), header))
            rospy.sleep(0.05)     # paced: the tracks reach the commander before the map
        cls.map_pub.publish(conversions.array_to_grid(cls.grid, META, stamp=now))

    def latest(self, name, after):
        """The first targets of ``name`` received after time ``after`` (waits for them)."""
        store = self.targets[name]
        wait_for(lambda: store and store[-1].header.stamp.to_sec() > after, 5.0, f"{name} targets")
        return store[-1].targets

    def test_predictive_targets_avoid_the_predicted_path(self):
        start = rospy.get_time() + 0.5   # maps of good tracks only
        paper, predictive = self.latest("paper", start), self.latest("predictive", start)
        self.assertLess(path_distance(paper[0].x, paper[0].y), SAFETY)       # the paper lands in the way
        self.assertGreater(paper[0].distance, 0.0)
        for target in predictive:
            self.assertGreater(path_distance(target.x, target.y), SAFETY + 0.4,
                               f"target ({target.x}, {target.y}) lies near the walker's path")
        self.assertGreater(predictive[0].distance, paper[0].distance)
        # ~predicted: the walker's widened path over the horizon (3 s at 1.5 m/s: x -5 .. -0.5), then
        # its mean path until a descent from 10 m would touch down (16.3 s: to the grid's edge),
        # body-radius wide; nothing behind it or beside it
        mask = np.array(self.predicted[-1].data).reshape(40, 40)
        self.assertEqual(set(np.unique(mask)), {0, 100})
        for x, y, marked in ((-5.0, 0.5, True), (-0.5, 0.5, True), (-0.5, 1.6, True), (6.0, 0.5, True),
                             (18.0, 0.5, True), (6.0, 1.6, False), (-12.0, 0.5, False)):
            self.assertEqual(mask[META.world_to_cell(x, y)] == 100, marked, f"predicted cell at ({x}, {y})")

    def check_prediction_not_used(self, mode, log_text):
        type(self).tracks = mode
        start = rospy.get_time() + 1.2       # the last good tracks are older than map_timeout by then
        paper, predictive = self.latest("paper", start), self.latest("predictive", start)
        self.assertAlmostEqual(predictive[0].x, paper[0].x)
        self.assertAlmostEqual(predictive[0].y, paper[0].y)
        if log_text:
            wait_for(lambda: any(log_text in m for m in self.logs), 5.0, f"log line '{log_text}'")
        type(self).tracks = "good"
        self.test_predictive_targets_avoid_the_predicted_path()

    def test_stale_tracks_are_not_used(self):
        self.check_prediction_not_used("none", "older than the map: not used")

    def test_non_finite_tracks_are_dropped(self):
        self.check_prediction_not_used("nan", "dropped tracks on /test/tracks: track 7: position, velocity")

    def test_tracks_in_another_frame_are_dropped(self):
        self.check_prediction_not_used("foreign", "tracks are in frame 'elsewhere'")

    def test_where_a_person_walked_stays_out_of_the_choice(self):
        # Named to run last: the trail stays out of the choice for trail_memory (60 s).
        type(self).trail_step, type(self).tracks = 0, "trail"
        wait_for(lambda: type(self).tracks == "good", 10.0, "the second walker's walk")
        start = rospy.get_time() + 0.5      # the second walker's track gone, its trail kept
        for target in self.latest("predictive", start):
            self.assertGreater(np.min(np.hypot(*(TRAIL - [target.x, target.y]).T)), SAFETY,
                               f"target ({target.x}, {target.y}) lies near the trail")
        mask = np.array(self.predicted[-1].data).reshape(40, 40)
        for x, y in TRAIL:
            self.assertEqual(mask[META.world_to_cell(x, y)], 50, f"trail cell at ({x}, {y})")
        self.assertEqual(mask[META.world_to_cell(0.0, TRAIL_Y - 2.0)], 0)                # beside it


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "landing_commander_predict", TestPredict)
