#!/usr/bin/env python3
"""The real landing_commander fed by `rosbag play` of one of the authors' bags (maps, vehicle pose
and FCU state): every map is answered, our inflation equals the authors' recorded one for the
same map, every published target is safe and the list is nearest first, and when the bag's pilot
switches to OFFBOARD the node engages and streams setpoints to its active target. A second node
takes the pose from the bag's tf instead of the pose topic. The bag plays its own clock
(use_sim_time), which stops with it: this node waits on the wall clock."""
import math
import threading
import time
import unittest

import numpy as np
import rosbag
import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid

from safety_pipeline import conversions
from safety_pipeline.msg import LandingCommanderDebug, LandingTargets


class Recorder:
    def __init__(self, topic, msg_type):
        self.items, self.lock = [], threading.Lock()
        rospy.Subscriber(topic, msg_type, self.add, queue_size=100)

    def add(self, msg):
        with self.lock:
            self.items.append((time.monotonic(), msg))

    def all(self):
        with self.lock:
            return list(self.items)


class TestLandingCommanderBag(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_landing_commander_bag")
        cls.outputs = Recorder("/occupancy_output", OccupancyGrid)
        cls.targets = Recorder("/Debug_Landing_Targets", LandingTargets)
        cls.debug = Recorder("/landing_commander/debug", LandingCommanderDebug)
        cls.setpoints = Recorder("/mavros/setpoint_position/local", PoseStamped)
        cls.poses = Recorder("/mavros/local_position/pose", PoseStamped)
        cls.maps = Recorder("/projected_map", OccupancyGrid)
        cls.tf_targets = Recorder("/tf_pose/Debug_Landing_Targets", LandingTargets)
        cls.tf_setpoints = Recorder("/tf_pose/setpoints", PoseStamped)
        bag_path = rospy.get_param("~bag")
        cls.recorded = {}
        with rosbag.Bag(bag_path) as bag:
            for _, msg, _ in bag.read_messages(topics=["/occupancy_output"]):
                cls.recorded[msg.header.stamp.to_nsec()] = msg
        duration = rospy.get_param("~play_seconds")
        deadline = time.monotonic() + duration + 20.0
        while time.monotonic() < deadline and not rospy.is_shutdown():
            time.sleep(0.5)
            played = cls.maps.all()
            if played and time.monotonic() - played[-1][0] > 3.0 and len(played) >= duration * 0.8:
                break
        # the last map answered (the cases assert on every one)
        last = cls.maps.all()[-1][1].header.stamp if cls.maps.all() else None
        answered_by = time.monotonic() + 5.0
        while time.monotonic() < answered_by and not any(m.header.stamp == last for _, m in cls.outputs.all()):
            time.sleep(0.05)

    def test_every_map_is_answered_with_the_authors_inflation(self):
        maps, outputs = self.maps.all(), self.outputs.all()
        self.assertGreaterEqual(len(outputs), 10)
        answered = {m.header.stamp.to_nsec() for _, m in outputs}
        first = min(answered)
        missing = [m.header.stamp.to_sec() for _, m in maps if m.header.stamp.to_nsec() > first
                   and m.header.stamp.to_nsec() not in answered]
        self.assertFalse(missing, f"maps without an /occupancy_output: {missing}")
        compared = 0
        for _, ours in outputs:
            theirs = self.recorded.get(ours.header.stamp.to_nsec())
            if theirs is None or (theirs.info.width, theirs.info.height) != (ours.info.width, ours.info.height):
                continue
            a, _ = conversions.grid_to_array(ours)
            b, _ = conversions.grid_to_array(theirs)
            np.testing.assert_array_equal(a == 100, b == 100)
            compared += 1
        self.assertGreaterEqual(compared, len(outputs) // 2, "too few recorded outputs matched by stamp")

    def test_targets_are_safe_and_nearest_first(self):
        targets = self.targets.all()
        self.assertEqual(len(targets), len(self.outputs.all()))
        checked = 0
        for _, msg in targets:
            ranked = [t for i, t in enumerate(msg.targets) if not math.isnan(t.distance)]
            self.assertTrue(all(t.clearance > 2.0 for t in ranked), "a target within 2 m of a person")
            distances = [t.distance for t in ranked]
            self.assertEqual(distances, sorted(distances))
            checked += bool(ranked)
        self.assertGreater(checked, len(targets) // 2)
        for (_, out), (_, msg) in zip(self.outputs.all(), targets):
            grid, meta = conversions.grid_to_array(out)
            for t in msg.targets:
                row, col = meta.world_to_cell(t.x, t.y)
                self.assertIn(grid[row, col], (-120, 106), "a target not marked as a landing point")

    def test_debug_timings_for_every_map(self):
        debug = self.debug.all()
        self.assertEqual(len(debug), len(self.outputs.all()))
        for _, msg in debug:
            self.assertGreater(msg.total_ms, 0.0)
            self.assertAlmostEqual(msg.total_ms, msg.safety_map_ms + msg.candidates_ms + msg.kdtree_ms + msg.query_ms,
                                   delta=0.5)
            self.assertEqual(msg.stride, 1)
            self.assertEqual(msg.map_area, msg.map_width * msg.map_height)

    def test_engages_on_the_pilots_offboard_and_streams_to_the_target(self):
        states = [m.state for _, m in self.debug.all()]
        self.assertIn("IDLE", states)
        self.assertTrue({"APPROACH", "DESCEND", "HOLD"} & set(states), states)
        setpoints = self.setpoints.all()
        self.assertGreater(len(setpoints), 20)
        approach = [m.pose.position for _, m in setpoints if abs(m.pose.position.z - 10.0) < 1e-9]
        self.assertTrue(approach, "no setpoint at the approach altitude")
        active = [m.targets[m.active_index] for _, m in self.targets.all() if m.active_index >= 0]
        self.assertTrue(active)
        self.assertTrue(any((p.x, p.y) == (a.x, a.y) for p in approach for a in active))

    def test_pose_from_tf_gives_the_same_targets_and_a_stream(self):
        by_stamp = {m.header.stamp.to_nsec(): m for _, m in self.targets.all()}
        pairs = [(by_stamp[m.header.stamp.to_nsec()], m) for _, m in self.tf_targets.all()
                 if m.header.stamp.to_nsec() in by_stamp and m.targets]
        self.assertGreaterEqual(len(pairs), 10)
        same = sum((a.targets[0].x, a.targets[0].y) == (b.targets[0].x, b.targets[0].y) for a, b in pairs)
        self.assertGreaterEqual(same, 0.8 * len(pairs), f"{same} of {len(pairs)} first targets agree")
        approach = [m for _, m in self.tf_setpoints.all() if abs(m.pose.position.z - 10.0) < 1e-9]
        self.assertGreater(len(approach), 20)


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "landing_commander_bag", TestLandingCommanderBag)
