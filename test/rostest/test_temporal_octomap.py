#!/usr/bin/env python3
"""Drives the real temporal_octomap node: tf (map -> base_link -> stereo_cam -> stereo_cam_optical,
the simulator's mounting), camera_info and people clouds from this test node. Asserts the
projected map (100 / 0 / -1), expiry after the lifetime, marker colours following the remaining
lifetime, NaN points counted, malformed clouds and a cloud in an unknown frame dropped with their
reason while the node keeps serving, and bad parameters stopping the node."""
import math
import subprocess
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Log
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import CameraInfo, PointCloud2, PointField
from std_msgs.msg import Header
from visualization_msgs.msg import Marker, MarkerArray

from safety_pipeline import conversions
from safety_pipeline.msg import TemporalOctomapDebug

LIFETIME = 2.0  # ~lifetime in temporal_octomap.test
HEIGHT = 10.0
BASE_TO_CAMERA = Rotation.from_euler("y", math.pi / 2)  # camera body x along the view, looking down
CAMERA_TO_OPTICAL = Rotation.from_euler("xyz", [-math.pi / 2, 0.0, -math.pi / 2])
MAP_TO_OPTICAL = BASE_TO_CAMERA * CAMERA_TO_OPTICAL  # base_link is level, at (0, 0, HEIGHT)
FIELDS = ("x", "y", "z", "confidence")


def to_optical(map_points):
    """Map-frame points as seen in the optical frame (the camera at (0, 0, HEIGHT))."""
    return MAP_TO_OPTICAL.inv().apply(np.asarray(map_points, dtype=float) - [0.0, 0.0, HEIGHT])


def transform(parent, child, xyz, rotation, stamp):
    msg = TransformStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = parent
    msg.child_frame_id = child
    msg.transform.translation.x, msg.transform.translation.y, msg.transform.translation.z = xyz
    q = msg.transform.rotation
    q.x, q.y, q.z, q.w = rotation.as_quat()
    return msg


class Latest:
    """Every message of a topic with its wall receipt time."""

    def __init__(self, topic, msg_type):
        self.messages = []
        self.lock = threading.Lock()
        self.subscriber = rospy.Subscriber(topic, msg_type, self._store, queue_size=50)

    def _store(self, msg):
        with self.lock:
            self.messages.append((time.monotonic(), msg))

    def wait_for(self, predicate, timeout=10.0, what="message"):
        """The first stored or arriving message that satisfies predicate."""
        deadline = time.monotonic() + timeout
        seen = 0
        while time.monotonic() < deadline and not rospy.is_shutdown():
            with self.lock:
                fresh = self.messages[seen:]
                seen = len(self.messages)
            for _, msg in fresh:
                if predicate(msg):
                    return msg
            time.sleep(0.02)
        raise AssertionError(f"no {what} within {timeout} s")

    def clear(self):
        with self.lock:
            self.messages = []


def cell(grid, x, y):
    array, meta = conversions.grid_to_array(grid)
    row, col = meta.world_to_cell(x, y)
    if 0 <= row < array.shape[0] and 0 <= col < array.shape[1]:
        return int(array[row, col])
    return -1


def cubes(array):
    """(points (N, 3), colours (N, 4)) of the CUBE_LIST in a MarkerArray; empty after a DELETE."""
    marker = array.markers[0]
    if marker.action == Marker.DELETE:
        return np.zeros((0, 3)), np.zeros((0, 4))
    assert marker.type == Marker.CUBE_LIST and len(marker.points) == len(marker.colors)
    return (np.array([[p.x, p.y, p.z] for p in marker.points]).reshape(-1, 3),
            np.array([[c.r, c.g, c.b, c.a] for c in marker.colors]).reshape(-1, 4))


def colour_near(array, xyz, tolerance=0.5):
    points, colours = cubes(array)
    if len(points) == 0:
        return None
    distances = np.linalg.norm(points - xyz, axis=1)
    return colours[np.argmin(distances)] if distances.min() <= tolerance else None


class OctomapDriver:
    """Collectors of the node's outputs, tf of the vehicle and camera, camera_info and clouds."""

    @classmethod
    def start(cls):
        cls.maps = Latest("/projected_map", OccupancyGrid)
        cls.markers = Latest("/occupied_cells_vis_array", MarkerArray)
        cls.debug = Latest("/temporal_octomap/debug", TemporalOctomapDebug)
        cls.logs = Latest("/rosout", Log)
        cls.cloud_pub = rospy.Publisher("/PointCloud", PointCloud2, queue_size=10)
        cls.info_pub = rospy.Publisher("/stereo/left/camera_info", CameraInfo, queue_size=10)
        now = rospy.Time.now()
        cls.static = tf2_ros.StaticTransformBroadcaster()
        cls.static.sendTransform([
            transform("base_link", "stereo_cam", (0.0, 0.0, 0.0), BASE_TO_CAMERA, now),
            transform("stereo_cam", "stereo_cam_optical", (0.0, 0.0, 0.0), CAMERA_TO_OPTICAL, now)])
        cls.broadcaster = tf2_ros.TransformBroadcaster()
        cls.stop_tf = threading.Event()
        threading.Thread(target=cls._publish_vehicle, daemon=True).start()
        deadline = time.monotonic() + 15.0
        outputs = (cls.maps, cls.markers, cls.debug)
        while (cls.cloud_pub.get_num_connections() == 0 or cls.info_pub.get_num_connections() == 0
               or any(o.subscriber.get_num_connections() == 0 for o in outputs)):
            assert time.monotonic() < deadline, "temporal_octomap did not connect"
            time.sleep(0.05)

    @classmethod
    def tearDownClass(cls):
        cls.stop_tf.set()

    vehicle_xy = (0.0, 0.0)   # where the vehicle hovers at HEIGHT; to_optical assumes (0, 0)

    @classmethod
    def _publish_vehicle(cls):
        while not cls.stop_tf.is_set() and not rospy.is_shutdown():
            cls.broadcaster.sendTransform(transform("map", "base_link", (*cls.vehicle_xy, HEIGHT), Rotation.identity(),
                                                    rospy.Time.now()))
            time.sleep(0.05)

    def send(self, map_points, frame="stereo_cam_optical", cloud=None):
        """camera_info and a cloud (of map_points, or the given one), stamped now, as a camera does."""
        header = Header(stamp=rospy.Time.now(), frame_id=frame)
        info = CameraInfo(header=header, width=640, height=480)
        info.K = [320.0, 0.0, 319.5, 0.0, 320.0, 239.5, 0.0, 0.0, 1.0]
        self.info_pub.publish(info)
        if cloud is None:
            points = to_optical(map_points).reshape(-1, 3)
            cloud = conversions.array_to_cloud(np.column_stack([points, np.full(len(points), 0.9)]), FIELDS, header)
        cloud.header = header
        self.cloud_pub.publish(cloud)

    def stream(self, map_points, seconds, rate=10.0):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.send(map_points)
            time.sleep(1.0 / rate)


class TestTemporalOctomap(OctomapDriver, unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_temporal_octomap")
        cls.start()

    def test_people_are_mapped_coloured_by_lifetime_and_expire(self):
        self.maps.clear()  # a map stored before other tests' people expired must not count
        self.maps.wait_for(lambda g: not (conversions.grid_to_array(g)[0] == 100).any(), timeout=LIFETIME + 3.0,
                           what="map without people (other tests' expired)")
        person = [3.2, 2.2, 1.0]  # inside a 0.5 m cell, off its edges
        self.stream([person], 1.0)
        grid = self.maps.wait_for(lambda g: cell(g, 3.2, 2.2) == 100, what="map with the person")
        self.assertEqual(grid.header.frame_id, "map")
        self.assertAlmostEqual(grid.info.resolution, 0.5)
        self.assertEqual(cell(grid, -4.0, -4.0), 0)   # footprint: observed free
        self.assertEqual(cell(grid, 1.0, -6.0), 0)
        self.assertEqual(cell(grid, 0.0, 40.0), -1)   # never seen
        self.assertEqual(cell(grid, 13.0, 0.0), -1)   # beyond the image edge (10 m at f = 320 px)
        occupied = np.argwhere(conversions.grid_to_array(grid)[0] == 100)
        self.assertEqual(len(occupied), 1, f"only the person's cell is occupied, not {occupied.tolist()}")

        fresh = self.markers.wait_for(lambda m: colour_near(m, person) is not None, what="marker of the person")
        r, g, b, a = colour_near(fresh, person)
        self.assertGreater(r, 0.6)
        self.assertLess(b, 0.4)
        self.assertEqual(fresh.markers[0].header.frame_id, "map")

        # No more clouds: the marker turns from red to blue, then the person and the ground expire.
        self.markers.clear()
        self.maps.clear()
        stopped = time.monotonic()
        self.maps.wait_for(lambda g: cell(g, 3.2, 2.2) == -1 and cell(g, -4.0, -4.0) == -1,
                           timeout=LIFETIME + 3.0, what="map with the person expired")
        waited = time.monotonic() - stopped
        self.assertGreater(waited, LIFETIME - 1.0, "expired too early")
        with self.markers.lock:
            reds = [colour_near(m, person) for _, m in self.markers.messages]
        reds = [c[0] for c in reds if c is not None]
        self.assertGreaterEqual(len(reds), 5, "markers at publish_rate while the person fades")
        self.assertTrue(all(later <= earlier + 1e-6 for earlier, later in zip(reds, reds[1:])), reds)
        self.assertLess(reds[-1], 0.35)  # blue by the end
        self.assertGreater(reds[0] - reds[-1], 0.4)
        gone = self.markers.wait_for(lambda m: colour_near(m, person) is None, what="marker gone")
        self.assertEqual(len(cubes(gone)[0]), 0)

    def test_bad_clouds_are_rejected_and_the_node_keeps_serving(self):
        bad = conversions.array_to_cloud(np.ones((3, 2)), ("x", "y"))
        self.send(None, cloud=bad)
        self.logs.wait_for(lambda log: "dropped cloud" in log.msg and "no field z" in log.msg, what="log naming z")
        bad = conversions.array_to_cloud(np.ones((2, 3)), ("x", "y", "z"))
        bad.fields[2].datatype = PointField.FLOAT64
        self.send(None, cloud=bad)
        self.logs.wait_for(lambda log: "cloud field z has datatype 8" in log.msg, what="log naming z's type")
        bad = conversions.array_to_cloud(np.ones((2, 3)), ("x", "y", "z"))
        bad.data = bad.data[:-4]
        self.send(None, cloud=bad)
        self.logs.wait_for(lambda log: "data size 20 is less than width x height x point_step" in log.msg,
                           what="log on the data size")

        self.send([[1.0, 1.0, 1.0]], frame="nowhere")
        self.logs.wait_for(lambda log: "no transform to 'map'" in log.msg, what="error on the unknown frame")

        # Still serving; NaN points are skipped and counted.
        person = [-3.0, 1.0, 1.0]
        with_nan = np.vstack([to_optical([person]), [[math.nan, 0.0, 5.0]]])
        header = Header(stamp=rospy.Time.now(), frame_id="stereo_cam_optical")
        cloud = conversions.array_to_cloud(np.column_stack([with_nan, [0.9, 0.9]]), FIELDS, header)
        self.debug.clear()
        self.send(None, cloud=cloud)
        debug = self.debug.wait_for(lambda d: d.points_invalid == 1, what="debug counting the NaN point")
        self.assertEqual(debug.points_used, 1)
        self.assertGreater(debug.nodes, 0)
        self.assertGreater(debug.map_width, 0)
        self.maps.wait_for(lambda g: cell(g, -3.0, 1.0) == 100, what="map after the bad clouds")

    def test_out_of_range_parameter_stops_the_node_naming_it(self):
        cases = (("_lifetime:=-1.0", "parameter ~lifetime = -1 is out of range"),
                 ("_sensor_model/hit:=0.3", "parameter ~sensor_model/hit = 0.3 is out of range"),
                 ("_publish_rate:=0.0", "parameter ~publish_rate = 0 is out of range"),
                 ("_resolution:=fine", "parameter ~resolution must be of type double"),
                 ("_camera_convention:=Body", "parameter ~camera_convention = 'Body' is out of range"))
        for index, (argument, expected) in enumerate(cases):  # a name each: the parameters stay set
            result = subprocess.run(["rosrun", "safety_pipeline", "temporal_octomap", f"__name:=bad_octomap_{index}",
                                     argument], capture_output=True, text=True, timeout=30)
            self.assertEqual(result.returncode, 2, result.stdout + result.stderr)
            self.assertIn(expected, result.stdout + result.stderr)


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "temporal_octomap", TestTemporalOctomap)
