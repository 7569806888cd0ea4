#!/usr/bin/env python3
"""Drives two real evaluators (safety radius 2 m and 3 m): this test node publishes one person
standing at (2.5, 2.5) on /sim/people, a hand-made /occupancy_output with its
/Debug_Landing_Targets (same stamp), and the vehicle's pose, /mavros/state and
/mavros/extended_state. In order: the figures of the map (values computed by hand below), bad
input dropped with one log line while the node keeps serving, a descent in AUTO.LAND and a
touchdown 2.2 m from the person (a success at 2 m, a failure at 3 m) with the summary JSON, bad
parameters stopping the node, and the summary of a mission that never lands written at shutdown."""
import json
import math
import shutil
import signal
import subprocess
import threading
import unittest
from pathlib import Path

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from mavros_msgs.msg import ExtendedState, State
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Log

from safety_pipeline import conversions
from safety_pipeline.conversions import GridMeta
from safety_pipeline.msg import EvaluationStats, LandingTarget, LandingTargets, People, Person
from rostest_helpers import wait_for

META = GridMeta(1.0, -5.0, -5.0, "map")
PERSON = (2.5, 2.5)   # centre of cell (7, 7)


def hand_made_grid():
    """Ground truth at 2 m (kernel): the 5x5 square around (7, 7); at 3 m (clearance): the disc of
    29 cells with dr^2 + dc^2 <= 9, 27 of them inside the grid.
    Grid: 8 of the 3x3 around (7, 7) occupied, its corner (8, 8) a candidate (truly occupied), 2
    occupied cells far away, 3 free candidates and the active target (-150 wrapped to 106).
    IoU 8 / (25 + 2) at 2 m, 8 / (27 + 2) at 3 m; 5 land points, 4 of them free at both radii."""
    grid = np.zeros((10, 10), np.int8)
    grid[6:9, 6:9] = 100
    grid[8, 8] = -120
    grid[0, 0] = grid[0, 1] = 100
    grid[2, 0] = grid[2, 1] = grid[3, 0] = -120
    grid[3, 1] = 106
    return grid


# targets: three far from the person, one 1 m from it -> 75 % valid at both radii
TARGETS = [(-4.5, -2.5), (-3.5, -2.5), (-4.5, -1.5), (3.5, 2.5)]


class World:
    """People, map + targets and the vehicle side, published by timers."""

    def __init__(self):
        self.lock = threading.Lock()
        self.position = [5.5, 2.5, 10.0]          # 3 m from the person
        self.mode, self.landed_state = "OFFBOARD", ExtendedState.LANDED_STATE_IN_AIR
        self.maps_paused = False
        self.people_pub = rospy.Publisher("/sim/people", People, queue_size=5)
        self.grid_pub = rospy.Publisher("/occupancy_output", OccupancyGrid, queue_size=5)
        self.targets_pub = rospy.Publisher("/Debug_Landing_Targets", LandingTargets, queue_size=5)
        self.state_pub = rospy.Publisher("/mavros/state", State, queue_size=10)
        self.ext_pub = rospy.Publisher("/mavros/extended_state", ExtendedState, queue_size=10)
        self.pose_pub = rospy.Publisher("/mavros/local_position/pose", PoseStamped, queue_size=10)
        self.timers = [rospy.Timer(rospy.Duration(0.1), self.publish_people),
                       rospy.Timer(rospy.Duration(0.2), self.publish_map),
                       rospy.Timer(rospy.Duration(0.05), self.publish_vehicle)]

    def people_msg(self, frame="map", position=PERSON):
        msg = People()
        msg.header.stamp, msg.header.frame_id = rospy.Time.now(), frame
        person = Person(id=0, name="p0", radius=0.3)
        person.position.x, person.position.y = position
        msg.people.append(person)
        return msg

    def publish_people(self, _event):
        self.people_pub.publish(self.people_msg())

    def publish_map(self, _event=None, grid_msg=None):
        if self.maps_paused and grid_msg is None:
            return
        stamp = rospy.Time.now()
        if grid_msg is None:
            grid_msg = conversions.array_to_grid(hand_made_grid(), META, stamp=stamp)
        grid_msg.header.stamp = stamp
        targets = LandingTargets(active_index=3)
        targets.header.stamp, targets.header.frame_id = stamp, "map"
        targets.targets = [LandingTarget(x=x, y=y, distance=1.0, clearance=1.0) for x, y in TARGETS]
        self.grid_pub.publish(grid_msg)
        self.targets_pub.publish(targets)

    def pose_msg(self, position):
        msg = PoseStamped()
        msg.header.stamp, msg.header.frame_id = rospy.Time.now(), "map"
        msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = position
        msg.pose.orientation.w = 1.0
        return msg

    def publish_vehicle(self, _event):
        with self.lock:
            pose, mode, landed = self.pose_msg(self.position), self.mode, self.landed_state
        self.state_pub.publish(State(connected=True, armed=True, mode=mode))
        self.ext_pub.publish(ExtendedState(landed_state=landed))
        self.pose_pub.publish(pose)


class TestEvaluator(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_evaluator")
        cls.summary_dir = Path(rospy.get_param("~summary_dir"))
        cls.stats = {"evaluator": [], "evaluator_strict": []}
        cls.logs = []
        for name, series in cls.stats.items():
            rospy.Subscriber(f"/{name}/stats", EvaluationStats, series.append)
        rospy.Subscriber("/rosout", Log, cls.logs.append)
        cls.world = World()

    @classmethod
    def tearDownClass(cls):
        for timer in cls.world.timers:
            timer.shutdown()
        rospy.sleep(0.1)
        shutil.rmtree(cls.summary_dir, ignore_errors=True)

    def last(self, name="evaluator"):
        return self.stats[name][-1]

    def evaluated(self, name):
        return bool(self.stats[name]) and not math.isnan(self.last(name).iou)

    def logged(self, node, text):
        return any(m.name == node and text in m.msg for m in list(self.logs))

    def test_1_figures_of_a_hand_made_map(self):
        for name in self.stats:
            wait_for(lambda: self.evaluated(name), 20.0, f"a first evaluation by {name}")
        rospy.sleep(0.3)
        for name, iou in (("evaluator", 8 / 27), ("evaluator_strict", 8 / 29)):
            stats = self.last(name)
            self.assertAlmostEqual(stats.iou, iou, places=9, msg=name)
            self.assertAlmostEqual(stats.iou_observed, iou, places=9, msg=name)   # no unknown cell
            self.assertEqual(stats.land_points, 5, name)
            self.assertAlmostEqual(stats.valid_percentage, 80.0, places=9, msg=name)
            self.assertAlmostEqual(stats.targets_valid_percentage, 75.0, places=9, msg=name)
            self.assertAlmostEqual(stats.nearest_person_distance, 3.0, places=6, msg=name)
            self.assertFalse(stats.landed or stats.success, name)
            self.assertTrue(math.isnan(stats.touchdown_distance) and math.isnan(stats.min_descent_distance), name)
            self.assertEqual(stats.header.frame_id, "map")
        # the stats come over time at ~publish_rate (20 Hz for "evaluator")
        count, start = len(self.stats["evaluator"]), rospy.get_time()
        rospy.sleep(1.0)
        rate = (len(self.stats["evaluator"]) - count) / (rospy.get_time() - start)
        self.assertGreater(rate, 12.0)

    def test_2_bad_input_is_dropped_with_a_log_line_and_the_node_keeps_serving(self):
        self.world.maps_paused = True
        self.addCleanup(setattr, self.world, "maps_paused", False)   # the later tests need maps again
        rospy.sleep(0.5)
        bad_grid = conversions.array_to_grid(np.full((10, 10), 100, np.int8), META)
        bad_grid.data = bad_grid.data[:-3]
        rotated = conversions.array_to_grid(np.full((10, 10), 100, np.int8), META)
        rotated.info.origin.orientation.z, rotated.info.origin.orientation.w = math.sin(0.3), math.cos(0.3)
        other_frame = conversions.array_to_grid(np.full((10, 10), 100, np.int8), GridMeta(1.0, -5.0, -5.0, "odom"))
        # One at a time: the node's map queue holds 2, so maps sent back to back may be dropped
        # unread on a loaded machine (CI saw the first one go so).
        world = self.world
        for grid, text in ((bad_grid, "dropped map on /occupancy_output: grid data length 97"),
                           (rotated, "dropped map on /occupancy_output: grid origin is rotated"),
                           (other_frame, "dropped map in frame 'odom'")):
            world.publish_map(grid_msg=grid)
            wait_for(lambda: self.logged("/evaluator", text), 5.0, f"the log line '{text}'")
        for publisher, message, text in (
                (world.people_pub, world.people_msg(frame="odom", position=(5.5, 2.5)), "dropped people in frame 'odom'"),
                (world.people_pub, world.people_msg(position=(math.nan, 2.5)), "dropped people: a position is not finite"),
                (world.pose_pub, world.pose_msg((math.inf, 0.0, 1.0)), "dropped pose: position (inf")):
            publisher.publish(message)
            wait_for(lambda: self.logged("/evaluator", text), 5.0, f"the log line '{text}'")
        count = len(self.stats["evaluator"])
        rospy.sleep(0.5)
        self.assertGreater(len(self.stats["evaluator"]), count + 5)      # still publishing
        stats = self.last()
        self.assertAlmostEqual(stats.iou, 8 / 27, places=9)                # the bad maps changed nothing
        self.assertAlmostEqual(stats.nearest_person_distance, 3.0, places=6)

    def test_3_descent_and_touchdown_give_the_distance_the_success_and_the_summary(self):
        with self.world.lock:
            self.world.mode, self.world.landed_state = "AUTO.LAND", ExtendedState.LANDED_STATE_LANDING
        rospy.sleep(0.3)
        for x, z in ((5.3, 8.0), (5.0, 6.0), (4.7, 3.0), (4.8, 1.0), (4.7, 0.0)):
            with self.world.lock:
                self.world.position = [x, 2.5, z]
            rospy.sleep(0.2)
        wait_for(lambda: abs(self.last().nearest_person_distance - 2.2) < 1e-6, 5.0, "the pose on the ground")
        self.assertFalse(self.last().landed)
        self.assertAlmostEqual(self.last().min_descent_distance, 2.2, places=6)
        with self.world.lock:
            self.world.landed_state = ExtendedState.LANDED_STATE_ON_GROUND
        for name in self.stats:
            wait_for(lambda: self.last(name).landed, 5.0, f"touchdown by {name}")
            self.assertAlmostEqual(self.last(name).touchdown_distance, 2.2, places=6)
        self.assertTrue(self.last("evaluator").success)
        self.assertFalse(self.last("evaluator_strict").success)
        self.assertTrue(self.logged("/evaluator", "touchdown, nearest person 2.20 m (safety radius 2.00 m): success"))
        self.assertTrue(self.logged("/evaluator_strict", "(safety radius 3.00 m): FAILURE"))

        with self.world.lock:
            self.world.position = [2.5, 2.5, 0.0]       # moved after touchdown: the result stays
        rospy.sleep(0.3)
        self.assertAlmostEqual(self.last().touchdown_distance, 2.2, places=6)
        self.assertTrue(self.last().success)

        summary = json.loads((self.summary_dir / "summary.json").read_text())
        self.assertTrue(summary["landed"] and summary["success"])
        self.assertAlmostEqual(summary["min_distance_m"], 2.2, places=6)
        self.assertAlmostEqual(summary["min_descent_distance_m"], 2.2, places=6)
        self.assertAlmostEqual(summary["iou_final"], 8 / 27, places=9)
        self.assertAlmostEqual(summary["valid_percentage"], 80.0, places=9)
        self.assertEqual(summary["land_points"], 5)
        self.assertAlmostEqual(summary["targets_valid_percentage"], 75.0, places=9)
        self.assertEqual((summary["people"], summary["safety_radius_m"]), (1, 2.0))
        self.assertEqual(summary["touchdown_position"][:2], [4.7, 2.5])
        self.assertGreater(summary["evaluations"], 5)
        self.assertEqual(len(summary["series"]["t"]), summary["evaluations"])
        self.assertGreater(len(summary["trajectory"]["t"]), 20)
        strict = json.loads((self.summary_dir / "summary_strict.json").read_text())
        self.assertTrue(strict["landed"] and not strict["success"])
        self.assertAlmostEqual(strict["iou_final"], 8 / 29, places=9)

    def test_4_bad_parameters_stop_the_node_naming_them(self):
        for param, text in (("_safety_radius:=-1.0", "parameter ~safety_radius = -1.0 is out of range"),
                            ("_publish_rate:=0.0", "parameter ~publish_rate = 0.0 is out of range"),
                            ("_gazebo_prefixes:=[]", "parameter ~gazebo_prefixes = [] is out of range"),
                            ("_safety_mode:=round", "parameter ~safety_mode = 'round'"),
                            ("_summary_path:=/proc/no/summary.json",
                             "parameter ~summary_path = '/proc/no/summary.json'")):
            name = "__name:=bad_evaluator_" + param.split(":=")[0].strip("_")    # private params stay on the master
            result = subprocess.run(["rosrun", "safety_pipeline", "evaluator", name, param],
                                    capture_output=True, text=True, timeout=30)
            self.assertEqual(result.returncode, 2, result.stdout + result.stderr)
            self.assertIn(text, result.stdout + result.stderr)

    def test_5_a_mission_that_never_lands_writes_its_summary_at_shutdown(self):
        path = self.summary_dir / "never_landed.json"
        node = subprocess.Popen(["rosrun", "safety_pipeline", "evaluator", "__name:=evaluator_hold",
                                 f"_summary_path:={path}"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            series = []
            rospy.Subscriber("/evaluator_hold/stats", EvaluationStats, series.append)
            with self.world.lock:
                self.world.mode, self.world.landed_state = "OFFBOARD", ExtendedState.LANDED_STATE_IN_AIR
            wait_for(lambda: series and not math.isnan(series[-1].iou), 20.0, "an evaluation by evaluator_hold")
            self.assertFalse(path.exists())
        finally:
            node.send_signal(signal.SIGINT)
            output = node.communicate(timeout=20)[0]
        summary = json.loads(path.read_text())
        self.assertFalse(summary["landed"] or summary["success"], output)
        self.assertIsNone(summary["min_distance_m"])
        self.assertAlmostEqual(summary["iou_final"], 8 / 27, places=9)
        self.assertGreater(summary["evaluations"], 0)


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "evaluator", TestEvaluator)
