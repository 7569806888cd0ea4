#!/usr/bin/env python3
"""Drives the real sim_world node: images and camera_info that agree, the camera frames on tf,
ground-truth people at >= 10 Hz of sim time that move with it, /clock, the vehicle pose input,
bad poses ignored with a log line, a malformed world or parameter stopping the node naming it."""
import queue
import subprocess
import tempfile
import time
import unittest
from pathlib import Path

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PoseStamped
from rosgraph_msgs.msg import Clock, Log
from sensor_msgs.msg import CameraInfo, Image

from safety_pipeline import conversions
from safety_pipeline.msg import People


class Collector:
    def __init__(self, topic, msg_type):
        self.items = queue.Queue()
        self.subscriber = rospy.Subscriber(topic, msg_type, self.items.put, queue_size=100)

    def next(self, timeout=20.0):
        return self.items.get(timeout=timeout)

    def drain(self):
        while not self.items.empty():
            self.items.get()


class TestSimWorld(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_sim_world")

    def test_clock_and_people_run_on_sim_time(self):
        clock, people = Collector("/clock", Clock), Collector("/sim/people", People)
        first = people.next()
        clock.drain()
        start = time.monotonic()
        ticks = [clock.next().clock.to_sec() for _ in range(41)]
        wall = time.monotonic() - start
        steps = np.diff(ticks) / 0.05  # physics_rate 20 Hz: ticks 0.05 s apart (a tick may be lost on the way)
        self.assertTrue(np.allclose(steps, np.round(steps)) and np.all(steps > 0.5) and np.isclose(np.median(steps), 1.0), ticks)
        self.assertLess((ticks[-1] - ticks[0]) / wall, 2.0 * 1.1)  # paced: never faster than real_time_factor
        self.assertGreater((ticks[-1] - ticks[0]) / wall, 2.0 * 0.25)
        messages = [first] + [people.next() for _ in range(20)]
        stamps = np.array([m.header.stamp.to_sec() for m in messages])
        self.assertLessEqual(np.max(np.diff(stamps)), 0.1 + 1e-6)  # >= 10 Hz of sim time
        self.assertEqual(messages[0].header.frame_id, "map")
        self.assertEqual(len(first.people), 12)
        positions = [np.array([[p.position.x, p.position.y] for p in m.people]) for m in messages]
        walking = np.array([p.name.startswith(("walker", "pair")) for p in first.people])
        path = sum(np.linalg.norm(b - a, axis=1) for a, b in zip(positions, positions[1:]))
        elapsed = stamps[-1] - stamps[0]
        self.assertTrue(np.all(path[~walking] == 0.0))
        # Walkers walk at about their speed per second of sim time; one may be slowed by the crowd
        # for a moment (the window starts at whatever sim time the test arrives), so the mean decides.
        self.assertTrue(np.all(path[walking] > 0.0), path)
        self.assertGreater(np.mean(path[walking]), 0.3 * 0.9 * elapsed, path)
        self.assertTrue(np.all(path[walking] <= 1.3 * 1.1 * elapsed + 1e-6), path)
        speeds = np.array([np.hypot(p.velocity.x, p.velocity.y) for p in messages[-1].people])
        self.assertTrue(np.mean(speeds[walking]) > 0.3 and np.all(speeds[~walking] == 0.0), speeds)

    def test_images_and_camera_info_agree(self):
        left, right = Collector("/stereo/left/image_raw", Image), Collector("/stereo/right/image_raw", Image)
        infos = [Collector(f"/stereo/{side}/camera_info", CameraInfo) for side in ("left", "right")]
        image = left.next()
        array = conversions.image_to_array(image)
        self.assertEqual((image.encoding, array.shape), ("bgr8", (480, 640, 3)))
        self.assertGreater(array.std(), 10.0)
        right_image = right.next()
        self.assertEqual((right_image.width, right_image.height, right_image.encoding), (640, 480, "bgr8"))
        left_info, right_info = (c.next() for c in infos)
        for info in (left_info, right_info):
            self.assertEqual((info.width, info.height), (640, 480))
            self.assertEqual(info.header.frame_id, image.header.frame_id)
            np.testing.assert_allclose(np.reshape(info.P, (3, 4))[:, :3], np.reshape(info.K, (3, 3)))
            np.testing.assert_allclose(np.reshape(info.R, (3, 3)), np.eye(3))
        fx = left_info.K[0]
        self.assertAlmostEqual(fx, 320.0 / np.tan(0.825), places=6)
        self.assertEqual(left_info.P[3], 0.0)
        self.assertAlmostEqual(right_info.P[3], -fx * 0.12, places=9)  # the launch's baseline
        later = [left.next().header.stamp.to_sec() for _ in range(4)]
        self.assertTrue(np.allclose(np.diff(later), 0.1), later)  # camera_rate 10 Hz of sim time

    def test_camera_frames_on_tf(self):
        buffer = tf2_ros.Buffer()
        tf2_ros.TransformListener(buffer)
        t = buffer.lookup_transform("base_link", "stereo_cam_optical", rospy.Time(0), rospy.Duration(20.0))
        q = t.transform.rotation
        x, y, z, w = q.x, q.y, q.z, q.w
        optical_z = np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
        np.testing.assert_allclose(optical_z, [0.0, 0.0, -1.0], atol=1e-6)  # looks down
        translation = t.transform.translation
        np.testing.assert_allclose([translation.x, translation.y, translation.z], [0.01, 0.025, -0.035], atol=1e-9)
        buffer.lookup_transform("stereo_cam", "stereo_cam_optical", rospy.Time(0), rospy.Duration(5.0))

    def test_vehicle_pose_moves_the_camera_and_bad_poses_are_ignored(self):
        left, logs = Collector("/stereo/left/image_raw", Image), Collector("/rosout", Log)
        publisher = rospy.Publisher("/mavros/local_position/pose", PoseStamped, queue_size=10)
        default = conversions.image_to_array(left.next())
        pose = PoseStamped()
        pose.header.frame_id = "map"
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = 40.0, 10.0, 20.0
        pose.pose.orientation.w = 1.0
        moved, pose_stamps = None, set()
        deadline = rospy.get_time() + 20.0
        while moved is None and rospy.get_time() < deadline:
            # Off the sim clock's 0.05 s grid, so an image stamped with the sim time cannot match.
            pose.header.stamp = rospy.Time.now() - rospy.Duration(0.025)
            pose_stamps.add(pose.header.stamp)
            publisher.publish(pose)
            image = left.next()
            candidate = conversions.image_to_array(image)
            if np.abs(candidate.astype(int) - default).mean() > 10.0:
                moved = candidate
        self.assertIsNotNone(moved, "the image did not follow the vehicle pose")
        self.assertIn(image.header.stamp, pose_stamps, "the image is not stamped with the pose it shows")
        bad = PoseStamped()
        bad.header.frame_id = "odom"
        bad.pose.orientation.w = 1.0
        found = False
        deadline = rospy.get_time() + 20.0
        while not found and rospy.get_time() < deadline:
            publisher.publish(bad)
            rospy.sleep(0.2)
            while not logs.items.empty():
                found |= "ignored vehicle pose" in logs.items.get().msg
        self.assertTrue(found, "no log line for the pose in the wrong frame")
        left.drain()
        left.next()
        after = conversions.image_to_array(left.next())  # rendered after the bad pose: still the good one
        self.assertLess(np.abs(after.astype(int) - moved).mean(), 10.0)

    def test_vehicle_pose_of_a_repeated_stamp_is_not_rendered(self):
        # tf2 keeps the first transform of a stamp: an image rendered from a second pose of that
        # stamp would show a camera other than the one tf gives at the image's stamp.
        left = Collector("/stereo/left/image_raw", Image)
        publisher = rospy.Publisher("/mavros/local_position/pose", PoseStamped, queue_size=10)

        def pose_at(x, stamp):
            pose = PoseStamped()
            pose.header.frame_id, pose.header.stamp = "map", stamp
            pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = x, 10.0, 20.0
            pose.pose.orientation.w = 1.0
            return pose

        def image_stamped(stamp):
            deadline = rospy.get_time() + 20.0
            while rospy.get_time() < deadline:
                image = left.next()
                if image.header.stamp == stamp:
                    return conversions.image_to_array(image)
            self.fail(f"no image stamped {stamp.to_sec():.3f}")

        stamp = rospy.Time.now() - rospy.Duration(0.025)
        publisher.publish(pose_at(40.0, stamp))
        first = image_stamped(stamp)
        publisher.publish(pose_at(-40.0, stamp))
        rospy.sleep(0.5)
        left.drain()
        for _ in range(3):
            self.assertLess(np.abs(image_stamped(stamp).astype(int) - first).mean(), 1.0,
                            "a second pose of the same stamp was rendered")
        later = rospy.Time.now() - rospy.Duration(0.025)
        publisher.publish(pose_at(-40.0, later))
        self.assertGreater(np.abs(image_stamped(later).astype(int) - first).mean(), 10.0,
                           "a pose of a new stamp was not rendered")

    def test_malformed_world_stops_the_node_naming_file_and_element(self):
        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / "bad.yaml"
            path.write_text("walkers:\n  - {position: [1, 2], waypoints: [[1, 1], [2]]}\n")
            result = subprocess.run(["rosrun", "safety_pipeline", "sim_world", "__name:=bad_world",
                                     f"_world:={path}"], capture_output=True, text=True, timeout=60)
        output = result.stdout + result.stderr
        self.assertEqual(result.returncode, 2, output)
        self.assertIn(f"parameter ~world: {path}: walkers[0].waypoints[1]: expected [x, y], got [2]", output)

    def test_bad_parameter_stops_the_node_naming_it(self):
        world = rospy.get_param("/sim_world/world")
        result = subprocess.run(["rosrun", "safety_pipeline", "sim_world", "__name:=bad_camera", f"_world:={world}",
                                 "_baseline:=-0.1"], capture_output=True, text=True, timeout=60)
        output = result.stdout + result.stderr
        self.assertEqual(result.returncode, 2, output)
        self.assertIn("parameter ~baseline = -0.1 is out of range: must be in (0, 2] m", output)

    def test_bad_camera_value_in_the_scenario_is_named_as_such(self):
        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / "camera.yaml"
            path.write_text("camera: {hfov: 3.5}\npeople: [{position: [0, 0]}]\n")
            result = subprocess.run(["rosrun", "safety_pipeline", "sim_world", "__name:=bad_scenario_camera",
                                     f"_world:={path}"], capture_output=True, text=True, timeout=60)
        output = result.stdout + result.stderr
        self.assertEqual(result.returncode, 2, output)
        self.assertIn("parameter ~hfov = 3.5 is out of range: must be in [0.1, 2.8] rad (camera.hfov of the scenario)",
                      output)


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "test_sim_world", TestSimWorld)
