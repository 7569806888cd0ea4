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
from safety_pipeline.core.tracking import Tracker, TrackerConfig
from safety_pipeline.msg import Tracks
from safety_pipeline.nodes.callbacks import ThrottledLog, guarded
from safety_pipeline.nodes.params import ParameterError, finite, get_param

LOG_PERIOD = 5.0   # s between repeated log lines of one kind


class PeopleTracker:
    def __init__(self):
        positive = (lambda v: v > 0, "> 0")
        self.config = TrackerConfig(
            min_hits=get_param("min_hits", 4, int, lambda v: v >= 1, ">= 1"),
            max_age=get_param("max_age", 3.0, float, *positive),
            gate=get_param("gate", 3.5, float, *positive),
            merge_radius=get_param("merge_radius", 0.5, float, *positive),
            process_noise=get_param("process_noise", 0.4, float, *positive),
            measurement_noise=get_param("measurement_noise", 0.2, float, *positive),
            initial_velocity_std=get_param("initial_velocity_std", 1.5, float, *positive),
            max_position_std=get_param("max_position_std", 2.0, float, *positive),
            max_velocity_std=get_param("max_velocity_std", 2.0, float, *positive),
            max_coast=get_param("max_coast", 15.0, float, *positive),
            border_noise=get_param("border_noise", 1.0, float, *positive))
        self.frame_id = get_param("frame_id", "map", str, lambda v: len(v) > 0, "a non-empty frame name")
        self.tf_timeout = get_param("tf_timeout", 0.1, float, lambda v: v >= 0, ">= 0")
        self.view_margin = get_param("view_margin", 2.0, float, lambda v: v >= 0, ">= 0 m")
        self.max_points = get_param("max_points", 1000, int, lambda v: v >= 1, ">= 1")
        self.max_stamp_lead = get_param("max_stamp_lead", 1.0, float, finite(lambda v: v >= 0), "finite, >= 0 s")
        self.max_stamp_age = get_param("max_stamp_age", 10.0, float, finite(lambda v: v > 0), "finite, > 0 s")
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
        return functools.partial(in_image, T_map_camera=T, P=np.reshape(info.P, (3, 4)), width=info.width,
                                 height=info.height)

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
