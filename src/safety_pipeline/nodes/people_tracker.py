"""people_tracker: tracks the people of the point cloud generator's ``PointCloud`` (see README).

Every cloud is transformed into ``~frame_id`` through tf2 at its stamp and handed to the core
``Tracker`` (core/tracking.py); the confirmed tracks go out on ``~tracks`` and as velocity arrows
on ``~markers``.
"""
import math

import rospy
import tf2_ros
from geometry_msgs.msg import Point
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import Header
from visualization_msgs.msg import Marker, MarkerArray

from safety_pipeline import conversions
from safety_pipeline.core.tracking import Tracker, TrackerConfig
from safety_pipeline.msg import Tracks
from safety_pipeline.nodes.params import get_param
from safety_pipeline.sim.camera import transform

LOG_PERIOD = 5.0   # s between repeated log lines of one kind


class PeopleTracker:
    def __init__(self):
        positive = (lambda v: v > 0, "> 0")
        self.config = TrackerConfig(
            min_hits=get_param("min_hits", 4, int, lambda v: v >= 1, ">= 1"),
            max_age=get_param("max_age", 2.0, float, *positive),
            gate=get_param("gate", 3.5, float, *positive),
            merge_radius=get_param("merge_radius", 0.5, float, *positive),
            process_noise=get_param("process_noise", 0.4, float, *positive),
            measurement_noise=get_param("measurement_noise", 0.2, float, *positive),
            initial_velocity_std=get_param("initial_velocity_std", 1.5, float, *positive),
            max_position_std=get_param("max_position_std", 2.0, float, *positive),
            max_velocity_std=get_param("max_velocity_std", 2.0, float, *positive))
        self.frame_id = get_param("frame_id", "map", str, lambda v: len(v) > 0, "a non-empty frame name")
        self.tf_timeout = get_param("tf_timeout", 0.1, float, lambda v: v >= 0, ">= 0")
        self.tracker = Tracker(self.config)
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.tracks_pub = rospy.Publisher("~tracks", Tracks, queue_size=5)
        self.markers_pub = rospy.Publisher("~markers", MarkerArray, queue_size=1)
        self.cloud_sub = rospy.Subscriber("PointCloud", PointCloud2, self.on_cloud, queue_size=5)

    def on_cloud(self, msg):
        try:
            points = conversions.cloud_to_array(msg, ("x", "y", "z"))
            points = self.to_frame(points, msg.header)
        except conversions.ConversionError as error:
            rospy.logerr_throttle_identical(LOG_PERIOD, f"people_tracker: dropped cloud on {self.cloud_sub.resolved_name}: {error}")
            return
        stamp = msg.header.stamp.to_sec()
        if self.tracker.time is not None and stamp < self.tracker.time:
            # A bag played again or a simulation restarted: the old tracks mean nothing now.
            rospy.logwarn(f"people_tracker: cloud stamp {stamp:.3f} s is before the previous "
                          f"{self.tracker.time:.3f} s (time went back): tracks reset")
            self.tracker = Tracker(self.config)
        tracks = self.tracker.step(points, stamp)
        header = Header(stamp=msg.header.stamp, frame_id=self.frame_id)
        self.tracks_pub.publish(conversions.tracks_to_msg(tracks.ids, tracks.state, tracks.covariance,
                                                          tracks.hits, tracks.unseen, header))
        self.markers_pub.publish(self.markers(header, tracks))

    def to_frame(self, points, header):
        """(N, 3) points of a cloud in ~frame_id; raises ConversionError naming the problem."""
        if not header.frame_id:
            raise conversions.ConversionError("cloud has no frame_id")
        if header.frame_id == self.frame_id:
            return points
        try:
            tf = self.tf_buffer.lookup_transform(self.frame_id, header.frame_id, header.stamp,
                                                 rospy.Duration(self.tf_timeout))
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException) as error:
            raise conversions.ConversionError(
                f"cannot transform cloud frame '{header.frame_id}' to '{self.frame_id}': {error}") from error
        t, q = tf.transform.translation, tf.transform.rotation
        T = transform((t.x, t.y, t.z), (q.x, q.y, q.z, q.w))
        return points @ T[:3, :3].T + T[:3, 3]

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
