#!/usr/bin/env python3
"""The real temporal_octomap node with view-aware expiry (lifetime 5 s, memory 60 s) on a
simulated clock this test drives: a person seen, then out of the camera's view for 30 s, is still
occupied in /projected_map; the camera back over the spot, seeing it free, clears it within a
lifetime."""
import time
import unittest

import numpy as np
import rospy
import rostest

from test_temporal_octomap import OctomapDriver, cell
from test_temporal_octomap_sim_time import SimClock

LIFETIME = 5.0   # ~lifetime in temporal_octomap_memory.test
START = 1000.0
NOBODY = np.zeros((0, 3))
AWAY = (60.0, 0.0)   # the vehicle there at 10 m sees x in 49..71 m: the person far out of view


class TestTemporalOctomapMemory(OctomapDriver, unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_temporal_octomap_memory")
        cls.clock = SimClock(START)
        while rospy.Time.now().to_sec() < START:
            time.sleep(0.02)
        cls.start()

    def fly(self, xy, points, start, seconds, step=0.5):
        """Hover at ``xy`` from ``start`` for ``seconds`` of sim time, a cloud of ``points`` each ``step``."""
        type(self).vehicle_xy = xy
        for k in range(int(seconds / step) + 1):
            self.clock.set(start + k * step)
            time.sleep(0.06)   # the tf of this time reaches the node before the cloud
            self.send(points)
        return start + seconds

    def map_at(self, stamp, what):
        """The first map of ``stamp`` or later (a map comes out when it changes: one may be stored already)."""
        return self.maps.wait_for(lambda g: g.header.stamp.to_sec() >= stamp, what=what)

    def test_a_person_out_of_view_for_30_s_is_still_occupied_until_seen_free(self):
        person = [-2.0, 3.0, 1.0]
        seen = self.fly((0.0, 0.0), [person], START, 1.0)
        self.maps.wait_for(lambda g: cell(g, -2.0, 3.0) == 100, what="map with the person")

        away = self.fly(AWAY, NOBODY, seen + 0.5, 30.0)   # empty clouds far from the person
        grid = self.map_at(away, "map 30 s after the person left the view")
        self.assertEqual(cell(grid, -2.0, 3.0), 100, "the person out of view is remembered")
        self.assertEqual(cell(grid, 60.0, 0.0), 0, "the ground under the camera is seen free")

        back = self.fly((0.0, 0.0), NOBODY, away + 0.5, LIFETIME + 1.0)   # over the spot again, nobody there
        grid = self.map_at(back, "map after the camera saw the spot free")
        self.assertNotEqual(cell(grid, -2.0, 3.0), 100, "seen free again, the person is cleared")


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "temporal_octomap_memory", TestTemporalOctomapMemory)
