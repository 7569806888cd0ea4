#!/usr/bin/env python3
"""Drives two real people_trackers: clouds (x, y, z, confidence) at 10 Hz in the left optical frame
of a camera 12 m above the ground (static tf map -> stereo_cam_optical). The first gets two walkers
at 0.9 m/s and a standing person, every cloud with a NaN point and a duplicate, malformed clouds and
clouds in an unknown frame; a bad parameter stops a third. The second ("border_tracker") gets the
camera's camera_info, which a tracker keeps, and people at the image border: one in the outer band
(tracked with border_noise: standing, it gets no walking speed), one a band further in (tracked,
then coasting when the clouds empty) and one at the centre (dies after max_age)."""
import subprocess
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import TransformStamped
from rosgraph_msgs.msg import Log
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import CameraInfo, PointCloud2
from std_msgs.msg import Header
from visualization_msgs.msg import Marker, MarkerArray

from safety_pipeline import conversions
from safety_pipeline.msg import Tracks
from safety_pipeline.core.geometry import in_image
from safety_pipeline.sim.camera import StereoCamera, optical_pose, vehicle_pose
from rostest_helpers import assert_nothing_within, wait_for

T_MAP_OPTICAL = optical_pose(vehicle_pose(10.0, 5.0, 12.0, 0.3), (0.0, 0.0, 0.0))
FRAME = "stereo_cam_optical"
VELOCITY = np.array([[0.9, 0.0], [0.0, -0.9], [0.0, 0.0]])
START = np.array([[4.0, 2.0], [14.0, 10.0], [10.0, 6.0]])
RATE = 10.0
CAMERA = StereoCamera()
VIEW_MARGIN, MAX_AGE = 2.0, 3.0   # the node's defaults
HEIGHT = 0.9                      # m, of the people's points


def across_border(low, high, low_z, high_z):
    """A ground point along the image's horizontal axis from the centre below the camera whose point
    at height ``low_z`` lies at least ``low`` m inside the image border (at its depth) and whose
    point at ``high_z`` lies less than ``high`` m inside."""
    centre, right = T_MAP_OPTICAL[:2, 3], T_MAP_OPTICAL[:2, 0] / np.linalg.norm(T_MAP_OPTICAL[:2, 0])
    inside = lambda p, z, margin: in_image([np.append(p, z)], T_MAP_OPTICAL, CAMERA.P(), CAMERA.width,
                                           CAMERA.height, margin)[0]
    found = [centre + d * right for d in np.arange(0.0, 30.0, 0.05)
             if inside(centre + d * right, low_z, low) and not inside(centre + d * right, high_z, high)]
    return found[len(found) // 2]


def truth(t):
    return START + VELOCITY * t


class CloudSource:
    """Publishes the people's cloud on ``topic`` at RATE Hz; ``extra`` clouds (bad ones) go out
    before each; with ``camera_info`` (a topic), the camera's CameraInfo with each."""

    def __init__(self, topic, camera_info=None, fixed=None):
        self.rng = np.random.default_rng(0)
        self.extra = None
        self.fixed = fixed         # (n, 2) standing people instead of the walkers; empty: nobody
        self.pub = rospy.Publisher(topic, PointCloud2, queue_size=10)
        self.info_pub = None if camera_info is None else rospy.Publisher(camera_info, CameraInfo, queue_size=2)
        self.infos = 0             # camera_info messages sent
        transform = TransformStamped()
        transform.header.stamp = rospy.Time.now()
        transform.header.frame_id, transform.child_frame_id = "map", FRAME
        (transform.transform.translation.x, transform.transform.translation.y,
         transform.transform.translation.z) = T_MAP_OPTICAL[:3, 3]
        q = Rotation.from_matrix(T_MAP_OPTICAL[:3, :3]).as_quat()
        (transform.transform.rotation.x, transform.transform.rotation.y, transform.transform.rotation.z,
         transform.transform.rotation.w) = q
        self.tf = tf2_ros.StaticTransformBroadcaster()
        self.tf.sendTransform(transform)
        wait_for(lambda: self.pub.get_num_connections() > 0, 10.0, f"the tracker's subscription to {topic}")
        self.start = rospy.get_time()
        self.timer = rospy.Timer(rospy.Duration(1.0 / RATE), self.publish)

    def publish(self, _event):
        now = rospy.Time.now()
        header = Header(stamp=now, frame_id=FRAME)
        if self.extra is not None:
            self.pub.publish(self.extra(header))
        if self.info_pub is not None:
            info = CameraInfo(header=Header(stamp=now, frame_id=FRAME), width=CAMERA.width, height=CAMERA.height)
            info.P = CAMERA.P().ravel().tolist()
            self.info_pub.publish(info)
            self.infos += 1
        if self.fixed is None:
            ground = truth(now.to_sec() - self.start) + self.rng.normal(0.0, 0.05, (3, 2))
            ground = np.vstack([ground, ground[2] + [0.15, 0.0]])       # the standing person seen twice
        else:
            ground = self.fixed + self.rng.normal(0.0, 0.05, self.fixed.shape)
        world = np.column_stack([ground, np.full(len(ground), HEIGHT), np.ones(len(ground))])
        optical = (np.linalg.inv(T_MAP_OPTICAL) @ world.T).T[:, :3]
        points = np.vstack([optical, [np.nan, np.nan, np.nan]])
        cloud = np.column_stack([points, np.full(len(points), 0.8)])
        self.pub.publish(conversions.array_to_cloud(cloud, ("x", "y", "z", "confidence"), header))


class TestPeopleTracker(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_people_tracker")
        cls.tracks, cls.markers, cls.logs = [], [], []
        rospy.Subscriber("/people_tracker/tracks", Tracks, cls.tracks.append)
        rospy.Subscriber("/people_tracker/markers", MarkerArray, cls.markers.append)
        rospy.Subscriber("/rosout", Log, lambda m: cls.logs.append(m.msg) if m.name == "/people_tracker" else None)
        cls.source = CloudSource("/PointCloud")

    def check_tracks(self, msg):
        """Every track within 0.3 m and 0.3 m/s of one of the people; returns {person: id}."""
        self.assertEqual(msg.header.frame_id, "map")
        t = msg.header.stamp.to_sec() - self.source.start
        people = {}
        for track in msg.tracks:
            error = np.hypot(*(truth(t) - [track.position.x, track.position.y]).T)
            person = int(np.argmin(error))
            self.assertLess(error[person], 0.3, f"track {track.id} is {error[person]:.2f} m from everyone")
            speed_error = np.hypot(*(VELOCITY[person] - [track.velocity.x, track.velocity.y]))
            self.assertLess(speed_error, 0.3, f"track {track.id}: velocity error {speed_error:.2f} m/s")
            self.assertEqual(len(track.covariance), 16)
            self.assertNotIn(person, people, "two tracks on one person")
            people[person] = track.id
        return people

    def on_the_people(self, msg):
        """Whether check_tracks passes on ``msg`` with a track on each of the three people."""
        try:
            return len(self.check_tracks(msg)) == 3
        except AssertionError:
            return False

    def three_settled_tracks(self):
        """Waits for three confirmed tracks on the people, their velocities settled."""
        wait_for(lambda: self.tracks and len(self.tracks[-1].tracks) == 3, 30.0, "three confirmed tracks")
        wait_for(lambda: self.on_the_people(self.tracks[-1]), 5.0, "the tracks' velocities settled")

    def test_three_people_tracked_with_stable_ids_and_velocities(self):
        self.three_settled_tracks()
        first = self.check_tracks(self.tracks[-1])
        count = len(self.tracks)
        rospy.sleep(3.0)     # the span over which the ids and velocities must hold
        for msg in self.tracks[count:]:
            self.assertEqual(self.check_tracks(msg), first)

    def test_markers_draw_velocity_arrows(self):
        self.three_settled_tracks()
        count = len(self.markers)
        wait_for(lambda: len(self.markers) > count, 2.0, "markers of the three tracks")
        msg = self.markers[-1]
        self.assertEqual(msg.markers[0].action, Marker.DELETEALL)
        arrows = [m for m in msg.markers if m.ns == "velocity"]
        self.assertEqual(len(arrows), 3)
        for arrow in arrows:
            self.assertEqual(arrow.header.frame_id, "map")
            self.assertEqual(arrow.type, Marker.ARROW)
            self.assertEqual(len(arrow.points), 2)

    def test_malformed_and_unknown_frame_clouds_are_dropped(self):
        self.three_settled_tracks()
        before = self.check_tracks(self.tracks[-1])
        self.source.extra = lambda header: conversions.array_to_cloud(np.zeros((2, 2)), ("x", "y"), header)
        wait_for(lambda: any("dropped cloud" in m and "no field z" in m for m in self.logs), 5.0, "the log line")
        self.source.extra = lambda header: conversions.array_to_cloud(
            np.zeros((1, 3)), ("x", "y", "z"), Header(stamp=header.stamp, frame_id="nowhere"))
        wait_for(lambda: any("dropped cloud" in m and "'nowhere'" in m for m in self.logs), 5.0, "the log line")
        self.source.extra = None
        count = len(self.tracks)
        wait_for(lambda: len(self.tracks) > count + 5, 1.0, "6 tracks messages within 1 s (still tracking)")
        self.assertEqual(self.check_tracks(self.tracks[-1]), before)

    def test_bad_parameter_stops_the_node_naming_it(self):
        result = subprocess.run(["rosrun", "safety_pipeline", "people_tracker", "__name:=bad_tracker", "_min_hits:=0"],
                                capture_output=True, text=True, timeout=30)
        self.assertEqual(result.returncode, 2, result.stdout + result.stderr)
        self.assertIn("parameter ~min_hits = 0 is out of range", result.stdout + result.stderr)

    def test_border_band_and_coasting_out_of_view(self):
        outer = across_border(0.0, VIEW_MARGIN, HEIGHT, HEIGHT)      # in the image, in the untracked band
        coasting = across_border(VIEW_MARGIN, 2 * VIEW_MARGIN, HEIGHT, 0.0)   # tracked, then out of view
        centre = T_MAP_OPTICAL[:2, 3]
        tracks = []
        rospy.Subscriber("/border_tracker/tracks", Tracks, tracks.append)
        source = CloudSource("/border/PointCloud", "/border/camera_info", fixed=np.zeros((0, 2)))
        self.addCleanup(source.timer.shutdown)
        # The people appear once the node has the camera's view (on a loaded host the subscription
        # can come up after the tracks were born, and the border person's track would not coast).
        wait_for(lambda: source.info_pub.get_num_connections() > 0, 10.0, "the tracker's camera_info subscription")
        sent = source.infos
        wait_for(lambda: source.infos > sent + 1, 2.0, "camera_info sent to the tracker")
        source.fixed = np.array([outer, coasting, centre])
        near = lambda msg, p: [t.id for t in msg.tracks if np.hypot(t.position.x - p[0], t.position.y - p[1]) < 0.5]
        wait_for(lambda: tracks and near(tracks[-1], coasting) and near(tracks[-1], centre), 10.0,
                 "tracks of the people in view")
        # A new track's velocity takes a few seconds to settle (it may carry the coasting one away).
        at_rest = lambda p: [t for t in tracks[-1].tracks if np.hypot(t.position.x - p[0], t.position.y - p[1]) < 0.5
                             and np.hypot(t.velocity.x, t.velocity.y) < 0.1]
        wait_for(lambda: at_rest(coasting) and at_rest(centre), 10.0, "the tracks in view at rest (below 0.1 m/s)")
        wait_for(lambda: near(tracks[-1], outer), 5.0, "a track of the person in the border band")
        border_track = [t for t in tracks[-1].tracks if np.hypot(t.position.x - outer[0], t.position.y - outer[1]) < 0.5]
        self.assertEqual(len(border_track), 1, "the person in the border band is not tracked")
        self.assertLess(np.hypot(border_track[0].velocity.x, border_track[0].velocity.y), 0.5)   # path_min_speed
        coasting_id = near(tracks[-1], coasting)
        source.fixed = np.zeros((0, 2))                       # nobody detected any more
        end = rospy.get_time() + MAX_AGE + 1.5
        wait_for(lambda: near(tracks[-1], centre) == [], MAX_AGE + 1.5, "the unseen person in view forgotten")
        assert_nothing_within(end - rospy.get_time(), lambda: near(tracks[-1], coasting) != coasting_id,
                              "the coasting track lost")
        last = tracks[-1]
        self.assertEqual(near(last, centre), [], "the unseen person in view is still tracked")
        self.assertEqual(near(last, coasting), coasting_id, "the person at the border did not coast")


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "people_tracker", TestPeopleTracker)
