#!/usr/bin/env python3
"""The real landing_commander started with the parameters of the authors' launch file (and one
misspelt name): it starts, names each older name with the value it is read as, says why the names
without effect do nothing, warns about the unknown name, and behaves by the values: the pose comes
from tf of ~robot_frame (read as ~base_frame), the float ~minimum_stride 2.0 is the stride 2."""
import math
import signal
import subprocess
import unittest

import numpy as np
import rospy
import rostest
from nav_msgs.msg import OccupancyGrid

from safety_pipeline import conversions
from safety_pipeline.conversions import GridMeta
from safety_pipeline.msg import LandingCommanderDebug, LandingTargets
from rostest_helpers import static_transform, wait_for

META = GridMeta(1.0, -20.0, -20.0, "map")
VEHICLE = (8.0, 5.0, 10.0)       # map -> authors_uav
AUTHORS = {"safety_dist": "2.0", "safety_area": "safety_area", "minimum_stride": "2.0", "target_proc_time": "200.0",
           "stride_coef": "0.0416", "robot_frame": "authors_uav", "land_to_base": "False", "debug": "True",
           "show_occupancy_map": "True", "mark_safety_area": "True"}


class TestAuthorsParameters(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_landing_commander_authors")
        cls.tf = static_transform("map", "authors_uav", VEHICLE)
        cls.debug, cls.targets = [], []
        rospy.Subscriber("/authors/landing_commander/debug", LandingCommanderDebug, cls.debug.append)
        rospy.Subscriber("/authors/Debug_Landing_Targets", LandingTargets, cls.targets.append)
        cls.map_pub = rospy.Publisher("/authors/projected_map", OccupancyGrid, queue_size=5)
        params = [f"_{name}:={value}" for name, value in AUTHORS.items()]
        cls.node = subprocess.Popen(
            ["rosrun", "safety_pipeline", "landing_commander", "__name:=landing_commander", "__ns:=authors",
             "_pose_source:=tf", "_safety_distance:=3.0", *params],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        grid = np.zeros((40, 40), np.int8)
        try:
            wait_for(lambda: cls.publish(grid) or len(cls.debug) >= 3, 30.0, "maps served by the authors' node")
        finally:
            cls.node.send_signal(signal.SIGINT)
            cls.output = cls.node.communicate(timeout=20)[0]

    @classmethod
    def publish(cls, grid):
        cls.map_pub.publish(conversions.array_to_grid(grid, META, stamp=rospy.Time.now()))
        rospy.sleep(0.2)

    def test_older_names_are_read_as_the_current_ones_with_their_values(self):
        self.assertIn("parameter ~robot_frame is deprecated: read as ~base_frame = 'authors_uav'; set ~base_frame "
                      "instead", self.output)
        self.assertIn("parameter ~minimum_stride as a float (the authors' type) is deprecated: read as the int 2;",
                      self.output)
        self.assertNotIn("FATAL", self.output)

    def test_names_without_effect_say_why(self):
        for name in ("debug", "show_occupancy_map", "mark_safety_area", "safety_area"):
            self.assertIn(f"parameter ~{name} has no effect in this node (the authors'", self.output)

    def test_an_unknown_name_is_warned_about(self):
        self.assertIn("parameter ~safety_distance is not a parameter of /authors/landing_commander", self.output)
        for name in AUTHORS:
            self.assertNotIn(f"parameter ~{name} is not a parameter", self.output)

    def test_behaviour_follows_the_values(self):
        self.assertTrue(all(msg.stride == 2 for msg in self.debug), [msg.stride for msg in self.debug])
        first = self.targets[-1].targets[0]   # nearest the tf pose of authors_uav, not home
        self.assertLess(math.hypot(first.x - VEHICLE[0], first.y - VEHICLE[1]), 1.5, (first.x, first.y))
        self.assertAlmostEqual(first.distance, math.hypot(first.x - VEHICLE[0], first.y - VEHICLE[1]), places=6)


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "landing_commander_authors", TestAuthorsParameters)
