#!/usr/bin/env python3
"""Drives two real evaluators (safety radius 2 m and 3 m): this test node publishes one person
standing at (2.5, 2.5) on /sim/people, a hand-made /occupancy_output with its
/Debug_Landing_Targets (same stamp), and the vehicle's pose, /mavros/state and
/mavros/extended_state. The cases: the figures of the map (values computed by hand below), bad
input dropped with one log line while the node keeps serving, a descent in AUTO.LAND and a
touchdown 2.2 m from the person (a success at 2 m, a failure at 3 m) with the summary JSON, bad
parameters stopping the node, the summary of a mission that never lands written at shutdown,
hostile maps (over the cell budget, absurd geometry or stamps) refused while the next valid map is
evaluated, a third evaluator whose people are Gazebo model states (spawn offset applied), and the
ground-truth grid in the authors' convention, recorded with rosbag and read back by evaluate_bag.
Every case starts from the same world (the hand-made map, the vehicle in the air 3 m from the
person); the touchdown, which an evaluator keeps, is made by a pair of evaluators of its own with a
vehicle of its own."""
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
from gazebo_msgs.msg import ModelStates
from geometry_msgs.msg import Pose, PoseStamped, Twist
from mavros_msgs.msg import ExtendedState, State
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Log

from safety_pipeline import conversions
from safety_pipeline.conversions import GridMeta
from safety_pipeline.msg import EvaluationStats, LandingTarget, LandingTargets, People, Person
from rostest_helpers import assert_nothing_within, wait_for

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


class Vehicle:
    """The MAVROS side of one vehicle under ``namespace``: pose, state and extended state."""

    def __init__(self, namespace):
        self.lock = threading.Lock()
        self.reset()
        self.state_pub = rospy.Publisher(f"{namespace}/state", State, queue_size=10)
        self.ext_pub = rospy.Publisher(f"{namespace}/extended_state", ExtendedState, queue_size=10)
        self.pose_pub = rospy.Publisher(f"{namespace}/local_position/pose", PoseStamped, queue_size=10)

    def reset(self):
        """In the air 3 m from the person."""
        with self.lock:
            self.position = [5.5, 2.5, 10.0]
            self.mode, self.landed_state = "OFFBOARD", ExtendedState.LANDED_STATE_IN_AIR

    @staticmethod
    def pose_msg(position):
        msg = PoseStamped()
        msg.header.stamp, msg.header.frame_id = rospy.Time.now(), "map"
        msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = position
        msg.pose.orientation.w = 1.0
        return msg

    def publish(self):
        with self.lock:
            pose, mode, landed = self.pose_msg(self.position), self.mode, self.landed_state
        self.state_pub.publish(State(connected=True, armed=True, mode=mode))
        self.ext_pub.publish(ExtendedState(landed_state=landed))
        self.pose_pub.publish(pose)


class World:
    """People, map + targets and two vehicles (the one of the evaluators that never land, on
    /mavros, and the one of the touchdown's pair, on /landing/mavros), published by timers."""

    def __init__(self):
        self.map_lock = threading.Lock()
        self.maps_paused = False
        self.vehicle, self.landing_vehicle = Vehicle("/mavros"), Vehicle("/landing/mavros")
        self.people_pub = rospy.Publisher("/sim/people", People, queue_size=5)
        self.grid_pub = rospy.Publisher("/occupancy_output", OccupancyGrid, queue_size=5)
        self.targets_pub = rospy.Publisher("/Debug_Landing_Targets", LandingTargets, queue_size=5)
        self.timers = [rospy.Timer(rospy.Duration(0.1), self.publish_people),
                       rospy.Timer(rospy.Duration(0.2), self.publish_map),
                       rospy.Timer(rospy.Duration(0.05), self.publish_vehicles)]

    def reset(self):
        """The hand-made maps flowing, the vehicles in the air 3 m from the person."""
        self.vehicle.reset()
        self.landing_vehicle.reset()
        with self.map_lock:
            self.maps_paused = False

    def pause_maps(self):
        """No hand-made map is published from the return on (maps passed to publish_map still are)."""
        with self.map_lock:
            self.maps_paused = True

    def people_msg(self, frame="map", position=PERSON):
        msg = People()
        msg.header.stamp, msg.header.frame_id = rospy.Time.now(), frame
        person = Person(id=0, name="p0", radius=0.3)
        person.position.x, person.position.y = position
        msg.people.append(person)
        return msg

    def publish_people(self, _event):
        self.people_pub.publish(self.people_msg())

    def publish_map(self, _event=None, grid_msg=None, stamp=None):
        with self.map_lock:
            if self.maps_paused and grid_msg is None:
                return
            stamp = rospy.Time.now() if stamp is None else stamp
            if grid_msg is None:
                grid_msg = conversions.array_to_grid(hand_made_grid(), META, stamp=stamp)
            grid_msg.header.stamp = stamp
            targets = LandingTargets(active_index=3)
            targets.header.stamp, targets.header.frame_id = stamp, "map"
            targets.targets = [LandingTarget(x=x, y=y, distance=1.0, clearance=1.0) for x, y in TARGETS]
            self.grid_pub.publish(grid_msg)
            self.targets_pub.publish(targets)

    def publish_vehicles(self, _event):
        self.vehicle.publish()
        self.landing_vehicle.publish()


LANDING = ("evaluator_landing", "evaluator_landing_strict")   # the touchdown's pair: 2 m and 3 m


class TestEvaluator(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_evaluator")
        cls.summary_dir = Path(rospy.get_param("~summary_dir"))
        cls.stats = {name: [] for name in ("evaluator", "evaluator_strict") + LANDING}
        cls.logs = []
        for name, series in cls.stats.items():
            rospy.Subscriber(f"/{name}/stats", EvaluationStats, series.append)
        rospy.Subscriber("/rosout", Log, cls.logs.append)
        cls.world = World()

    @classmethod
    def tearDownClass(cls):
        for timer in cls.world.timers:
            timer.shutdown()
        for timer in cls.world.timers:
            timer.join()
        shutil.rmtree(cls.summary_dir, ignore_errors=True)

    def setUp(self):
        self.world.reset()
        for name in self.stats:
            wait_for(lambda: self.evaluated(name) and self.last(name).land_points == 5
                     and abs(self.last(name).nearest_person_distance - 3.0) < 1e-6, 20.0,
                     f"the hand-made map evaluated by {name}, the vehicle 3 m from the person")

    def last(self, name="evaluator"):
        return self.stats[name][-1]

    def evaluated(self, name):
        return bool(self.stats[name]) and not math.isnan(self.last(name).iou)

    def logged(self, node, text):
        return any(m.name == node and text in m.msg for m in list(self.logs))

    def test_figures_of_a_hand_made_map(self):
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
        count = len(self.stats["evaluator"])
        wait_for(lambda: len(self.stats["evaluator"]) - count > 12, 1.0, "stats at more than 12 Hz")

    def test_bad_input_is_dropped_with_a_log_line_and_the_node_keeps_serving(self):
        self.world.pause_maps()
        bad_grid = conversions.array_to_grid(np.full((10, 10), 100, np.int8), META)
        bad_grid.data = bad_grid.data[:-3]
        rotated = conversions.array_to_grid(np.full((10, 10), 100, np.int8), META)
        rotated.info.origin.orientation.z, rotated.info.origin.orientation.w = math.sin(0.3), math.cos(0.3)
        other_frame = conversions.array_to_grid(np.full((10, 10), 100, np.int8), GridMeta(1.0, -5.0, -5.0, "odom"))
        # One at a time: the node's map queue holds 2, so maps sent back to back may be dropped
        # unread on a loaded host.
        world = self.world
        for grid, text in ((bad_grid, "dropped map on /occupancy_output: grid data length 97"),
                           (rotated, "dropped map on /occupancy_output: grid origin is rotated"),
                           (other_frame, "dropped map in frame 'odom'")):
            world.publish_map(grid_msg=grid)
            wait_for(lambda: self.logged("/evaluator", text), 5.0, f"the log line '{text}'")
        for publisher, message, text in (
                (world.people_pub, world.people_msg(frame="odom", position=(5.5, 2.5)), "dropped people in frame 'odom'"),
                (world.people_pub, world.people_msg(position=(math.nan, 2.5)), "dropped people: a position is not finite"),
                (world.vehicle.pose_pub, Vehicle.pose_msg((math.inf, 0.0, 1.0)), "dropped pose: position (inf")):
            publisher.publish(message)
            wait_for(lambda: self.logged("/evaluator", text), 5.0, f"the log line '{text}'")
        count = len(self.stats["evaluator"])
        wait_for(lambda: len(self.stats["evaluator"]) > count + 5, 0.5, "6 stats within 0.5 s (still publishing)")
        stats = self.last()
        self.assertAlmostEqual(stats.iou, 8 / 27, places=9)                # the bad maps changed nothing
        self.assertAlmostEqual(stats.nearest_person_distance, 3.0, places=6)

    def test_descent_and_touchdown_give_the_distance_the_success_and_the_summary(self):
        landing, strict = LANDING
        vehicle = self.world.landing_vehicle
        # the summary's series: a flight of more than 20 samples (2 s at 10 Hz, about 10 maps) before the descent
        for name in LANDING:
            wait_for(lambda: sum(math.isfinite(s.nearest_person_distance) for s in self.stats[name]) > 20, 10.0,
                     f"20 samples of the flight by {name}")
        with vehicle.lock:
            vehicle.mode, vehicle.landed_state = "AUTO.LAND", ExtendedState.LANDED_STATE_LANDING
        for name in LANDING:
            wait_for(lambda: not math.isnan(self.last(name).min_descent_distance), 5.0, f"the descent seen by {name}")
        for x, z in ((5.3, 8.0), (5.0, 6.0), (4.7, 3.0), (4.8, 1.0), (4.7, 0.0)):
            with vehicle.lock:
                vehicle.position = [x, 2.5, z]
            wait_for(lambda: all(abs(self.last(name).nearest_person_distance - (x - 2.5)) < 1e-6 for name in LANDING),
                     5.0, f"the pose at x = {x}, z = {z}")
        self.assertFalse(self.last(landing).landed)
        self.assertAlmostEqual(self.last(landing).min_descent_distance, 2.2, places=6)
        with vehicle.lock:
            vehicle.landed_state = ExtendedState.LANDED_STATE_ON_GROUND
        for name in LANDING:
            wait_for(lambda: self.last(name).landed, 5.0, f"touchdown by {name}")
            self.assertAlmostEqual(self.last(name).touchdown_distance, 2.2, places=6)
        self.assertTrue(self.last(landing).success)
        self.assertFalse(self.last(strict).success)
        for name, text in ((landing, "touchdown, nearest person 2.20 m (safety radius 2.00 m): success"),
                           (strict, "(safety radius 3.00 m): FAILURE")):
            wait_for(lambda: self.logged(f"/{name}", text), 5.0, f"the log line '{text}' of {name}")

        with vehicle.lock:
            vehicle.position = [2.5, 2.5, 0.0]          # moved after touchdown: the result stays
        wait_for(lambda: self.last(landing).nearest_person_distance < 1e-6, 5.0, "the pose moved onto the person")
        self.assertAlmostEqual(self.last(landing).touchdown_distance, 2.2, places=6)
        self.assertTrue(self.last(landing).success)

        for path in ("summary.json", "summary_strict.json"):
            wait_for((self.summary_dir / path).exists, 5.0, f"{path} written at touchdown")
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

    def test_bad_parameters_stop_the_node_naming_them(self):
        for param, text in (("_safety_radius:=-1.0", "parameter ~safety_radius = -1.0 is out of range"),
                            ("_publish_rate:=0.0", "parameter ~publish_rate = 0.0 is out of range"),
                            ("_gazebo_prefixes:=[]", "parameter ~gazebo_prefixes = [] is out of range"),
                            ("_safety_mode:=round", "parameter ~safety_mode = 'round'"),
                            ("_summary_path:=/proc/no/summary.json",
                             "parameter ~summary_path = '/proc/no/summary.json'"),
                            ("_max_cells:=0", "parameter ~max_cells = 0 is out of range"),
                            ("_sync_slop:=.inf", "parameter ~sync_slop = inf is out of range"),
                            ("_world_offset:=[1.0, 2.0]", "parameter ~world_offset = [1.0, 2.0] is out of range")):
            name = "__name:=bad_evaluator_" + param.split(":=")[0].strip("_")    # private params stay on the master
            result = subprocess.run(["rosrun", "safety_pipeline", "evaluator", name, param],
                                    capture_output=True, text=True, timeout=30)
            self.assertEqual(result.returncode, 2, result.stdout + result.stderr)
            self.assertIn(text, result.stdout + result.stderr)

    def test_a_mission_that_never_lands_writes_its_summary_at_shutdown(self):
        path = self.summary_dir / "never_landed.json"
        node = subprocess.Popen(["rosrun", "safety_pipeline", "evaluator", "__name:=evaluator_hold",
                                 f"_summary_path:={path}"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            series = []
            rospy.Subscriber("/evaluator_hold/stats", EvaluationStats, series.append)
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

    def test_hostile_maps_are_refused_and_the_next_valid_map_is_evaluated(self):
        world = self.world
        world.pause_maps()
        claim = conversions.array_to_grid(np.zeros((1, 1), np.int8), META)
        claim.info.width = claim.info.height = 20000          # refused on its header, before its data
        hand_made = conversions.array_to_grid(hand_made_grid(), META)
        fine = conversions.array_to_grid(np.zeros((60, 60), np.int8), GridMeta(0.001, 0.0, 0.0, "map"))
        far = conversions.array_to_grid(np.zeros((10, 10), np.int8), GridMeta(1.0, 1e300, 0.0, "map"))
        # a real all-free grid over the budget, six times: one log line (the same complaint is throttled)
        too_large = conversions.array_to_grid(np.zeros((400, 400), np.int8), META)
        for _ in range(6):
            world.publish_map(grid_msg=too_large)
            rospy.sleep(0.1)     # paced: the node's map queue holds 2
        text = "on /occupancy_output: grid of 400 x 400 = 160000 cells exceeds the cell budget max_cells = 100000"
        wait_for(lambda: self.logged("/evaluator", text), 5.0, f"the log line '{text}'")

        def budget():
            return [m.msg for m in list(self.logs) if m.name == "/evaluator" and "exceeds the cell budget" in m.msg]
        assert_nothing_within(0.3, lambda: len(budget()) > 1, "a second cell-budget line")
        self.assertEqual(len(budget()), 1, budget())
        # the others (other numbers are the same complaint: the header claim is looked for at evaluator_strict)
        now = rospy.Time.now()
        for grid, stamp, node, text in (
                (claim, None, "/evaluator_strict",
                 "grid of 20000 x 20000 = 400000000 cells exceeds the cell budget max_cells = 4000000"),
                (fine, None, "/evaluator", "grid resolution 0.001 m is outside [0.01, 100] m"),
                (far, None, "/evaluator", "reaches beyond 1e+06 m of the map origin"),
                (hand_made, now + rospy.Duration(1e6), "/evaluator", "s ahead of now"),
                (hand_made, rospy.Time(1), "/evaluator", "more than ~max_stamp_age = 300.0 s")):
            world.publish_map(grid_msg=grid, stamp=stamp)
            wait_for(lambda: self.logged(node, text), 5.0, f"the log line '{text}' of {node}")
        # then a valid map unlike the hand-made one: nothing occupied, no candidate
        world.publish_map(grid_msg=conversions.array_to_grid(np.zeros((10, 10), np.int8), META))
        wait_for(lambda: self.last().iou == 0.0 and self.last().land_points == 0, 5.0, "the empty map's figures")
        self.assertTrue(math.isnan(self.last().valid_percentage))
        self.assertAlmostEqual(self.last().targets_valid_percentage, 75.0, places=9)

    def test_gazebo_model_states_are_the_people_less_the_spawn_offset(self):
        series, models = [], []
        rospy.Subscriber("/evaluator_gazebo/stats", EvaluationStats, series.append)
        pub = rospy.Publisher("/test_gazebo/model_states", ModelStates, queue_size=2)
        timer = rospy.Timer(rospy.Duration(0.1), lambda _event: models and pub.publish(models[-1]))
        self.addCleanup(timer.shutdown)

        def model_states(people):
            """People at map positions, in Gazebo's world (the vehicle spawned at (10, -4)); the
            ground and the vehicle lie on cell (5, 5): counted as people, they would change the IoU."""
            msg = ModelStates()
            for name, (x, y) in (("ground_plane", (0.5, 0.5)), ("iris", (0.5, 0.5)), *people):
                pose = Pose()
                pose.position.x, pose.position.y, pose.orientation.w = x + 10.0, y - 4.0, 1.0
                msg.name.append(name)
                msg.pose.append(pose)
                msg.twist.append(Twist())
            return msg

        corner = (-4.5, -4.5)   # cell (0, 0): its 3x3 in the grid holds 2 of the occupied cells
        for people, iou, distance in (([("Nurse_0", PERSON)], 8 / 27, 3.0),
                                      ([("Nurse_0", PERSON), ("actor1", corner)], 10 / 34, 3.0),
                                      ([("actor1", corner)], 2 / 17, math.hypot(10.0, 7.0))):
            models.append(model_states(people))
            wait_for(lambda: series and abs(series[-1].iou - iou) < 1e-9
                     and abs(series[-1].nearest_person_distance - distance) < 1e-6, 10.0, f"IoU {iou} of {people}")
            if len(people) == 2:
                broken = model_states(people)
                broken.pose.pop()
                models.append(broken)
                wait_for(lambda: self.logged("/evaluator_gazebo", "dropped model states: 4 names but 3 poses"),
                         10.0, "the mismatch logged")

    def test_the_ground_truth_grid_is_the_authors_and_evaluate_bag_reads_it_back(self):
        grids = []
        rospy.Subscriber("/Ground_Truth_Occupancy_Grid", OccupancyGrid, grids.append)
        wait_for(lambda: grids, 10.0, "a ground-truth grid")
        gt = grids[-1]
        info = gt.info
        self.assertEqual((gt.header.frame_id, info.resolution, info.width, info.height), ("map", 1.0, 300, 300))
        self.assertEqual((info.origin.position.x, info.origin.position.y), (-150.0, -150.0))
        # the 5x5 around the person, the target 1 m from it marked -128, the three free ones -7
        values, counts = np.unique(np.array(gt.data, np.int8), return_counts=True)
        self.assertEqual(dict(zip(values.tolist(), counts.tolist())), {-128: 1, -7: 3, 0: 90000 - 28, 100: 24})
        bag = self.summary_dir / "ground_truth.bag"
        subprocess.run(["rosbag", "record", "--duration=3", "-O", str(bag), "/Ground_Truth_Occupancy_Grid",
                        "/occupancy_output"], capture_output=True, timeout=60, check=True)
        result = subprocess.run(["rosrun", "safety_pipeline", "evaluate_bag", "--json", str(bag)],
                                capture_output=True, text=True, timeout=60)
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        entry = json.loads(result.stdout.strip().splitlines()[-1])[0]
        self.assertAlmostEqual(entry["recomputed"]["iou"], 8 / 27, places=9)
        self.assertAlmostEqual(self.last().iou, 8 / 27, places=9)


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "evaluator", TestEvaluator)
