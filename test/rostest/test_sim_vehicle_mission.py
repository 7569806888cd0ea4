#!/usr/bin/env python3
"""The mission driver flies the short scenario of sim_vehicle_mission.yaml through /mavros only,
with sim_world's /clock at half the wall's pace: take-off to 4 m, the survey over (4, 0) and
(4, 3), AUTO.LAND, touchdown, disarm, DONE. The vehicle runs on the sim clock: AUTO.LAND descends
at 0.7 m/s of sim time (1.4 m/s of it were the emulator on the wall clock), and tf map -> base_link
never repeats a stamp (tf2 would reject it). A malformed mission section stops the driver naming
the file and the key."""
import subprocess
import tempfile
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from mavros_msgs.msg import State
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage


class TestSimVehicleMission(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_sim_vehicle_mission")

    def test_mission_flies_and_lands_on_sim_time(self):
        phases, track, states = [], [], []
        landing_from = []  # index into track when AUTO.LAND was first reported
        rospy.Subscriber("/mission_driver/status", String, lambda m: phases.append(m.data))
        rospy.Subscriber("/mavros/local_position/pose", PoseStamped, lambda m: track.append(
            (m.header.stamp.to_sec(), m.pose.position.x, m.pose.position.y, m.pose.position.z)))

        def on_state(msg):
            states.append((msg.mode, msg.armed))
            if msg.mode == "AUTO.LAND" and not landing_from:
                landing_from.append(len(track))
        rospy.Subscriber("/mavros/state", State, on_state)
        tf_stamps = []
        rospy.Subscriber("/tf", TFMessage, lambda m: tf_stamps.extend(
            t.header.stamp for t in m.transforms if t.child_frame_id == "base_link"))
        wall_start, deadline = time.monotonic(), time.monotonic() + 120.0  # wall: sim time may stall
        while not phases or phases[-1] != "DONE":
            self.assertLess(time.monotonic(), deadline, f"mission not done: phases {phases}, at {track[-1:]}")
            time.sleep(0.1)
        wall = time.monotonic() - wall_start
        # The driver saw the disarm on its own connection to /mavros/state; this one may lag behind.
        while not states or states[-1][1]:
            self.assertLess(time.monotonic(), deadline + 10.0, f"no disarmed state after DONE: {states[-3:]}")
            time.sleep(0.1)
        self.assertEqual([p for p in phases if p in ("SURVEY", "LANDING", "DONE")], ["SURVEY", "LANDING", "DONE"])
        stamps, xs, ys, zs = np.array(track).T
        self.assertAlmostEqual(zs.max(), 4.0, delta=0.3)
        self.assertTrue(np.any((abs(xs - 4.0) < 0.5) & (abs(ys - 3.0) < 0.5)), "survey end missed")
        self.assertAlmostEqual(zs[-1], 0.0, delta=0.02)
        self.assertIn(("OFFBOARD", True), states)
        self.assertIn(("AUTO.LAND", True), states)
        self.assertEqual(states[-1], ("AUTO.LAND", False))

        # Sim time: the stamps advanced at no more than half the wall's pace ...
        self.assertLess(stamps[-1] - stamps[0], 0.6 * wall)
        # ... and the descent is 0.7 m/s of it (past the first half metre, before the ground).
        descent = slice(landing_from[0], None)
        t, z = stamps[descent], zs[descent]
        steady = (z < 3.4) & (z > 0.4)
        self.assertGreater(np.count_nonzero(steady), 20)
        rate = np.polyfit(t[steady], z[steady], 1)[0]
        self.assertAlmostEqual(rate, -0.7, delta=0.05)
        self.assertGreater(len(tf_stamps), 100)
        self.assertEqual(len(set(tf_stamps)), len(tf_stamps), "tf map -> base_link repeated a stamp")

    def test_malformed_mission_stops_the_driver_naming_file_and_key(self):
        with tempfile.NamedTemporaryFile("w", suffix=".yaml") as scenario:
            scenario.write("mission:\n  takeoff_altitude: 10\n  survey: {lawnmower: {origin: [0, 0], size: [9, 9]}}\n")
            scenario.flush()
            result = subprocess.run(["rosrun", "safety_pipeline", "mission_driver", "__name:=bad_mission",
                                     f"_scenario:={scenario.name}"], capture_output=True, text=True, timeout=30)
        output = result.stdout + result.stderr
        self.assertEqual(result.returncode, 2, output)
        self.assertIn(f"{scenario.name}: mission.survey.lawnmower: missing spacing", output)


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "sim_vehicle_mission", TestSimVehicleMission)
