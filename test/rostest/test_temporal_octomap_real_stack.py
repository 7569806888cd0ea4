#!/usr/bin/env python3
"""The real temporal_octomap with the authors' parameters (their launch file's names and values,
plus one unknown name): each gets its warning and the values used are the mapped ones (a 1.0 m
grid, a lifetime of 3600 s measured from the marker colours, observed ground free). Then what a
real stack gets wrong: without a map -> base_link transform (stock MAVROS) one error names it and
its fixes; with a camera frame in body convention one error names the convention and nothing is
inserted; then valid clouds are mapped. Each case runs a node of its own, without the map ->
base_link transform until the case sends it."""
import signal
import subprocess
import threading
import time
import unittest

import numpy as np
import rosgraph
import rospy
import rostest
import tf2_ros
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Log
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import CameraInfo, PointCloud2
from std_msgs.msg import Header
from visualization_msgs.msg import MarkerArray

from safety_pipeline import conversions
from safety_pipeline.msg import TemporalOctomapDebug
from rostest_helpers import assert_nothing_within, wait_for
from test_temporal_octomap import (BASE_TO_CAMERA, CAMERA_TO_OPTICAL, FIELDS, HEIGHT, Latest, cell, colour_near,
                                   to_optical, transform)

NAME = "authors_octomap"
# The authors' launch file, plus a misspelt name.
AUTHORS = {"frame_id": "map", "latch": False, "color_factor": 0.8, "publish_Markers_Topic": True,
           "publish_free_space": False, "res": 1.0, "min_x_size": 0.0, "min_y_size": 0.0, "max_range": 20.0,
           "sensor_model/hit": 0.7, "sensor_model/miss": 0.3, "sensor_model/min": 0.5, "sensor_model/max": 0.7,
           "Occupancy_Thres": 0.5, "decaytime/sec": 3600, "decaytime/nsec": 0, "publish_rat": 5.0}
PERSON = [1.4, 2.4, 1.4]   # in the 1.0 m voxel centred at (1.5, 2.5, 1.5)
# The authors' camera frame: base_link -> stereo_cam in body convention (x forward, looking down).
BODY = Rotation.from_quat([0.0, 0.7071068, 0.0, 0.7071068])


class TestTemporalOctomapRealStack(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_temporal_octomap_real_stack")
        cls.maps = Latest("/projected_map", OccupancyGrid)
        cls.markers = Latest("/occupied_cells_vis_array", MarkerArray)
        cls.debug = Latest(f"/{NAME}/debug", TemporalOctomapDebug)
        cls.logs = Latest("/rosout", Log)
        cls.cloud_pub = rospy.Publisher("/PointCloud", PointCloud2, queue_size=10)
        cls.info_pub = rospy.Publisher("/stereo/left/camera_info", CameraInfo, queue_size=10)
        for name, value in AUTHORS.items():
            rospy.set_param(f"/{NAME}/{name}", value)
        # Stock MAVROS: the camera mount is there, map -> base_link is not.
        cls.static = tf2_ros.StaticTransformBroadcaster()
        cls.mount = [transform("base_link", "stereo_cam", (0.0, 0.0, 0.0), BASE_TO_CAMERA, rospy.Time.now()),
                     transform("stereo_cam", "stereo_cam_optical", (0.0, 0.0, 0.0), CAMERA_TO_OPTICAL, rospy.Time.now()),
                     transform("base_link", "authors_cam", (0.0, 0.0, 0.0), BODY, rospy.Time.now())]
        cls.master = rosgraph.Master(rospy.get_name())

    def setUp(self):
        self.static.sendTransform(self.mount)
        for collector in (self.maps, self.markers, self.debug, self.logs):
            collector.clear()
        self.node = subprocess.Popen(["rosrun", "safety_pipeline", "temporal_octomap", f"__name:={NAME}"],
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.output = []
        threading.Thread(target=lambda: self.output.extend(self.node.stdout), daemon=True).start()
        wait_for(self.subscribed, 20.0, "the subscriptions of temporal_octomap")

    def tearDown(self):
        self.node.send_signal(signal.SIGINT)
        self.node.wait(10)

    def subscribed(self):
        """Whether the master lists the node among the subscribers of the clouds and camera_info."""
        subscribers = dict(self.master.getSystemState()[1])
        return all(f"/{NAME}" in subscribers.get(topic, []) for topic in ("/PointCloud", "/stereo/left/camera_info"))

    def send(self, map_points, frame):
        """camera_info and a cloud of map_points as the optical frame sees them, in ``frame``; returns the stamp."""
        header = Header(stamp=rospy.Time.now(), frame_id=frame)
        info = CameraInfo(header=header, width=640, height=480)
        info.K = [320.0, 0.0, 319.5, 0.0, 320.0, 239.5, 0.0, 0.0, 1.0]
        self.info_pub.publish(info)
        points = to_optical(map_points).reshape(-1, 3)
        self.cloud_pub.publish(conversions.array_to_cloud(np.column_stack([points, np.full(len(points), 0.9)]),
                                                          FIELDS, header))
        return header.stamp

    def errors(self, text):
        with self.logs.lock:
            return [m for _, m in self.logs.messages if m.name == f"/{NAME}" and m.level == Log.ERROR and text in m.msg]

    def test_the_authors_parameters_warn_and_map_to_the_values_used(self):
        wait_for(lambda: any("publish_rat" in line for line in self.output), 10.0, "the warning on ~publish_rat")
        output = "".join(self.output)
        for expected in (
                "parameter ~res is deprecated: read as ~resolution = 1; set ~resolution instead",
                "parameter ~Occupancy_Thres is deprecated: read as ~occupancy_threshold = 0.5",
                "parameters ~decaytime/sec and ~decaytime/nsec are deprecated: read as ~lifetime = 3600 s",
                "parameter ~lifetime = 3600 s is unsafe: ground seen free stays free for 3600 s",
                "parameter ~sensor_model/min = 0.5 would keep a voxel seen free at probability >= 0.5",
                "using 0.12 instead",
                "parameter ~latch has no effect in this node (projected_map is always latched",
                "parameter ~color_factor has no effect", "parameter ~publish_Markers_Topic has no effect",
                "parameter ~publish_free_space has no effect", "parameter ~min_x_size has no effect",
                "parameter ~min_y_size has no effect",
                f"parameter ~publish_rat is not a parameter of /{NAME}: ignored"):
            self.assertIn(expected, output)
        for used in ("frame_id", "max_range", "sensor_model/hit", "sensor_model/miss", "sensor_model/max"):
            self.assertNotIn(f"~{used} is not a parameter", output)
        self.assertIsNone(self.node.poll(), "the node stopped on the authors' values")

    def test_without_map_to_base_link_one_error_names_the_transform_and_its_fixes(self):
        end = time.monotonic() + 2.0
        while time.monotonic() < end:
            self.send([PERSON], "stereo_cam_optical")
            time.sleep(0.1)     # paced: clouds at 10 Hz
        self.logs.wait_for(lambda m: m.name == f"/{NAME}" and "no transform to 'map'" in m.msg, what="the tf error")
        assert_nothing_within(0.5, lambda: len(self.errors("no transform to 'map'")) > 1, "a second tf error")
        errors = self.errors("no transform to 'map'")
        self.assertEqual(len(errors), 1, [m.msg for m in errors])
        for part in ("dropping every cloud in frame 'stereo_cam_optical'", "nothing publishes frame 'map'",
                     "pose_tf:=true", "mavros/local_position/pose", "local_position/tf/send: true",
                     "px4_config.yaml", "publish_camera_tf:=true"):
            self.assertIn(part, errors[0].msg)
        self.assertEqual(self.debug.messages, [], "a cloud was inserted without its transform")

    def test_a_body_convention_camera_frame_is_named_and_nothing_is_inserted(self):
        self.static.sendTransform(self.mount + [transform("map", "base_link", (0.0, 0.0, HEIGHT), Rotation.identity(),
                                                          rospy.Time.now())])
        end = time.monotonic() + 1.5
        while time.monotonic() < end:
            self.send([PERSON], "authors_cam")
            time.sleep(0.1)     # paced: clouds at 10 Hz
        log = self.logs.wait_for(lambda m: m.name == f"/{NAME}" and "camera convention" in m.msg,
                                 what="the convention error")
        assert_nothing_within(0.5, lambda: len(self.errors("camera convention")) > 1, "a second convention error")
        self.assertEqual(len(self.errors("camera convention")), 1)
        for part in ("dropped cloud in frame 'authors_cam': all 1 of its points land at z = ",
                     "outside [~occupancy_min_z, ~occupancy_max_z] = [-1, 3] m", "REP 103", "body convention", "camera_convention (optical",
                     "nothing of this cloud"):
            self.assertIn(part, log.msg)
        self.assertEqual(self.debug.messages, [], "a cloud in the wrong convention was inserted")
        grid = self.maps.wait_for(lambda g: g.header.stamp > log.header.stamp, what="map after the error")
        self.assertFalse((conversions.grid_to_array(grid)[0] != -1).any(), "the map is not empty")

        # The same people in the optical frame: mapped on a 1.0 m grid, the observed ground free
        # (with sensor_model/min 0.5 it read as occupied).
        stamp = self.send([PERSON], "stereo_cam_optical")
        self.debug.wait_for(lambda d: d.header.stamp == stamp, what="insertion of the optical cloud")
        grid = self.maps.wait_for(lambda g: cell(g, PERSON[0], PERSON[1]) == 100, what="map of the person")
        self.assertAlmostEqual(grid.info.resolution, 1.0)
        self.assertEqual(cell(grid, -4.0, -4.0), 0)
        self.assertEqual((conversions.grid_to_array(grid)[0] == 100).sum(), 1)
        # The lifetime, from the colour of the person's voxel (red = remaining lifetime) 2 s on.
        marker = self.markers.wait_for(
            lambda m: (m.markers[0].header.stamp - stamp).to_sec() > 2.0 and colour_near(m, PERSON) is not None,
            what="marker 2 s after the cloud")
        red = colour_near(marker, PERSON)[0]
        lifetime = (marker.markers[0].header.stamp - stamp).to_sec() / (1.0 - red)
        self.assertAlmostEqual(lifetime, 3600.0, delta=36.0)


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "temporal_octomap_real_stack", TestTemporalOctomapRealStack)
