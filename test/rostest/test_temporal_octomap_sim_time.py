#!/usr/bin/env python3
"""The real temporal_octomap node under use_sim_time with a clock this test controls: nodes are
stamped with message time, marker colours and expiry follow the simulated clock (the lifetime
is 10 simulated seconds; the whole test takes a few wall seconds)."""
import threading
import time
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Clock

from test_temporal_octomap import OctomapDriver, cell, colour_near

LIFETIME = 10.0  # ~lifetime in temporal_octomap_sim_time.test
START = 1000.0


class SimClock:
    """Publishes /clock at 50 Hz wall time with the value last set."""

    def __init__(self, start):
        self.now = start
        self.publisher = rospy.Publisher("/clock", Clock, queue_size=1)
        threading.Thread(target=self._run, daemon=True).start()

    def set(self, seconds):
        self.now = seconds

    def _run(self):
        while not rospy.is_shutdown():
            self.publisher.publish(Clock(clock=rospy.Time.from_sec(self.now)))
            time.sleep(0.02)


class TestTemporalOctomapSimTime(OctomapDriver, unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_temporal_octomap_sim_time")
        cls.clock = SimClock(START)
        while rospy.Time.now().to_sec() < START:  # our own rospy follows /clock too
            time.sleep(0.02)
        cls.start()

    def test_expiry_and_colours_follow_the_simulated_clock(self):
        person = [-2.0, 3.0, 1.0]
        for step in range(6):
            self.clock.set(START + 0.1 * step)
            time.sleep(0.1)
            self.send([person])
        last = START + 0.5
        wall_start = time.monotonic()
        self.maps.wait_for(lambda g: cell(g, -2.0, 3.0) == 100, what="map with the person")

        # Cleared before the clock moves: the one map of the new time (the clock then stands still,
        # so the timer fires no other) must not be cleared away.
        self.maps.clear()
        self.clock.set(last + 0.8 * LIFETIME)  # 8 simulated seconds later: fading
        grid = self.maps.wait_for(lambda g: g.header.stamp.to_sec() >= last + 0.8 * LIFETIME, what="map at the new time")
        self.assertEqual(cell(grid, -2.0, 3.0), 100)
        self.assertEqual(cell(grid, 0.0, 0.0), 0)
        marker = self.markers.wait_for(
            lambda m: m.markers[0].header.stamp.to_sec() >= last + 0.8 * LIFETIME and colour_near(m, person) is not None,
            what="marker at the new time")
        red, _, blue, _ = colour_near(marker, person)
        self.assertAlmostEqual(red, 0.2, delta=0.05)
        self.assertAlmostEqual(blue, 0.8, delta=0.05)

        self.maps.clear()
        self.clock.set(last + LIFETIME + 0.5)  # past the lifetime: the person and the ground expire
        grid = self.maps.wait_for(lambda g: g.header.stamp.to_sec() >= last + LIFETIME + 0.5, what="map after expiry")
        self.assertEqual(cell(grid, -2.0, 3.0), -1)
        self.assertEqual(cell(grid, 0.0, 0.0), -1)
        self.assertLess(time.monotonic() - wall_start, LIFETIME, "expiry followed the simulated clock, not the wall")


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "temporal_octomap_sim_time", TestTemporalOctomapSimTime)
