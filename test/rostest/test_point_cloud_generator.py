#!/usr/bin/env python3
"""Drives the real point_cloud_generator: on sim_world's renders (camera 10 m over the small crowd)
its cloud lies within 0.5 m of the ground-truth people (>= 85 % of the points, median <= 0.3 m)
and >= 85 % of the people in view get a point; a second instance on /input/stereo
gets hand-made pairs: bad encodings, size mismatches, a camera_info without a usable P, a right
P[0,3] of 0 (Gazebo without hackBaseline), stamps far from now, empty images, a pair that makes the
matcher fail and skewed stamps are dropped with their reason (read from /rosout) while the next good
pair gives the same cloud as before; bgra8/rgba8 images and a positive right P[0,3] give the cloud
of bgr8 and the usual sign; a third instance in the camera body convention gives, through tf, the
same points as the optical one (triangulated and on the ground plane); the authors' parameters load
with one warning each; bad start-up parameters (missing weights, a file that fits no backend, a
~backend that does not fit ~weights, out-of-range values) stop the node naming them."""
import itertools
import queue
import signal
import subprocess
import time
import unittest

import numpy as np
import rosgraph
import rosnode
import rospkg
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import TransformStamped
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import CameraInfo, Image, PointCloud2
from std_msgs.msg import Header

from safety_pipeline import conversions
from safety_pipeline.core.geometry import transform
from safety_pipeline.msg import Detections, People, PointCloudGeneratorDebug
from safety_pipeline.sim.camera import StereoCamera
from safety_pipeline.tools.detector_data import SceneMaker

from rostest_helpers import assert_nothing_within, wait_for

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


class Feeder:
    """Hand-made stereo pairs into one instance (its image and camera_info topics), its clouds and
    its /rosout lines."""

    def __init__(self, prefix, left_image, right_image, cloud, logs, node, frame="stereo_cam_optical"):
        self.camera, self.frame, self.logs, self.node = StereoCamera(), frame, logs, node
        self.scene = SceneMaker(range(3100, 3101)).make(7_100_000_000, altitude=ALTITUDE)
        self.clouds = Collector(cloud, PointCloud2)
        self.info_pubs = [rospy.Publisher(f"{prefix}/{s}/camera_info", CameraInfo, queue_size=10)
                          for s in ("left", "right")]
        self.image_pubs = [rospy.Publisher(f"{prefix}/{s}/{topic}", Image, queue_size=10)
                           for s, topic in (("left", left_image), ("right", right_image))]
        wait_for(lambda: all(p.get_num_connections() for p in self.info_pubs + self.image_pubs), 30,
                 f"{node} to subscribe")
        self.last = rospy.Time(0)

    @staticmethod
    def standard(logs):
        return Feeder("/input/stereo", "image_raw", "image_raw", "/input/PointCloud", logs, "/pcg_input")

    def send(self, left, right, infos=None, skew=0.0, left_encoding="bgr8", right_encoding="bgr8", stamp=None):
        """Both camera_infos, then both images (stamped now, later than the last pair); the stamp."""
        wait_for(lambda: rospy.Time.now() > self.last + rospy.Duration(0.5), 10, "the clock")
        stamp = rospy.Time.now() if stamp is None else stamp
        self.last = max(self.last, rospy.Time.now())
        header = Header(stamp=stamp, frame_id=self.frame)
        right_header = Header(stamp=stamp + rospy.Duration(skew), frame_id=self.frame)
        infos = infos or [camera_info(self.camera, False, header), camera_info(self.camera, True, right_header)]
        for pub, info in zip(self.info_pubs, infos):
            pub.publish(info)
        time.sleep(0.3)
        for pub, array, encoding, h in ((self.image_pubs[0], left, left_encoding, header),
                                        (self.image_pubs[1], right, right_encoding, right_header)):
            msg = Image(header=h, height=array.shape[0], width=array.shape[1], encoding=encoding,
                        step=array.shape[1] * (array.shape[2] if array.ndim == 3 else 1),
                        data=np.ascontiguousarray(array).tobytes())
            pub.publish(msg)
        return stamp

    def expect_log(self, text, level=Log.ERROR):
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            try:
                log = self.logs.items.get(timeout=1.0)
            except queue.Empty:
                continue
            if log.name == self.node and text in log.msg:
                assert log.level == level, log.msg
                return log.msg
        raise AssertionError(f"no log line containing {text!r} from {self.node}")

    def expect_cloud(self, stamp):
        while True:
            cloud = self.clouds.next()
            if cloud.header.stamp == stamp:
                return cloud
            assert cloud.header.stamp < stamp, "a dropped pair produced a cloud"

    @staticmethod
    def points(cloud):
        return conversions.cloud_to_array(cloud, FIELDS)

    def reference(self):
        """The cloud of the scene's good pair (and the log drained): what every later good pair must give."""
        points = self.points(self.expect_cloud(self.send(self.scene.left, self.scene.right)))
        assert len(points) > 3, points
        self.logs.drain()
        return points

    def expect_same_cloud(self, reference):
        np.testing.assert_array_equal(self.points(self.expect_cloud(self.send(self.scene.left, self.scene.right))),
                                      reference)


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
        feed = Feeder.standard(self.logs)
        camera, scene = feed.camera, feed.scene
        reference = feed.reference()
        feed.send(scene.left, scene.right, left_encoding="16UC1")
        feed.expect_log("dropped image on /input/stereo/left/image_raw: image encoding '16UC1' is not supported")
        small = np.ascontiguousarray(scene.right[::2, ::2])
        header = Header(frame_id="stereo_cam_optical")
        small_info = camera_info(StereoCamera(width=320, height=240), True, header)
        feed.send(scene.left, small, infos=[camera_info(camera, False, header), small_info])
        feed.expect_log("dropped stereo pair: left image is 640x480, right 320x240")
        feed.send(scene.left, small)
        feed.expect_log("dropped image on /input/stereo/right/image_raw: image is 320x240 but its camera_info "
                        "says 640x480")
        feed.send(scene.left, scene.right, infos=[camera_info(camera, False, header),
                                                  camera_info(camera, True, header, [0.0] * 12)])
        feed.expect_log("dropped stereo pair: camera_info without a usable P: right P is not a rectified projection")
        feed.send(scene.left, scene.right, skew=-0.5)
        feed.expect_log("stereo pair not matched", Log.WARN)
        feed.expect_same_cloud(reference)  # the node kept running: the next good pair comes through alike

    def test_zed_bgra8_and_rgba8_images_give_the_cloud_of_bgr8(self):
        feed = Feeder.standard(self.logs)
        reference = feed.reference()
        alpha = np.full(feed.scene.left.shape[:2] + (1,), 255, np.uint8)
        left = np.concatenate([feed.scene.left, alpha], axis=2)             # bgra8
        right = np.concatenate([feed.scene.right[..., ::-1], alpha], axis=2)  # rgba8
        stamp = feed.send(left, right, left_encoding="bgra8", right_encoding="rgba8")
        self.assertTrue(np.array_equal(feed.points(feed.expect_cloud(stamp)), reference))

    def test_right_P03_of_either_sign_and_gazebo_zero(self):
        feed = Feeder.standard(self.logs)
        reference = feed.reference()
        header = Header(frame_id="stereo_cam_optical")
        flipped = camera_info(feed.camera, True, header)
        flipped.P = list(flipped.P)
        flipped.P[3] = -flipped.P[3]  # +fx * baseline, as some RealSense drivers publish
        self.assertGreater(flipped.P[3], 0)
        stamp = feed.send(feed.scene.left, feed.scene.right, infos=[camera_info(feed.camera, False, header), flipped])
        np.testing.assert_allclose(feed.points(feed.expect_cloud(stamp)), reference, atol=1e-4)
        gazebo = camera_info(feed.camera, False, header)  # the right camera without hackBaseline: P[0,3] = 0
        feed.send(feed.scene.left, feed.scene.right, infos=[camera_info(feed.camera, False, header), gazebo])
        message = feed.expect_log("dropped stereo pair: camera_info without a usable P: right P[0,3] is 0.0")
        self.assertIn("<hackBaseline>", message)
        feed.expect_same_cloud(reference)  # no cloud from the Gazebo pair, and the next pair is right

    def test_stamps_far_from_now_are_dropped_before_tf(self):
        feed = Feeder.standard(self.logs)
        reference = feed.reference()
        feed.send(feed.scene.left, feed.scene.right, stamp=rospy.Time(4_000_000_000))  # >= 2^31 s: tf2 segfaulted
        message = feed.expect_log("stamp 4000000000.000 s is")
        self.assertIn("ahead of now", message)
        self.assertIn("~max_stamp_lead = 1.0 s", message)
        self.assertIn("/pcg_input", rosnode.get_node_names())
        feed.expect_same_cloud(reference)
        wait_for(lambda: rospy.Time.now().to_sec() > 20.0, 60, "20 s of sim time")
        feed.send(feed.scene.left, feed.scene.right, stamp=rospy.Time.now() - rospy.Duration(10.0))
        self.assertIn("~max_stamp_age = 5.0 s", feed.expect_log("behind now"))  # 5 s in this test
        feed.expect_same_cloud(reference)

    def test_empty_images_and_an_unexpected_failure_are_dropped_with_one_error(self):
        feed = Feeder.standard(self.logs)
        reference = feed.reference()
        empty = np.zeros((0, 0, 3), np.uint8)
        header = Header(frame_id="stereo_cam_optical")
        feed.send(empty, empty, infos=[CameraInfo(header=header), CameraInfo(header=header)])
        feed.expect_log("image is empty: width 0, height 0 (both must be > 0)")
        # a 5000 x 1 noise pair: the builtin decoding gives a NaN box, which the matcher cannot use
        line = StereoCamera(width=5000, height=1)
        noise = np.random.default_rng(0).integers(0, 256, (1, 5000, 3), dtype=np.uint8)
        feed.send(noise, noise, infos=[camera_info(line, False, header), camera_info(line, True, header)])
        line = feed.expect_log("dropped its input: unexpected IndexError")  # a NaN box's pixel index
        self.assertIn("(in mean_colours", line)
        self.assertIn("/pcg_input", rosnode.get_node_names())
        feed.expect_same_cloud(reference)

    def test_body_convention_cloud_and_ground_fallback_agree_with_optical_through_tf(self):
        optical = Feeder.standard(self.logs)
        body = Feeder("/body", "image_rect_color", "image_rect_color", "/body/PointCloud", self.logs, "/pcg_body",
                      frame="stereo_cam")  # the camera body frame (x along the view), as in the authors' bags
        blank = np.full_like(optical.scene.right, 128)  # nobody on the right: every left person falls back
        for left, right, fallback in ((optical.scene.left, optical.scene.right, False),
                                      (optical.scene.left, blank, True)):
            clouds = []
            for feed in (optical, body):
                cloud = feed.expect_cloud(feed.send(left, right))
                T = self._T_map_optical(cloud.header.frame_id, cloud.header.stamp)
                points = feed.points(cloud)
                clouds.append(points[:, :3] @ T[:3, :3].T + T[:3, 3])
                if feed is body:
                    self.assertEqual(cloud.header.frame_id, "stereo_cam")
                    self.assertTrue(np.all(points[:, 0] > 5.0), points)  # body x: along the view, 10 m down
            self.assertGreater(len(clouds[0]), 3)
            np.testing.assert_allclose(clouds[1], clouds[0], atol=1e-3)
            if fallback:  # on the ground plane (fallback_height above map z = 0) in both conventions
                np.testing.assert_allclose(clouds[1][:, 2], 0.85, atol=1e-3)

    def test_the_authors_parameters_load_with_one_warning_each(self):
        weights = f"{rospkg.RosPack().get_path('safety_pipeline')}/models/person_detector.pt"
        name = f"pcg_authors_{next(REFUSALS)}"
        authors = {"weights": weights, "confidence": 0.7, "max_detections": 10, "agnostic_nms": True,
                   "iou_thresh": 0.5, "half": False, "thickness": 2, "font_scale": 0.8, "img_size": 640, "device": 0,
                   "publish_image": True, "matching_distance_coefficient": 0.35,
                   "camera0_topic": "/zed/left/image_rect_color", "camera0_info_topic": "/zed/left/camera_info",
                   "camera1_topic": "/zed/right/image_rect_color", "camera1_info_topic": "/zed/right/camera_info",
                   "publish_image_topic0": "/detector/image", "detected_objects_topic0": "/detector/objects"}
        node = subprocess.Popen(["rosrun", "safety_pipeline", "point_cloud_generator", f"__name:={name}",
                                 *(f"_{k}:={v}" for k, v in authors.items())],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        master = rosgraph.Master(rospy.get_name())

        def subscribed():  # the node's last step of construction; the unknown-parameter check follows at once
            return any(topic == "/stereo/right/image_raw" and f"/{name}" in subscribers
                       for topic, subscribers in master.getSystemState()[1])
        try:
            wait_for(lambda: subscribed() or node.poll() is not None, 120, f"/{name} to subscribe")
            assert_nothing_within(1.0, lambda: node.poll() is not None, "the node stopping")
            self.assertIsNone(node.poll(), "the node stopped")
        finally:
            node.send_signal(signal.SIGINT)
            try:
                output = node.communicate(timeout=30)[0]
            except subprocess.TimeoutExpired:
                node.kill()
                output = node.communicate()[0]
        self.assertNotIn("FATAL", output)
        self.assertNotIn("is not a parameter of", output)
        self.assertIn("the builtin detector is trained on the simulator's synthetic renders only", output)
        self.assertIn("backend onnx", output)
        self.assertEqual(output.count("the builtin detector is trained"), 1, output)
        self.assertRegex(output, r"parameter ~device = 0 \(a GPU index\) is deprecated: read as ~device = "
                                 r"(cuda|cpu because torch sees no CUDA device)")
        self.assertIn("parameter ~max_detections = 10 is unsafe: it caps the people seen per image", output)
        for ignored in ("thickness", "font_scale", "agnostic_nms", "matching_distance_coefficient",
                        "publish_image_topic0", "detected_objects_topic0"):
            self.assertEqual(output.count(f"parameter ~{ignored} has no effect in this node"), 1, output)
        for param, arg in (("camera0_topic", "left_image:=/zed/left/image_rect_color"),
                           ("camera0_info_topic", "left_info:=/zed/left/camera_info"),
                           ("camera1_topic", "right_image:=/zed/right/image_rect_color"),
                           ("camera1_info_topic", "right_info:=/zed/right/camera_info")):
            self.assertIn(f"parameter ~{param} has no effect in this node (topics are set by remapping: "
                          f"launch arg {arg}", output)

    def _refused(self, *params):
        name = f"pcg_refused_{next(REFUSALS)}"  # a fresh name: private params stay on the server
        result = subprocess.run(["rosrun", "safety_pipeline", "point_cloud_generator", f"__name:={name}", *params],
                                capture_output=True, text=True, timeout=90)
        output = result.stdout + result.stderr
        self.assertEqual(result.returncode, 2, output)
        return output

    def test_missing_or_unfit_weights_and_bad_values_stop_the_node(self):
        output = self._refused("_weights:=/nonexistent/folder/person.pt")
        self.assertIn("weights file /nonexistent/folder/person.pt does not exist", output)
        package = rospkg.RosPack().get_path('safety_pipeline')
        output = self._refused(f"_weights:={package}/config/point_cloud_generator.yaml")  # not a checkpoint
        self.assertIn("point_cloud_generator.yaml: suffix .yaml fits no backend", output)
        weights = f"{package}/models/person_detector.pt"
        self.assertIn(f"parameter ~weights / ~backend: backend ultralytics does not fit weights {weights}",
                      self._refused("_backend:=ultralytics", f"_weights:={weights}"))
        self.assertIn("parameter ~weights / ~backend: backend onnx needs weights", self._refused("_backend:=onnx"))
        self.assertIn("parameter ~max_range = 0.5 is out of range: must be > ~min_range",
                      self._refused("_max_range:=0.5"))


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "test_point_cloud_generator", TestPointCloudGenerator)
