#!/usr/bin/env python3
"""The mission driver flies the short scenario of sim_vehicle_mission.yaml through /mavros only:
take-off to 4 m, the survey over (4, 0) and (4, 3), AUTO.LAND, touchdown, disarm, DONE; a malformed
mission section stops the driver naming the file and the key."""
import subprocess
import tempfile
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from mavros_msgs.msg import State
from std_msgs.msg import String


class TestSimVehicleMission(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_sim_vehicle_mission")

    def test_mission_flies_and_lands(self):
        phases, track, states = [], [], []
        rospy.Subscriber("/mission_driver/status", String, lambda m: phases.append(m.data))
        rospy.Subscriber("/mavros/local_position/pose", PoseStamped,
                         lambda m: track.append((m.pose.position.x, m.pose.position.y, m.pose.position.z)))
        rospy.Subscriber("/mavros/state", State, lambda m: states.append((m.mode, m.armed)))
        deadline = rospy.get_time() + 90.0
        while not phases or phases[-1] != "DONE":
            self.assertLess(rospy.get_time(), deadline, f"mission not done: phases {phases}, at {track[-1:]}")
            rospy.sleep(0.1)
        self.assertEqual([p for p in phases if p in ("SURVEY", "LANDING", "DONE")], ["SURVEY", "LANDING", "DONE"])
        self.assertAlmostEqual(max(z for _, _, z in track), 4.0, delta=0.3)
        self.assertTrue(any(abs(x - 4.0) < 0.5 and abs(y - 3.0) < 0.5 for x, y, _ in track), "survey end missed")
        x, y, z = track[-1]
        self.assertAlmostEqual(z, 0.0, delta=0.02)
        self.assertIn(("OFFBOARD", True), states)
        self.assertIn(("AUTO.LAND", True), states)
        self.assertEqual(states[-1], ("AUTO.LAND", False))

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
