"""evaluator: the mission measured against ground truth on ROS (see README, evaluator).

Each ``occupancy_output`` is paired with the ``Debug_Landing_Targets`` of the same map (by header
stamp) and evaluated against the latest ground-truth people (core ``MissionEvaluator``); a timer
at ``~publish_rate`` publishes ``~stats`` with the current nearest-person distance; touchdown is
taken from ``mavros/extended_state``; the summary JSON is written there, or at shutdown when the
mission never touched down.
"""
import json
import math
import os
import threading

import message_filters
import rospkg
import rospy
from geometry_msgs.msg import PoseStamped
from mavros_msgs.msg import ExtendedState, State
from nav_msgs.msg import OccupancyGrid
from rospy.numpy_msg import numpy_msg

from safety_pipeline import conversions
from safety_pipeline.core.evaluation import MissionEvaluator
from safety_pipeline.msg import EvaluationStats, LandingTargets, People
from safety_pipeline.core.landing import SAFETY_MODES
from safety_pipeline.nodes.params import ParameterError, get_param

try:   # a real Gazebo: its model states carry the people (actors and Nurse models)
    from gazebo_msgs.msg import ModelStates
except ImportError:
    ModelStates = None


class Evaluator:
    def __init__(self):
        self.safety_radius = get_param("safety_radius", 2.0, float, lambda v: v > 0, "> 0")
        safety_mode = get_param("safety_mode", "kernel", str, lambda v: v in SAFETY_MODES, " or ".join(SAFETY_MODES))
        rate = get_param("publish_rate", 10.0, float, lambda v: 0 < v <= 100, "in (0, 100] Hz")
        path = get_param("summary_path", "evaluation_summary.json", str)
        self.summary_path = os.path.join(rospkg.get_ros_home(), os.path.expanduser(path)) if path else ""
        if self.summary_path:
            try:
                os.makedirs(os.path.dirname(self.summary_path), exist_ok=True)
            except OSError as error:
                raise ParameterError(f"parameter ~summary_path = {path!r}: cannot create its folder: {error}")
            if not os.access(os.path.dirname(self.summary_path), os.W_OK):
                raise ParameterError(f"parameter ~summary_path = {path!r}: its folder is not writable")
        self.frame_id = get_param("frame_id", "map", str, lambda v: len(v) > 0, "a non-empty frame name")
        slop = get_param("sync_slop", 0.1, float, lambda v: v >= 0, ">= 0")
        self.prefixes = tuple(get_param(
            "gazebo_prefixes", ["actor", "Nurse"], list,
            lambda v: len(v) > 0 and all(isinstance(p, str) and p for p in v), "a non-empty list of non-empty names"))

        self.lock = threading.Lock()
        self.mission = MissionEvaluator(self.safety_radius, safety_mode)
        self.stats_pub = rospy.Publisher("~stats", EvaluationStats, queue_size=10)
        rospy.Subscriber("sim/people", People, self.on_people, queue_size=5)
        if ModelStates is not None:
            rospy.Subscriber("gazebo/model_states", ModelStates, self.on_model_states, queue_size=2)
        rospy.Subscriber("mavros/local_position/pose", PoseStamped, self.on_pose, queue_size=20)
        rospy.Subscriber("mavros/extended_state", ExtendedState, self.on_extended_state, queue_size=10)
        rospy.Subscriber("mavros/state", State, self.on_state, queue_size=10)
        grids = message_filters.Subscriber("occupancy_output", numpy_msg(OccupancyGrid), queue_size=2,
                                           buff_size=2 ** 26)
        targets = message_filters.Subscriber("Debug_Landing_Targets", LandingTargets, queue_size=2)
        self.grid_topic = grids.sub.resolved_name
        self.sync = message_filters.ApproximateTimeSynchronizer([grids, targets], queue_size=5, slop=slop)
        self.sync.registerCallback(self.on_map)
        self.summary_written = False
        rospy.on_shutdown(self.on_shutdown)
        self.timer = rospy.Timer(rospy.Duration(1.0 / rate), self.on_tick)
        rospy.loginfo("evaluator: safety radius %.2f m, ground truth from %s%s, summary %s", self.safety_radius,
                      rospy.resolve_name("sim/people"),
                      " and " + rospy.resolve_name("gazebo/model_states") if ModelStates else "",
                      self.summary_path or "not written")

    # ------------------------------------------------------------------ inputs
    def _frame_ok(self, frame, what):
        if frame in ("", self.frame_id):
            return True
        rospy.logerr("evaluator: dropped %s in frame '%s': expected '%s'", what, frame, self.frame_id)
        return False

    def on_people(self, msg):
        if not self._frame_ok(msg.header.frame_id, "people"):
            return
        positions = [(p.position.x, p.position.y) for p in msg.people]
        if not all(math.isfinite(v) for xy in positions for v in xy):
            rospy.logerr("evaluator: dropped people: a position is not finite")
            return
        with self.lock:
            self.mission.update_people(rospy.get_time(), positions)

    def on_model_states(self, msg):
        positions = [(pose.position.x, pose.position.y) for name, pose in zip(msg.name, msg.pose)
                     if name.startswith(self.prefixes)]
        if not all(math.isfinite(v) for xy in positions for v in xy):
            rospy.logerr("evaluator: dropped model states: a person's position is not finite")
            return
        with self.lock:
            self.mission.update_people(rospy.get_time(), positions)

    def on_pose(self, msg):
        p = msg.pose.position
        if not self._frame_ok(msg.header.frame_id, "pose"):
            return
        if not all(math.isfinite(v) for v in (p.x, p.y, p.z)):
            rospy.logerr("evaluator: dropped pose: position (%s, %s, %s) is not finite", p.x, p.y, p.z)
            return
        with self.lock:
            self.mission.update_pose(rospy.get_time(), (p.x, p.y, p.z))

    def on_state(self, msg):
        with self.lock:
            self.mission.update_state(rospy.get_time(), mode=msg.mode)

    def on_extended_state(self, msg):
        with self.lock:
            touchdown = self.mission.update_state(rospy.get_time(), landed_state=msg.landed_state)
            stats = self.mission.stats() if touchdown else None
        if touchdown:
            rospy.loginfo("evaluator: touchdown, nearest person %.2f m (safety radius %.2f m): %s",
                          stats["touchdown_distance"], self.safety_radius,
                          "success" if stats["success"] else "FAILURE")
            self.publish(stats)
            self.write_summary()

    def on_map(self, grid_msg, targets_msg):
        try:
            grid, meta = conversions.grid_to_array(grid_msg)
        except conversions.ConversionError as error:
            rospy.logerr("evaluator: dropped map on %s: %s", self.grid_topic, error)
            return
        if not (self._frame_ok(meta.frame_id, "map") and self._frame_ok(targets_msg.header.frame_id, "targets")):
            return
        points = [(t.x, t.y) for t in targets_msg.targets]
        if not all(math.isfinite(v) for xy in points for v in xy):
            rospy.logerr("evaluator: dropped targets: a target position is not finite")
            return
        with self.lock:
            if self.mission.update_grid(rospy.get_time(), grid, meta, points) is None:
                rospy.logwarn_throttle(10.0, "evaluator: no ground-truth people yet; map not evaluated")

    # ------------------------------------------------------------------ outputs
    def on_tick(self, _event):
        with self.lock:
            stats = self.mission.sample(rospy.get_time())
        self.publish(stats)

    def publish(self, stats):
        msg = EvaluationStats(**stats)
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = self.frame_id
        self.stats_pub.publish(msg)

    def on_shutdown(self):
        if not self.summary_written:   # a mission that never touched down ends here
            self.write_summary()

    def write_summary(self):
        if not self.summary_path:
            return
        with self.lock:
            summary = self.mission.summary(rospy.get_time())
        try:
            with open(self.summary_path + ".tmp", "w") as stream:
                json.dump(summary, stream, allow_nan=False)
            os.replace(self.summary_path + ".tmp", self.summary_path)
            self.summary_written = True
            rospy.loginfo("evaluator: summary written to %s", self.summary_path)
        except OSError as error:
            rospy.logerr("evaluator: cannot write the summary to %s: %s", self.summary_path, error)
