"""point_cloud_generator: people detected in both stereo images, matched and triangulated
(docs/nodes/point_cloud_generator.md).

Each image is paired with the other side's image of the closest stamp within ``~max_stereo_skew``
(images further apart are never matched: a warning says so); each must agree with the latest
camera_info of its side. Both images go through the detector as one batch, the
detections are matched (core ``StereoMatcher``) and triangulated into ``PointCloud`` (x, y, z,
confidence; the images' frame and stamp: the left optical frame, or with ``~camera_convention``
body the camera body frame of the images' frame_id). With ``~ground_fallback`` detections seen
in one image only, or with an implausible disparity, are placed on a horizontal plane of
``~ground_frame`` through tf. Images stamped too far from now are dropped before any tf lookup,
and every callback drops what it cannot handle with one throttled error: the node keeps running.
"""
import collections
import threading
import time

import cv2
import numpy as np
import rospkg
import rospy
import tf2_ros
from sensor_msgs.msg import CameraInfo, Image, PointCloud2

from safety_pipeline import conversions
from safety_pipeline.core.detection import BACKENDS, RUNTIMES, DetectorError, choose_backend, make_detector
from safety_pipeline.core.geometry import transform
from safety_pipeline.core.stamps import stamp_problem
from safety_pipeline.core.stereo import CONVENTIONS, GeometryError, StereoGeometry, StereoMatcher, frame_from_optical
from safety_pipeline.msg import Detection, Detections, PointCloudGeneratorDebug
from safety_pipeline.nodes.callbacks import ThrottledLog, guarded
from safety_pipeline.nodes.params import Depends, Param, ParameterError, finite, ignore_params, read_params

FIELDS = ("x", "y", "z", "confidence")
LOG_PERIOD = 10.0  # s between repeats of one identical error line
CROWD_DETECTIONS = 100  # a ~max_detections below this can cap the people of a crowd in view
# The authors' topic parameters: topics are remapped here (launch arg, remapped name)
AUTHORS_TOPICS = {"camera0_topic": ("left_image", "stereo/left/image_raw"),
                  "camera0_info_topic": ("left_info", "stereo/left/camera_info"),
                  "camera1_topic": ("right_image", "stereo/right/image_raw"),
                  "camera1_info_topic": ("right_info", "stereo/right/camera_info")}
AUTHORS_IGNORED = {
    "thickness": "the annotated ~image draws 1 px boxes",
    "font_scale": "the annotated ~image writes its scores at one fixed size",
    "agnostic_nms": "NMS is per class; with ~classes [0] (people only) that is class-agnostic NMS",
    "matching_distance_coefficient": "stereo matching is the epipolar assignment tuned by ~row_tolerance, "
                                     "~size_weight and ~appearance_weight",
    "publish_image_topic0": "the annotated image is published on ~image: remap that name",
    "detected_objects_topic0": "the detections are published on ~detections/left and ~detections/right "
                               "(safety_pipeline/Detections): remap those names",
}


def _gpu_index(value):
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


POSITIVE = dict(valid=lambda v: v > 0, expectation="> 0")
PARAMS = (
    Param("backend", "", str, "empty: the backend of `~weights` (see *Detection backends*); or `builtin`, `onnx`, "
          "`ultralytics`, which must fit the file (a mismatch stops the node naming both parameters)",
          lambda v: v in ("",) + BACKENDS, "one of " + ", ".join(BACKENDS) + ", or empty (the backend of ~weights)"),
    Param("weights", "", str, "the weights file: `.onnx` (onnx), an ultralytics `.pt` (ultralytics) or a builtin "
          "checkpoint `.pt` (builtin); empty: `<package>/models/person_detector.pt`, for backend builtin or empty "
          "only (onnx and ultralytics need a file)"),
    Param("confidence", 0.3, float, "detection score threshold", lambda v: 0.0 < v < 1.0, "in (0, 1)"),
    Param("iou_thresh", 0.5, float, "NMS overlap", lambda v: 0.0 < v <= 1.0, "in (0, 1]"),
    Param("max_detections", 300, int, "boxes per image; below 100 a warning says it is unsafe: the people beyond "
          "that many boxes in a crowd get no point (the authors' 10 does that)", lambda v: v >= 1, ">= 1"),
    Param("img_size", 640, int, "network input: the longest image side (builtin; 640 keeps a 640x480 image as it "
          "is), the letterbox square of a dynamic-size ONNX export or of ultralytics (a static ONNX export uses its "
          "own size)", lambda v: 32 <= v <= 4096 and v % 32 == 0, "a multiple of 32 in [32, 4096]"),
    Param("device", "cpu", object, "`cpu` or `cuda` (builtin: torch; onnx: needs onnxruntime-gpu; ultralytics); a "
          "GPU index (an int, the authors' `device: 0`) is deprecated: read as `cuda` when torch sees a CUDA "
          "device, else as `cpu`, with one warning saying which", lambda v: v in ("cpu", "cuda") or _gpu_index(v),
          "cpu, cuda or a GPU index (int >= 0, read as cuda)"),
    Param("half", False, bool, "float16 inference: builtin and ultralytics on cuda, onnx with a float16 export"),
    Param("classes", [0], list, "class ids kept by the YOLOv8 backends (person is 0 in COCO and in the usual "
          "Okutama exports); `[]` keeps every class; the builtin model has one class",
          lambda v: all(isinstance(c, int) and c >= 0 for c in v), "a list of class ids >= 0 (empty: all classes)"),
    Param("threads", 2, int, "CPU threads of torch and of onnxruntime (backends builtin and onnx)", lambda v: v >= 0,
          ">= 0 (0: torch's default)"),
    Param("runtime", "auto", str, "builtin only, what runs its net: `auto` is `onnxruntime` on the cpu in float32 "
          "(the faster: 0.5-0.8x torch's time per stereo pair on 2 cores, models/MODEL_CARD.md), else `torch`; "
          "onnxruntime runs only where its outputs match torch's within 1e-4 on a start-up check, else torch runs "
          "and the start-up warning says why", lambda v: v in RUNTIMES, "one of " + ", ".join(RUNTIMES)),
    Param("max_stereo_skew", 0.02, float, "s: left/right stamps further apart are not matched", lambda v: v >= 0,
          ">= 0 s"),
    Param("min_range", 1.0, float, "m, nearest plausible depth along the optical axis", **POSITIVE),
    Param("max_range", 60.0, float, "m, farthest plausible depth", Depends(lambda v, p: v > p.min_range),
          "> ~min_range"),
    Param("ground_fallback", True, bool, "place unmatched and untriangulated detections on the ground plane "
          "through tf"),
    Param("fallback_height", 0.85, float, "m: height above the ground plane of a fallback point (a person's "
          "mid-height)", lambda v: 0.0 <= v <= 3.0, "in [0, 3] m"),
    Param("ground_frame", "map", str, "the frame whose z = `ground_z` plane is the ground", lambda v: v != "",
          "a non-empty frame name"),
    Param("ground_z", 0.0, float, "m, the ground's height in `ground_frame`: fallback points and the "
          "`point_heights` band are measured from it", finite(lambda v: abs(v) <= 1e4), "finite, |z| <= 10 km"),
    Param("point_heights", [-1.0, 3.0], list, "m above the ground plane (through tf): a triangulated point outside "
          "is implausible (people stand on the ground; a wrong disparity puts the point metres along its ray) and "
          "its detection goes to the ground fallback; no check without the transform",
          lambda v: len(v) == 2 and all(isinstance(h, (int, float)) for h in v) and v[0] < v[1],
          "[lowest, highest] m above the ground, lowest < highest"),
    Param("publish_image", False, bool, "publish the annotated image on `~image`"),
    Param("camera_convention", "optical", str, "`optical` (z forward, x right, y down) or `body` (x forward, y "
          "left, z up): the convention of the images' frame", lambda v: v in CONVENTIONS,
          "one of " + ", ".join(CONVENTIONS)),
    Param("max_stamp_lead", 1.0, float, "s: images stamped further ahead of now are dropped (before any tf lookup)",
          finite(lambda v: v >= 0), ">= 0 s"),
    Param("max_stamp_age", 30.0, float, "s: images stamped further behind now are dropped", finite(lambda v: v > 0),
          "> 0 s"),
    Param("row_tolerance", 5.0, float, "px: epipolar row tolerance of box centres (and the margin of the disparity "
          "range); two detections of one person differ by a few pixels", **POSITIVE),
    Param("size_weight", 1.0, float, "matching cost weight of the box size ratio", lambda v: v >= 0, ">= 0"),
    Param("appearance_weight", 1.0, float, "matching cost weight of the mean-colour difference", lambda v: v >= 0,
          ">= 0"),
    Param("refine_search", 6.0, float, "px: disparity correlation window around the box-centre disparity (clipped "
          "to the disparities of [`min_range`, `max_range`])", lambda v: 0 <= v <= 20, "in [0, 20] px"),
    Param("queue_size", 5, int, "images per side waiting for their partner", lambda v: v >= 1, ">= 1"),
)


class PointCloudGenerator:
    def __init__(self):
        p = read_params(PARAMS)
        backend, weights, confidence, iou_thresh = p.backend, p.weights, p.confidence, p.iou_thresh
        max_detections, img_size, device, half, classes = p.max_detections, p.img_size, p.device, p.half, p.classes
        if max_detections < CROWD_DETECTIONS:
            rospy.logwarn(f"parameter ~max_detections = {max_detections} is unsafe: it caps the people seen per "
                          f"image, and in a crowd of more the lower-scoring ones get no point (the landing "
                          f"site may hold people the map does not); keep 300 (the default)")
        if not isinstance(device, str):
            device = self._device_of_index(device)
        threads = p.threads
        self.max_skew = p.max_stereo_skew
        self.ground_fallback = p.ground_fallback
        self.ground_frame = p.ground_frame
        self.ground_z = p.ground_z
        self.publish_image = p.publish_image
        self.T_frame_optical = frame_from_optical(p.camera_convention)
        self.max_lead = p.max_stamp_lead
        self.max_age = p.max_stamp_age
        ignore_params(AUTHORS_IGNORED)
        ignore_params({name: f"topics are set by remapping: launch arg {arg}:="
                             f"{rospy.get_param('~' + name, '<topic>')} (remaps {topic})"
                       for name, (arg, topic) in AUTHORS_TOPICS.items()})
        self.matcher = StereoMatcher(
            row_tolerance=p.row_tolerance, min_range=p.min_range, max_range=p.max_range, size_weight=p.size_weight,
            appearance_weight=p.appearance_weight, refine_search=p.refine_search,
            fallback_height=p.fallback_height if self.ground_fallback else None,
            point_heights=tuple(float(h) for h in p.point_heights))
        queue_size = p.queue_size
        if threads:
            import torch
            torch.set_num_threads(threads)
        try:
            backend, weights = choose_backend(
                backend, weights, f"{rospkg.RosPack().get_path('safety_pipeline')}/models/person_detector.pt")
            self.detector = make_detector(backend, weights, confidence, iou_thresh, max_detections, img_size,
                                          device, half, classes or None, p.runtime)
        except DetectorError as error:
            raise ParameterError(f"parameter ~weights / ~backend: {error}") from None
        if self.detector.warning:
            rospy.logwarn(f"point_cloud_generator: {self.detector.warning}")
        self.names = self.detector.names or ["person"]
        self.info = {"left": None, "right": None}
        self.log = ThrottledLog("point_cloud_generator: ", LOG_PERIOD)

        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.cloud_pub = rospy.Publisher("PointCloud", PointCloud2, queue_size=2)
        self.detection_pubs = {side: rospy.Publisher(f"~detections/{side}", Detections, queue_size=2)
                               for side in ("left", "right")}
        self.image_pub = rospy.Publisher("~image", Image, queue_size=1) if self.publish_image else None
        self.debug_pub = rospy.Publisher("~debug", PointCloudGeneratorDebug, queue_size=5)
        self.info_subs = [rospy.Subscriber(f"stereo/{side}/camera_info", CameraInfo, self.on_info, side, queue_size=2)
                          for side in ("left", "right")]
        self.pending = {"left": collections.deque(maxlen=queue_size), "right": collections.deque(maxlen=queue_size)}
        self.pending_lock, self.work_lock = threading.Lock(), threading.Lock()
        # queue_size 1: after a pair, the newest image of each side comes next, not an older one
        self.image_subs = [rospy.Subscriber(f"stereo/{side}/image_raw", Image, self.on_image, side, queue_size=1,
                                            buff_size=1 << 24) for side in ("left", "right")]
        rospy.loginfo("point_cloud_generator: backend %s%s, weights %s, classes %s", backend,
                      f" (runtime {self.detector.runtime})" if backend == "builtin" else "", weights, self.names)

    @staticmethod
    def _device_of_index(index):
        """The authors' ``device`` (a GPU index) as cuda, or cpu when torch sees no CUDA device."""
        import torch
        device = "cuda" if torch.cuda.is_available() else "cpu"
        rospy.logwarn(f"parameter ~device = {index} (a GPU index) is deprecated: read as ~device = {device}"
                      f"{'' if device == 'cuda' else ' because torch sees no CUDA device'}; set ~device to cpu "
                      f"or cuda instead")
        return device

    def _reject(self, what, reason, key=None):
        """One error line per kind of reason (``key``, for a reason whose text changes with every message)
        and LOG_PERIOD."""
        self.log(f"dropped {what}: {reason}", key=key)

    @guarded()
    def on_info(self, msg, side):
        self.info[side] = msg

    def _image(self, msg, side):
        """BGR array of one image, or None (with one error line) when it cannot be used."""
        topic = self.image_subs[side == "right"].name
        try:
            array = conversions.image_to_array(msg, "bgr8")
        except conversions.ConversionError as error:
            self._reject(f"image on {topic}", str(error))
            return None
        info = self.info[side]
        if info is None:
            self._reject(f"image on {topic}", f"no camera_info received yet on {self.info_subs[side == 'right'].name}")
            return None
        if (info.width, info.height) != (msg.width, msg.height):
            self._reject(f"image on {topic}", f"image is {msg.width}x{msg.height} but its camera_info says "
                                              f"{info.width}x{info.height}")
            return None
        return array

    @guarded()
    def on_image(self, msg, side):
        """Pair each image with the other side's image of the closest stamp within ~max_stereo_skew."""
        # before any tf lookup: tf2 crashes on stamps >= 2^31 s
        _, problem = stamp_problem(rospy.get_time(), msg.header.stamp.to_sec(), self.max_lead, self.max_age)
        if problem:
            self._reject(f"image on {self.image_subs[side == 'right'].name}", problem)
            return
        other = "right" if side == "left" else "left"
        stamp = msg.header.stamp.to_sec()
        with self.pending_lock:
            waiting = self.pending[other]
            partner = None
            if waiting:
                skews = [abs(m.header.stamp.to_sec() - stamp) for m in waiting]
                k = int(np.argmin(skews))
                if skews[k] <= self.max_skew:
                    partner = waiting[k]
                    for _ in range(k + 1):
                        waiting.popleft()
                else:
                    rospy.logwarn_throttle(LOG_PERIOD, f"point_cloud_generator: stereo pair not matched: {side} "
                                                       f"image at {stamp:.3f} s, closest {other} image {skews[k]:.3f} s "
                                                       f"apart > ~max_stereo_skew {self.max_skew:.3f} s")
                    while waiting and waiting[0].header.stamp.to_sec() < stamp - self.max_skew:
                        waiting.popleft()  # older than this image: no later image can pair with them
            if partner is None:
                self.pending[side].append(msg)
                return
        with self.work_lock:
            self.on_pair(*((msg, partner) if side == "left" else (partner, msg)))

    def on_pair(self, left_msg, right_msg):
        start = time.perf_counter()
        left, right = self._image(left_msg, "left"), self._image(right_msg, "right")
        if left is None or right is None:
            return
        if left.shape != right.shape:
            self._reject("stereo pair", f"left image is {left.shape[1]}x{left.shape[0]}, right "
                                        f"{right.shape[1]}x{right.shape[0]}")
            return
        try:
            geometry = StereoGeometry.from_P(self.info["left"].P, self.info["right"].P)
        except GeometryError as error:
            self._reject("stereo pair", f"camera_info without a usable P: {error}")
            return
        header = left_msg.header
        t0 = time.perf_counter()
        boxes_left, boxes_right = self.detector.detect([left, right])
        t1 = time.perf_counter()
        pairs, lone_l, lone_r, disparities = self.matcher.match(geometry, left, right, boxes_left, boxes_right)
        t2 = time.perf_counter()
        T_ground_camera = self._ground_pose(header)
        result = self.matcher.points(geometry, boxes_left, boxes_right, pairs, lone_l, lone_r, disparities,
                                     T_ground_camera)
        t3 = time.perf_counter()
        points = np.column_stack([result.points @ self.T_frame_optical[:3, :3].T, result.confidence])
        self.cloud_pub.publish(conversions.array_to_cloud(points, FIELDS, header))
        for side, msg, boxes in (("left", left_msg, boxes_left), ("right", right_msg, boxes_right)):
            self.detection_pubs[side].publish(self._detections(msg.header, boxes))
        if self.image_pub is not None and self.image_pub.get_num_connections():
            self.image_pub.publish(conversions.array_to_image(self._annotate(left, boxes_left, result), "bgr8", header))
        self.debug_pub.publish(PointCloudGeneratorDebug(
            header=header, detect_ms=1000 * (t1 - t0), match_ms=1000 * (t2 - t1), triangulate_ms=1000 * (t3 - t2),
            total_ms=1000 * (time.perf_counter() - start), detections_left=len(boxes_left),
            detections_right=len(boxes_right), matched=result.matched, ground_fallback=result.fallback,
            points=len(result.points)))

    def _ground_pose(self, header):
        """4x4 left optical frame -> ~ground_frame shifted down to the ground (z = ~ground_z) at the images'
        stamp (through the images' frame), or None (a warning)."""
        try:
            tf = self.tf_buffer.lookup_transform(self.ground_frame, header.frame_id, header.stamp, rospy.Duration(0.05))
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException) as error:
            rospy.logwarn_throttle(LOG_PERIOD, f"point_cloud_generator: no ground fallback or height check: no transform "
                                               f"{self.ground_frame} -> {header.frame_id}: {error}")
            return None
        t, q = tf.transform.translation, tf.transform.rotation
        return transform((t.x, t.y, t.z - self.ground_z), (q.x, q.y, q.z, q.w)) @ self.T_frame_optical

    def _detections(self, header, boxes):
        msg = Detections(header=header)
        for (x0, y0, x1, y1), score, cls in zip(boxes.xyxy, boxes.scores, boxes.classes):
            name = self.names[cls] if cls < len(self.names) else str(cls)
            msg.detections.append(Detection(class_name=name, class_id=int(cls), confidence=float(score),
                                            x_min=float(x0), y_min=float(y0), x_max=float(x1), y_max=float(y1)))
        return msg

    @staticmethod
    def _annotate(image, boxes, result):
        """Left image with every box: green triangulated, orange ground fallback, red no point."""
        out = image.copy()
        triangulated = set(result.left_index[:result.matched].tolist())
        fallback = set(result.left_index[result.matched:].tolist())
        for i, ((x0, y0, x1, y1), score) in enumerate(zip(boxes.xyxy.astype(int), boxes.scores)):
            colour = (0, 200, 0) if i in triangulated else (0, 140, 255) if i in fallback else (0, 0, 255)
            cv2.rectangle(out, (x0, y0), (x1, y1), colour, 1)
            cv2.putText(out, f"{score:.2f}", (x0, max(y0 - 2, 8)), cv2.FONT_HERSHEY_SIMPLEX, 0.3, colour, 1)
        return out
