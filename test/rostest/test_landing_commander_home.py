#!/usr/bin/env python3
"""land_to_base ranks the landing targets from home: the local origin until MAVROS's
home_position/home comes, then the home it gives; a home that is not finite is dropped and the
last one kept. The vehicle stands elsewhere (tf map -> base_link), so ranking from it would differ."""
import math
import unittest

import numpy as np
import rospy
import rostest
from mavros_msgs.msg import HomePosition
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Log

from safety_pipeline import conversions
from safety_pipeline.conversions import GridMeta
from safety_pipeline.msg import LandingTargets
from rostest_helpers import static_transform, wait_for

META = GridMeta(1.0, -20.0, -20.0, "map")   # 40 x 40 m, all free
VEHICLE = (15.0, -15.0, 10.0)
HOME = (-10.0, 12.0)


class TestHome(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_landing_commander_home")
        cls.tf = static_transform("map", "base_link", VEHICLE)
        cls.targets, cls.logs = [], []
        rospy.Subscriber("/Debug_Landing_Targets", LandingTargets, cls.targets.append)
        rospy.Subscriber("/rosout", Log, lambda m: cls.logs.append(m.msg))
        cls.map_pub = rospy.Publisher("/projected_map", OccupancyGrid, queue_size=5)
        cls.home_pub = rospy.Publisher("/mavros/home_position/home", HomePosition, queue_size=5)
        cls.grid = np.zeros((40, 40), np.int8)

    def best_after_maps(self, maps=3):
        count = len(self.targets)
        wait_for(lambda: self.map_pub.publish(conversions.array_to_grid(self.grid, META, stamp=rospy.Time.now()))
                 or (len(self.targets) >= count + maps and self.targets[-1].targets), 20.0, "targets")
        best = self.targets[-1].targets[0]
        return best.x, best.y

    def send_home(self, x, y, logged):
        """Publishes a home at (x, y) and waits for the commander's ``logged`` line on it."""
        home = HomePosition()
        home.header.stamp, home.header.frame_id = rospy.Time.now(), "map"
        home.position.x, home.position.y = x, y
        wait_for(lambda: self.home_pub.get_num_connections() > 0, 10.0, "the home subscription")
        count = len(self.logs)
        self.home_pub.publish(home)
        wait_for(lambda: any(logged in m for m in self.logs[count:]), 5.0, f"the log line '{logged}'")

    def test_targets_are_ranked_from_home(self):
        self.assertLess(math.hypot(*self.best_after_maps()), 1.5, "before any home: from the local origin")
        self.send_home(*HOME, "home at (-10.00, 12.00)")
        x, y = self.best_after_maps()
        self.assertLess(math.hypot(x - HOME[0], y - HOME[1]), 1.5, (x, y))
        self.send_home(math.nan, 3.0, "dropped home position on")   # dropped: home stays
        x, y = self.best_after_maps()
        self.assertLess(math.hypot(x - HOME[0], y - HOME[1]), 1.5, (x, y))


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "landing_commander_home", TestHome)
