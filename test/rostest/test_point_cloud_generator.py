#!/usr/bin/env python3
"""Drives the real point_cloud_generator: on sim_world's renders (camera 10 m over the small crowd)
its cloud lies within 0.5 m of the ground-truth people (>= 85 % of the points, median <= 0.3 m)
and >= 85 % of the people in view get a point; a second instance on /input/stereo
gets hand-made pairs: bad encodings, size mismatches, a camera_info without a usable P and skewed
stamps are dropped with their reason while good pairs still come through; bad start-up
parameters (missing weights, missing ultralytics, out-of-range values) stop the node naming them."""
import itertools
import queue
import subprocess
import time
import unittest

import numpy as np
import rospkg
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import TransformStamped
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import CameraInfo, Image, PointCloud2
from std_msgs.msg import Header

from safety_pipeline import conversions
from safety_pipeline.msg import Detections, People, PointCloudGeneratorDebug
from safety_pipeline.sim.camera import StereoCamera, transform
from safety_pipeline.tools.detector_data import SceneMaker

ALTITUDE = 10.0
FIELDS = ("x", "y", "z", "confidence")
TOLERANCE = 0.5  # m, horizontal
REFUSALS = itertools.count()
MARGIN = 40  # px


class Collector:
    def __init__(self, topic, msg_type):
        self.items = queue.Queue()
        self.subscriber = rospy.Subscriber(topic, msg_type, self.items.put, queue_size=100)

    def next(self, timeout=30.0):
        return self.items.get(timeout=timeout)

    def drain(self):
        while not self.items.empty():
            self.items.get()


def camera_info(camera, right, header, P=None):
    info = CameraInfo(header=header, width=camera.width, height=camera.height, distortion_model="plumb_bob")
    info.D, info.K, info.R = [0.0] * 5, camera.K.ravel().tolist(), np.eye(3).ravel().tolist()
    info.P = list(camera.P(right).ravel()) if P is None else P
    return info


class TestPointCloudGenerator(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_point_cloud_generator")
        # No vehicle in this test: the pose sim_world renders from (default_pose) goes on tf by hand.
        cls.static_tf = tf2_ros.StaticTransformBroadcaster()
        pose = TransformStamped()
        pose.header.frame_id, pose.child_frame_id = "map", "base_link"
        pose.transform.translation.z, pose.transform.rotation.w = ALTITUDE, 1.0
        cls.static_tf.sendTransform(pose)
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)
        cls.logs = Collector("/rosout", Log)

    def _T_map_optical(self, frame, stamp):
        tf = self.tf_buffer.lookup_transform("map", frame, stamp, rospy.Duration(10.0))
        t, q = tf.transform.translation, tf.transform.rotation
        return transform((t.x, t.y, t.z), (q.x, q.y, q.z, q.w))

    def test_cloud_lies_on_the_ground_truth_people_in_view(self):
        clouds, people = Collector("/PointCloud", PointCloud2), Collector("/sim/people", People)
        info = rospy.wait_for_message("/stereo/left/camera_info", CameraInfo, timeout=60)
        K = np.array(info.K).reshape(3, 3)
        clouds.next(timeout=90)  # the first one after start-up
        history, errors, in_view, found, used = [], [], 0, 0, 0
        while used < 4:
            cloud = clouds.next()
            self.assertEqual([f.name for f in cloud.fields], list(FIELDS))
            self.assertEqual(cloud.header.frame_id, "stereo_cam_optical")
            data = conversions.cloud_to_array(cloud, FIELDS)
            T = self._T_map_optical(cloud.header.frame_id, cloud.header.stamp)
            while not history or history[-1].header.stamp < cloud.header.stamp:
                history.append(people.next())
            truth = min(history, key=lambda m: abs((m.header.stamp - cloud.header.stamp).to_sec()))
            if abs((truth.header.stamp - cloud.header.stamp).to_sec()) > 0.06:
                continue  # people of that moment not received (the subscription still connecting): walkers moved
            used += 1
            xy = np.array([[p.position.x, p.position.y] for p in truth.people])
            world = data[:, :3] @ T[:3, :3].T + T[:3, 3]
            self.assertTrue(np.all((data[:, 3] > 0) & (data[:, 3] <= 1)), data[:, 3])
            distance = np.linalg.norm(world[:, None, :2] - xy[None], axis=2)
            errors.extend(distance.min(axis=1).tolist())
            # people in view: their mid-height projects inside the image, MARGIN px from the border
            # (a person is ~30 px long at 10 m: the whole person is in both images)
            local = (np.column_stack([xy, np.full(len(xy), 0.85)]) - T[:3, 3]) @ T[:3, :3]
            uv = (local @ K.T)[:, :2] / local[:, 2:]
            visible = ((uv[:, 0] > MARGIN) & (uv[:, 0] < info.width - MARGIN) & (uv[:, 1] > MARGIN)
                       & (uv[:, 1] < info.height - MARGIN))
            in_view += int(visible.sum())
            if len(world):
                found += int((distance[:, visible].min(axis=0, initial=np.inf) <= TOLERANCE).sum())
        self.assertGreater(in_view, 20)
        self.assertGreaterEqual(found, 0.85 * in_view, f"{found} of {in_view} people in view have a point")
        errors = np.array(errors)  # per point: the horizontal distance to the nearest person
        # >= 85 %: the misses are mostly ground-fallback points of poorly localised boxes (MODEL_CARD)
        self.assertGreaterEqual(np.mean(errors <= TOLERANCE), 0.85, f"point errors {np.round(errors, 2)}")
        self.assertLessEqual(np.median(errors), 0.3, f"point errors {np.round(errors, 2)}")

    def test_detections_debug_and_annotated_image(self):
        detections = Collector("/point_cloud_generator/detections/left", Detections)
        right = Collector("/point_cloud_generator/detections/right", Detections)
        debug = Collector("/point_cloud_generator/debug", PointCloudGeneratorDebug)
        images = Collector("/point_cloud_generator/image", Image)
        clouds = Collector("/PointCloud", PointCloud2)
        image = images.next(timeout=90)
        self.assertEqual((image.width, image.height, image.encoding), (640, 480, "bgr8"))
        left_msg, right_msg = detections.next(), right.next()
        self.assertGreater(len(left_msg.detections), 5)
        self.assertEqual(left_msg.header.stamp, right_msg.header.stamp)
        self.assertTrue(all(d.class_name == "person" and 0 < d.confidence <= 1 and d.x_min < d.x_max
                            for d in left_msg.detections))
        clouds.drain()
        report = debug.next()
        while True:
            cloud = clouds.next()
            if cloud.header.stamp >= report.header.stamp:
                break
        if cloud.header.stamp == report.header.stamp:
            self.assertEqual(report.points, cloud.width)
        self.assertGreater(report.detect_ms, 0.0)
        self.assertGreaterEqual(report.total_ms, report.detect_ms + report.match_ms + report.triangulate_ms - 1e-3)
        self.assertEqual(report.points, report.matched + report.ground_fallback)
        self.assertGreater(report.matched, 0)

    def test_bad_input_is_dropped_with_its_reason_and_good_pairs_still_work(self):
        camera = StereoCamera()
        scene = SceneMaker(range(3100, 3101)).make(7_100_000_000, altitude=ALTITUDE)
        self.assertGreater(int((~scene.ignore).sum()), 3)
        cloud_sub = Collector("/input/PointCloud", PointCloud2)
        info_pubs = [rospy.Publisher(f"/input/stereo/{s}/camera_info", CameraInfo, queue_size=10) for s in ("left", "right")]
        image_pubs = [rospy.Publisher(f"/input/stereo/{s}/image_raw", Image, queue_size=10) for s in ("left", "right")]
        deadline = time.monotonic() + 30
        while any(p.get_num_connections() == 0 for p in info_pubs + image_pubs) and time.monotonic() < deadline:
            time.sleep(0.1)
        base = [rospy.Time.now() + rospy.Duration(10.0)]

        def send(left, right, infos=None, skew=0.0, left_encoding="bgr8"):
            base[0] += rospy.Duration(1.0)
            header = Header(stamp=base[0], frame_id="stereo_cam_optical")
            right_header = Header(stamp=base[0] + rospy.Duration(skew), frame_id="stereo_cam_optical")
            infos = infos or [camera_info(camera, False, header), camera_info(camera, True, right_header)]
            for pub, info in zip(info_pubs, infos):
                pub.publish(info)
            time.sleep(0.3)
            left_msg = conversions.array_to_image(left, "bgr8", header)
            left_msg.encoding = left_encoding
            image_pubs[0].publish(left_msg)
            image_pubs[1].publish(conversions.array_to_image(right, "bgr8", right_header))
            return base[0]

        def expect_log(text, level=Log.ERROR):
            deadline = time.monotonic() + 20
            while time.monotonic() < deadline:
                try:
                    log = self.logs.items.get(timeout=1.0)
                except queue.Empty:
                    continue
                if log.name == "/pcg_input" and text in log.msg:
                    self.assertEqual(log.level, level, log.msg)
                    return log.msg
            self.fail(f"no log line containing {text!r} from /pcg_input")

        def expect_cloud(stamp):
            while True:
                cloud = cloud_sub.next()
                if cloud.header.stamp == stamp:
                    return cloud
                self.assertLess(cloud.header.stamp, stamp, "a dropped pair produced a cloud")

        good = send(scene.left, scene.right)
        self.assertGreater(expect_cloud(good).width, 3)
        self.logs.drain()
        send(scene.left, scene.right, left_encoding="16UC1")
        expect_log("dropped image on /input/stereo/left/image_raw: image encoding '16UC1' is not supported")
        small = np.ascontiguousarray(scene.right[::2, ::2])
        header = Header(frame_id="stereo_cam_optical")
        small_info = camera_info(StereoCamera(width=320, height=240), True, header)
        send(scene.left, small, infos=[camera_info(camera, False, header), small_info])
        expect_log("dropped stereo pair: left image is 640x480, right 320x240")
        send(scene.left, small)
        expect_log("dropped image on /input/stereo/right/image_raw: image is 320x240 but its camera_info says 640x480")
        send(scene.left, scene.right, infos=[camera_info(camera, False, header), camera_info(camera, True, header, [0.0] * 12)])
        expect_log("dropped stereo pair: camera_info without a usable P: right P is not a rectified projection")
        send(scene.left, scene.right, skew=0.5)
        expect_log("stereo pair not matched", Log.WARN)
        good = send(scene.left, scene.right)  # the node kept running: the next good pair comes through
        self.assertGreater(expect_cloud(good).width, 3)

    def _refused(self, *params):
        name = f"pcg_refused_{next(REFUSALS)}"  # a fresh name: private params stay on the server
        result = subprocess.run(["rosrun", "safety_pipeline", "point_cloud_generator", f"__name:={name}", *params],
                                capture_output=True, text=True, timeout=90)
        output = result.stdout + result.stderr
        self.assertEqual(result.returncode, 2, output)
        return output

    def test_missing_weights_missing_ultralytics_and_bad_values_stop_the_node(self):
        output = self._refused("_weights:=/nonexistent/folder/person.pt")
        self.assertIn("weights file /nonexistent/folder/person.pt does not exist", output)
        weights = f"{rospkg.RosPack().get_path('safety_pipeline')}/models/person_detector.pt"
        self.assertIn("pip install ultralytics", self._refused("_backend:=ultralytics", f"_weights:={weights}"))
        self.assertIn("parameter ~max_range = 0.5 is out of range: must be > ~min_range",
                      self._refused("_max_range:=0.5"))


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "test_point_cloud_generator", TestPointCloudGenerator)
