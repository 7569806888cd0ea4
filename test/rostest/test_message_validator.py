#!/usr/bin/env python3
"""Drives the real message_validator nodes: valid messages come back intact, malformed ones
are rejected with their reason while the node keeps serving, bad parameters stop the node."""
import queue
import unittest

import numpy as np
import rospy
import rostest
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import Header, String

from safety_pipeline import conversions
from safety_pipeline.conversions import GridMeta
from rostest_helpers import run_node, wait_for


class Collector:
    def __init__(self, topic, msg_type):
        self.items = queue.Queue()
        self.subscriber = rospy.Subscriber(topic, msg_type, self.items.put)

    def next(self, timeout=10.0):
        return self.items.get(timeout=timeout)


def wait_for_connections(publisher, *collectors, timeout=10.0):
    """Until the validator subscribes to ``publisher`` and the collectors to the validator."""
    wait_for(lambda: publisher.get_num_connections() > 0, timeout, f"a subscriber of {publisher.resolved_name}")
    for collector in collectors:
        wait_for(lambda: collector.subscriber.get_num_connections() > 0, timeout,
                 f"the connection of {collector.subscriber.resolved_name}")


class TestMessageValidator(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_message_validator")

    def test_grid_round_trip_rejection_and_recovery(self):
        output = Collector("/grid_validator/output", OccupancyGrid)
        rejected = Collector("/grid_validator/rejected", String)
        publisher = rospy.Publisher("/grid_in", OccupancyGrid, queue_size=10)
        wait_for_connections(publisher, output, rejected)

        array = np.array([[0, 100, -1], [50, 0, 0]], dtype=np.int8)
        good = conversions.array_to_grid(array, GridMeta(0.25, -3.0, 4.0, "map"))
        publisher.publish(good)
        echoed = output.next()
        self.assertEqual(list(echoed.data), list(good.data))
        self.assertEqual((echoed.info.width, echoed.info.height), (3, 2))
        self.assertAlmostEqual(echoed.info.resolution, 0.25)

        bad = conversions.array_to_grid(array, GridMeta(0.25, -3.0, 4.0, "map"))
        bad.data = bad.data[:-2]
        publisher.publish(bad)
        self.assertIn("data length 4 does not equal width x height", rejected.next().data)
        bad.data = good.data
        bad.info.resolution = 0.0
        publisher.publish(bad)
        self.assertIn("resolution must be a positive", rejected.next().data)

        publisher.publish(good)  # still serving after the rejections
        self.assertEqual(list(output.next().data), list(good.data))
        self.assertTrue(output.items.empty())

    def test_cloud_round_trip_and_missing_field(self):
        output = Collector("/cloud_validator/output", PointCloud2)
        rejected = Collector("/cloud_validator/rejected", String)
        publisher = rospy.Publisher("/cloud_in", PointCloud2, queue_size=10)
        wait_for_connections(publisher, output, rejected)

        points = np.array([[1.0, 2.0, 10.0, 0.8], [0.5, -1.0, 9.5, 0.6]])
        fields = ("x", "y", "z", "confidence")
        publisher.publish(conversions.array_to_cloud(points, fields, Header(frame_id="stereo_cam_optical")))
        echoed = output.next()
        self.assertEqual(echoed.header.frame_id, "stereo_cam_optical")
        np.testing.assert_allclose(conversions.cloud_to_array(echoed, fields), points, rtol=1e-6)

        publisher.publish(conversions.array_to_cloud(points[:, :3]))
        self.assertIn("no field confidence", rejected.next().data)

    def test_bad_parameter_stops_the_node_naming_it(self):
        status, output = run_node("message_validator", "bad_validator", "_kind:=bogus")
        self.assertEqual(status, 2, output)
        self.assertIn("parameter ~kind = 'bogus' is out of range", output)


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "message_validator", TestMessageValidator)
