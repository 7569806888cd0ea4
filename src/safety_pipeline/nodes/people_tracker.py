"""people_tracker: tracks the people of the point cloud generator's ``PointCloud`` (docs/nodes/people_tracker.md).

Every cloud is transformed into ``~frame_id`` through tf2 at its stamp and handed to the core
``Tracker`` (core/tracking.py), with the view of the camera of ``camera_info`` at that stamp (a
track out of view coasts instead of dying); the confirmed tracks go out on ``~tracks`` and as
velocity arrows on ``~markers``. A cloud with an implausible stamp (before any tf lookup) or more
than ``~max_points`` points is refused with an error; no callback lets an exception out.
"""
import functools
import math

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import Point
from sensor_msgs.msg import CameraInfo, PointCloud2
from std_msgs.msg import Header
from visualization_msgs.msg import Marker, MarkerArray

from safety_pipeline import conversions
from safety_pipeline.core.geometry import in_image, transform
from safety_pipeline.core.stamps import stamp_problem
from safety_pipeline.core.stereo import CONVENTIONS, frame_from_optical
from safety_pipeline.core.tracking import Tracker, TrackerConfig
from safety_pipeline.msg import Tracks
from safety_pipeline.nodes.callbacks import ThrottledLog, guarded
from safety_pipeline.nodes.params import Param, ParameterError, finite, read_params

LOG_PERIOD = 5.0   # s between repeated log lines of one kind

POSITIVE = dict(valid=lambda v: v > 0, expectation="> 0")
PARAMS = (
    Param("min_hits", 4, int, "consecutive detections that confirm a track", lambda v: v >= 1, ">= 1"),
    Param("max_age", 3.0, float, "s without a detection before a track in view is deleted; long enough that a "
          "walker triangulated astray for 2 s under a 17° braking tilt keeps its track", **POSITIVE),
    Param("gate", 3.5, float, "Mahalanobis distance (sigmas) beyond which a detection cannot join a track",
          **POSITIVE),
    Param("merge_radius", 0.5, float, "m, detections (and tracks) closer than this are one person", **POSITIVE),
    Param("process_noise", 0.4, float, "m/s², std of the white acceleration of the constant-velocity model",
          **POSITIVE),
    Param("measurement_noise", 0.2, float, "m, std of a detection's position", **POSITIVE),
    Param("initial_velocity_std", 1.5, float, "m/s, velocity std of a new track", **POSITIVE),
    Param("max_position_std", 2.0, float, "m, cap of a track's position std (long gaps)", **POSITIVE),
    Param("max_velocity_std", 2.0, float, "m/s, cap of a track's velocity std", **POSITIVE),
    Param("max_coast", 15.0, float, "s an unseen confirmed track is kept while its predicted position is out of "
          "the camera's view (>= `max_age`); in view, `max_age` applies", **POSITIVE),
    Param("border_noise", 1.0, float, "m, std of a detection in the border band: a person cut by the border gets "
          "no walking speed", **POSITIVE),
    Param("frame_id", "map", str, "frame of the tracks (the clouds are transformed into it)", lambda v: len(v) > 0,
          "a non-empty frame name"),
    Param("camera_convention", "optical", str, "convention of the camera_info frame the view is computed from: "
          "`optical` (z forward, x right, y down) or `body` (a camera link, x forward, y left, z up), as the point "
          "cloud generator's", lambda v: v in CONVENTIONS, "one of " + ", ".join(CONVENTIONS)),
    Param("tf_timeout", 0.1, float, "s to wait for the cloud's transform", lambda v: v >= 0, ">= 0"),
    Param("view_margin", 2.0, float, "m (at the point's depth) inside the image border: the band where detections "
          "count with `border_noise`; a track counts as in view 2 x this inside (see below)", lambda v: v >= 0,
          ">= 0 m"),
    Param("max_points", 1000, int, "a cloud with more points, or a width or height above it, is refused (the point "
          "cloud generator sends a point per detected person)", lambda v: v >= 1, ">= 1"),
    Param("max_stamp_lead", 1.0, float, "s; a cloud stamped further ahead of now is refused (before any tf lookup)",
          finite(lambda v: v >= 0), "finite, >= 0 s"),
    Param("max_stamp_age", 10.0, float, "s; a cloud stamped further behind now is refused (simulated seconds under "
          "`use_sim_time`)", finite(lambda v: v > 0), "finite, > 0 s"),
)


class PeopleTracker:
    def __init__(self):
        p = read_params(PARAMS)
        self.config = TrackerConfig(
            min_hits=p.min_hits, max_age=p.max_age, gate=p.gate, merge_radius=p.merge_radius,
            process_noise=p.process_noise, measurement_noise=p.measurement_noise,
            initial_velocity_std=p.initial_velocity_std, max_position_std=p.max_position_std,
            max_velocity_std=p.max_velocity_std, max_coast=p.max_coast, border_noise=p.border_noise)
        self.frame_id = p.frame_id
        self.tf_timeout = p.tf_timeout
        self.T_frame_optical = frame_from_optical(p.camera_convention)
        self.view_margin = p.view_margin
        self.max_points = p.max_points
        self.max_stamp_lead = p.max_stamp_lead
        self.max_stamp_age = p.max_stamp_age
        self.log = ThrottledLog("people_tracker: ", LOG_PERIOD)
        try:
            self.tracker = Tracker(self.config)
        except ValueError as error:
            raise ParameterError(f"parameter ~{error}") from error
        self.camera_info = None
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.tracks_pub = rospy.Publisher("~tracks", Tracks, queue_size=5)
        self.markers_pub = rospy.Publisher("~markers", MarkerArray, queue_size=1)
        self.cloud_sub = rospy.Subscriber("PointCloud", PointCloud2, self.on_cloud, queue_size=5)
        self.info_sub = rospy.Subscriber("camera_info", CameraInfo, self.on_camera_info, queue_size=1)

    @guarded()
    def on_camera_info(self, msg):
        if len(msg.P) != 12 or not all(math.isfinite(v) for v in msg.P) or msg.P[0] <= 0 \
                or msg.width == 0 or msg.height == 0 or not msg.header.frame_id:
            rospy.logerr_throttle_identical(LOG_PERIOD, f"people_tracker: dropped camera_info on "
                                            f"{self.info_sub.resolved_name}: no usable P, size or frame_id")
            return
        self.camera_info = msg

    @guarded()
    def on_cloud(self, msg):
        try:
            self.track(msg)
        except conversions.ConversionError as error:
            self.log(f"dropped cloud on {self.cloud_sub.resolved_name}: {error}")

    def track(self, msg):
        """One cloud through the checks, tf and the tracker; raises ConversionError naming what is wrong."""
        if not msg.header.frame_id:
            raise conversions.ConversionError("cloud has no frame_id")
        # Before any tf lookup: tf2 crashed the node on a stamp of 2^31 s.
        _, problem = stamp_problem(rospy.get_time(), msg.header.stamp.to_sec(), self.max_stamp_lead, self.max_stamp_age)
        if problem:
            raise conversions.ConversionError(f"{problem}; the tracks are left as they were")
        if max(msg.width, msg.height, msg.width * msg.height) > self.max_points:
            raise conversions.ConversionError(
                f"cloud width x height = {msg.width} x {msg.height} is over the budget of ~max_points = "
                f"{self.max_points} points (and rows): raise ~max_points for larger clouds")
        points = conversions.cloud_to_array(msg, ("x", "y", "z"))
        T = self.lookup(msg.header.frame_id, msg.header.stamp, "cloud")
        points = points @ T[:3, :3].T + T[:3, 3]
        in_view, border = self.view(msg.header.stamp), None
        if in_view is not None:
            # A person in the border band may be cut by it: its box centre, so its point, moves
            # with the cut (up to 1 m/s of false velocity on a standing person with the detection's
            # own noise), so it counts there with border_noise; and a track counts as seen by the
            # camera (so dies after max_age unseen) only a band further in, where the detector
            # finds people reliably.
            border = ~in_view(points, margin=self.view_margin)
            in_view = functools.partial(in_view, margin=2.0 * self.view_margin)
        stamp = msg.header.stamp.to_sec()
        if self.tracker.time is not None and stamp < self.tracker.time:
            # A bag played again or a simulation restarted: the old tracks mean nothing now.
            rospy.logwarn(f"people_tracker: cloud stamp {stamp:.3f} s is before the previous "
                          f"{self.tracker.time:.3f} s (time went back): tracks reset")
            self.tracker = Tracker(self.config)
        tracks = self.tracker.step(points, stamp, in_view, border)
        header = Header(stamp=msg.header.stamp, frame_id=self.frame_id)
        self.tracks_pub.publish(conversions.tracks_to_msg(tracks.ids, tracks.state, tracks.covariance,
                                                          tracks.hits, tracks.unseen, header))
        if self.markers_pub.get_num_connections():  # built only for a viewer
            self.markers_pub.publish(self.markers(header, tracks))

    def lookup(self, frame, stamp, what):
        """4x4 transform of ``frame`` into ~frame_id at ``stamp``; raises ConversionError naming the problem."""
        if frame == self.frame_id:
            return np.eye(4)
        try:
            tf = self.tf_buffer.lookup_transform(self.frame_id, frame, stamp, rospy.Duration(self.tf_timeout))
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException) as error:
            raise conversions.ConversionError(
                f"cannot transform {what} frame '{frame}' to '{self.frame_id}': {error}") from error
        t, q = tf.transform.translation, tf.transform.rotation
        return transform((t.x, t.y, t.z), (q.x, q.y, q.z, q.w))

    def view(self, stamp):
        """in_view(points, margin) of the camera at ``stamp`` (core ``in_image``: (n, 3) map points or
        (n, 2) ground points at z = 0 of ~frame_id, at least ``margin`` m inside the image border);
        or None without a camera_info or its transform (then every track counts as seen by the camera
        and every detection is used)."""
        info = self.camera_info
        if info is None:
            rospy.logwarn_throttle(LOG_PERIOD, f"people_tracker: no camera_info on {self.info_sub.resolved_name} yet: "
                                   f"tracks not seen for max_age die even out of view")
            return None
        try:
            T = self.lookup(info.header.frame_id, stamp, "camera_info")
        except conversions.ConversionError as error:
            rospy.logwarn_throttle(LOG_PERIOD, f"people_tracker: {error}: tracks not seen for max_age die even out of view")
            return None
        return functools.partial(in_image, T_map_camera=T @ self.T_frame_optical, P=np.reshape(info.P, (3, 4)),
                                 width=info.width, height=info.height)

    @staticmethod
    def markers(header, tracks):
        """A DELETEALL, then per track a velocity arrow and its id as text."""
        clear = Marker(header=header, action=Marker.DELETEALL)
        out = [clear]
        for i, (x, y, vx, vy) in zip(tracks.ids, tracks.state):
            arrow = Marker(header=header, ns="velocity", id=int(i), type=Marker.ARROW, action=Marker.ADD)
            arrow.points = [Point(x=x, y=y, z=0.1), Point(x=x + vx, y=y + vy, z=0.1)]
            arrow.scale.x, arrow.scale.y, arrow.scale.z = 0.15, 0.3, 0.3
            arrow.color.r, arrow.color.g, arrow.color.b, arrow.color.a = 0.1, 0.6, 1.0, 1.0
            arrow.pose.orientation.w = 1.0
            label = Marker(header=header, ns="id", id=int(i), type=Marker.TEXT_VIEW_FACING, action=Marker.ADD,
                           text=f"{i} ({math.hypot(vx, vy):.1f} m/s)")
            label.pose.position = Point(x=x, y=y, z=1.0)
            label.pose.orientation.w = 1.0
            label.scale.z = 0.6
            label.color.r = label.color.g = label.color.b = label.color.a = 1.0
            out += [arrow, label]
        return MarkerArray(markers=out)
