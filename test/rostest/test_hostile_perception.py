#!/usr/bin/env python3
"""Plays hostile clouds to the real temporal_octomap and people_tracker between valid ones (static
tf map -> base_link -> stereo_cam -> stereo_cam_optical, two standing people): 16,000 points on one
spot, 4e9 rows of nothing, stamps of 2^31 + 10 s, 1 s and now + 1e6 s. For each: one error line
from each node naming the problem, the map (people 100, ground 0) and the tracks (same ids) left as
they were, and both nodes serving the next valid cloud."""
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Log
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import CameraInfo, PointCloud2, PointField
from std_msgs.msg import Header

from safety_pipeline import conversions
from safety_pipeline.msg import TemporalOctomapDebug, Tracks
from test_temporal_octomap import BASE_TO_CAMERA, CAMERA_TO_OPTICAL, FIELDS, HEIGHT, Latest, cell, to_optical, transform

PEOPLE = [[3.2, 2.2, 1.0], [-3.0, 1.0, 1.0]]
GROUND = (-4.0, -4.0)        # observed free ground (the footprint)
OCTOMAP, TRACKER = "/temporal_octomap", "/people_tracker"
LOG_PERIOD = 5.0             # s, the nodes' throttle of one kind of error


class TestHostilePerception(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_hostile_perception")
        cls.maps = Latest("/projected_map", OccupancyGrid)
        cls.debug = Latest("/temporal_octomap/debug", TemporalOctomapDebug)
        cls.tracks = Latest("/people_tracker/tracks", Tracks)
        cls.logs = Latest("/rosout", Log)
        cls.cloud_pub = rospy.Publisher("/PointCloud", PointCloud2, queue_size=10)
        cls.info_pub = rospy.Publisher("/stereo/left/camera_info", CameraInfo, queue_size=10)
        cls.static = tf2_ros.StaticTransformBroadcaster()   # static: any stamp transforms
        now = rospy.Time.now()
        cls.static.sendTransform([
            transform("map", "base_link", (0.0, 0.0, HEIGHT), Rotation.identity(), now),
            transform("base_link", "stereo_cam", (0.0, 0.0, 0.0), BASE_TO_CAMERA, now),
            transform("stereo_cam", "stereo_cam_optical", (0.0, 0.0, 0.0), CAMERA_TO_OPTICAL, now)])
        deadline = time.monotonic() + 20.0
        outputs = (cls.maps, cls.debug, cls.tracks)
        while (cls.cloud_pub.get_num_connections() < 2 or cls.info_pub.get_num_connections() < 1
               or any(o.subscriber.get_num_connections() == 0 for o in outputs)):
            assert time.monotonic() < deadline, "the nodes did not connect"
            time.sleep(0.05)

    def cloud(self, map_points, stamp=None):
        points = to_optical(map_points).reshape(-1, 3)
        header = Header(stamp=stamp or rospy.Time.now(), frame_id="stereo_cam_optical")
        return conversions.array_to_cloud(np.column_stack([points, np.full(len(points), 0.9)]), FIELDS, header)

    def send_valid(self):
        """camera_info and a cloud of the people, stamped now; returns the stamp."""
        cloud = self.cloud(PEOPLE)
        info = CameraInfo(header=cloud.header, width=640, height=480)
        info.K = [320.0, 0.0, 319.5, 0.0, 320.0, 239.5, 0.0, 0.0, 1.0]
        info.P = [320.0, 0.0, 319.5, 0.0, 0.0, 320.0, 239.5, 0.0, 0.0, 0.0, 1.0, 0.0]
        self.info_pub.publish(info)
        self.cloud_pub.publish(cloud)
        return cloud.header.stamp

    def track_ids(self, stamp):
        msg = self.tracks.wait_for(lambda m: m.header.stamp == stamp, what="tracks of the valid cloud")
        return sorted(track.id for track in msg.tracks)

    def stream(self, seconds):
        """Valid clouds at 10 Hz; returns the ids of the tracks of the last one."""
        end = time.monotonic() + seconds
        while True:
            stamp = self.send_valid()
            time.sleep(0.1)
            if time.monotonic() > end:
                return self.track_ids(stamp)

    def errors(self, node, text):
        with self.logs.lock:
            return [m for _, m in self.logs.messages if m.name == node and text in m.msg]

    def play(self, cloud, octomap_says, tracker_says, repeat=1):
        """Publishes the hostile cloud ``repeat`` times; asserts one error from each node, the map and
        the tracks left as they were, and both nodes serving the next valid cloud."""
        before = self.stream(0.5)
        self.assertEqual(len(before), len(PEOPLE), "a track per person before the hostile cloud")
        self.logs.clear()
        for _ in range(repeat):
            self.cloud_pub.publish(cloud)
            time.sleep(0.05)
        logged = []
        for node, text in ((OCTOMAP, octomap_says), (TRACKER, tracker_says)):
            log = self.logs.wait_for(lambda m: m.name == node and text in m.msg, what=f"{node}'s error '{text}'")
            self.assertEqual(log.level, Log.ERROR, log.msg)
            logged.append(log.header.stamp)
        # A map the octomap published after its error still holds the people and the ground.
        grid = self.maps.wait_for(lambda g: g.header.stamp > logged[0], what="map after the hostile cloud")
        for x, y, _ in PEOPLE:
            self.assertEqual(cell(grid, x, y), 100, f"the person at ({x}, {y}) was wiped")
        self.assertEqual(cell(grid, *GROUND), 0, "the observed ground was wiped")
        # Both serve the next valid cloud: inserted, and tracked with the same ids.
        stamp = self.send_valid()
        debug = self.debug.wait_for(lambda d: d.header.stamp == stamp, what="insertion of the next valid cloud")
        self.assertEqual(debug.points_used, len(PEOPLE))
        self.assertEqual(self.track_ids(stamp), before, "the tracks changed")
        for node, text in ((OCTOMAP, octomap_says), (TRACKER, tracker_says)):
            self.assertEqual(len(self.errors(node, text)), 1, f"{node}: one error line for {repeat} clouds")

    def test_hostile_clouds_are_refused_and_both_nodes_keep_serving(self):
        self.stream(1.5)
        # The first clouds may come before the octomap has a camera_info (no footprint yet): wait for
        # a map of the people and of the observed ground.
        self.maps.wait_for(lambda g: all(cell(g, x, y) == 100 for x, y, _ in PEOPLE) and cell(g, *GROUND) == 0,
                           what="map of the people and the observed ground")

        # 2^31 + 10 s: tf2 at that stamp killed the tracker (exit -11).
        crash = self.cloud(PEOPLE, rospy.Time(2 ** 31 + 10))
        self.play(crash, "header.stamp 2147483658.000 s is", "header.stamp 2147483658.000 s is")
        first_logged = time.monotonic()
        self.assertIn("ahead of now", self.errors(OCTOMAP, "2147483658")[0].msg)
        self.assertIn("more than ~max_stamp_lead = 1", self.errors(TRACKER, "2147483658")[0].msg)

        # 4e9 rows of nothing: the octomap (and its map timer) stalled for 13.5 s.
        rows = PointCloud2(header=Header(stamp=rospy.Time.now(), frame_id="stereo_cam_optical"), height=4000000000,
                           width=0, point_step=16, row_step=0, is_bigendian=False, is_dense=False,
                           fields=[PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1)
                                   for i, n in enumerate(FIELDS)])
        self.play(rows, "width x height = 0 x 4000000000 is over the budget of ~max_points = 10000",
                  "width x height = 0 x 4000000000 is over the budget of ~max_points = 1000")

        # 1 s with a static tf: it wiped the whole map without a word.
        old = self.cloud([[0.0, 0.0, 1.0]], rospy.Time(1))
        self.play(old, "header.stamp 1.000 s is", "header.stamp 1.000 s is")
        self.assertIn("behind now", self.errors(OCTOMAP, "header.stamp 1.000 s")[0].msg)
        self.assertIn("the map is left as it was", self.errors(OCTOMAP, "header.stamp 1.000 s")[0].msg)
        self.assertIn("the tracks are left as they were", self.errors(TRACKER, "header.stamp 1.000 s")[0].msg)

        # The same kinds of error again (one line per kind and period): after the throttle.
        self.stream(max(0.0, first_logged + LOG_PERIOD + 0.5 - time.monotonic()))
        # now + 1e6 s: it deleted every track silently.
        future = self.cloud(PEOPLE, rospy.Time.now() + rospy.Duration(1e6))
        self.play(future, "ahead of now", "ahead of now")
        # 16,000 points on one spot (256 kB): the tracker's close pairs ran out of memory. Five of
        # them in a row: one error line from each node.
        spot = self.cloud([[1.0, 1.0, 1.0]] * 16000)
        self.assertEqual(len(spot.data), 256000)
        self.play(spot, "width x height = 16000 x 1 is over the budget", "width x height = 16000 x 1 is over the budget",
                  repeat=5)

if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "hostile_perception", TestHostilePerception)
