"""evaluator: the mission measured against ground truth on ROS (docs/nodes/evaluator.md).

Each ``occupancy_output`` is paired with the ``Debug_Landing_Targets`` of the same map (by header
stamp) and evaluated against the latest ground-truth people (core ``MissionEvaluator``); the
ground truth of each evaluated map is published as ``Ground_Truth_Occupancy_Grid`` in the authors'
convention; a timer at ``~publish_rate`` publishes ``~stats`` with the current nearest-person
distance; touchdown is taken from ``mavros/extended_state``; the summary JSON is written there, or
at shutdown when the mission never touched down.

Hostile input never reaches the synchronizer or the core: grids are refused from their header
(geometry, cell budget), stamps far from now are refused, and every callback drops its message on
any unexpected error (message_filters' synchronizer holds a lock around ``on_map``), each
complaint logged once per ``ERROR_PERIOD`` (numbers aside).
"""
import json
import math
import os
import threading

import message_filters
import numpy as np
import rospkg
import rospy
from gazebo_msgs.msg import ModelStates
from geometry_msgs.msg import PoseStamped
from mavros_msgs.msg import ExtendedState, State
from nav_msgs.msg import OccupancyGrid
from rospy.numpy_msg import numpy_msg

from safety_pipeline import conversions
from safety_pipeline.core import evaluation
from safety_pipeline.core.evaluation import MissionEvaluator
from safety_pipeline.core.stamps import stamp_problem
from safety_pipeline.msg import EvaluationStats, LandingTargets, People
from safety_pipeline.core.landing import SAFETY_MODES
from safety_pipeline.nodes.callbacks import ThrottledLog, guarded
from safety_pipeline.nodes.params import Param, ParameterError, finite, read_params

ERROR_PERIOD = 10.0   # s between two log lines of the same complaint (numbers aside)


class Gate(message_filters.SimpleFilter):
    """Passes on only the messages of ``source`` that ``accept(msg)`` takes."""

    def __init__(self, source, accept):
        super().__init__()
        self.accept = accept
        source.registerCallback(self.add)

    def add(self, msg):
        if self.accept(msg):
            self.signalMessage(msg)


def _offset(value):
    return len(value) == 3 and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                                   for v in value)


PARAMS = (
    Param("safety_radius", 2.0, float, "m, ground-truth inflation around each person and the success rule",
          finite(lambda v: v > 0), "> 0 (finite)"),
    Param("safety_mode", "kernel", str, "the ground truth's inflation element, the landing commander's: `kernel` "
          "(square) or `clearance` (disc); set it to the commander's (`mission.launch` does)",
          lambda v: v in SAFETY_MODES, " or ".join(SAFETY_MODES)),
    Param("publish_rate", 10.0, float, "Hz of `~stats` (ROS time: follows /clock under use_sim_time)",
          lambda v: 0 < v <= 100, "in (0, 100] Hz"),
    Param("summary_path", "evaluation_summary.json", str, "summary JSON written at touchdown and at shutdown, "
          "relative to ROS_HOME (`~/.ros`); empty: none. Its folder is created at start-up; one that cannot be "
          "created or written stops the node"),
    Param("frame_id", "map", str, "frame of people, pose, grids and targets", lambda v: len(v) > 0,
          "a non-empty frame name"),
    Param("sync_slop", 0.1, float, "s, largest stamp difference of an occupancy_output and its targets",
          finite(lambda v: v >= 0), ">= 0 (finite)"),
    Param("gazebo_prefixes", ["actor", "Nurse"], list, "Gazebo model names that are people",
          lambda v: len(v) > 0 and all(isinstance(p, str) and p for p in v), "a non-empty list of non-empty names"),
    Param("world_offset", [0.0, 0.0, 0.0], list, "m, the map origin (the vehicle's spawn point, where MAVROS's "
          "`map` frame starts) in Gazebo's world frame, subtracted from model-state positions; z is accepted for "
          "the spawn pose's sake and unused (the evaluation is horizontal); yaw is not applied: MAVROS's local "
          "frame is ENU whatever the spawn heading", _offset, "[x, y, z]: three finite numbers (m)"),
    Param("max_cells", 4000000, int, "cell budget of one grid and of the safety element; a ground-truth grid over "
          "it is not published (with one error line)", lambda v: 0 < v <= 10 ** 9, "in [1, 1e9] cells"),
    Param("max_stamp_lead", 0.5, float, "s, messages stamped further ahead of now are dropped",
          finite(lambda v: v >= 0), ">= 0 s (finite)"),
    Param("max_stamp_age", 300.0, float, "s, messages stamped longer ago are dropped", finite(lambda v: v > 0),
          "> 0 s (finite)"),
    Param("ground_truth_size", 300.0, float, "m, side of the published ground-truth square around the map origin",
          finite(lambda v: v >= 0), ">= 0 m (finite; 0: the evaluated grid's own cells)"),
)


class Evaluator:
    def __init__(self):
        p = read_params(PARAMS)
        self.safety_radius = p.safety_radius
        self.safety_mode = p.safety_mode
        rate = p.publish_rate
        path = p.summary_path
        self.summary_path = os.path.join(rospkg.get_ros_home(), os.path.expanduser(path)) if path else ""
        if self.summary_path:
            try:
                os.makedirs(os.path.dirname(self.summary_path), exist_ok=True)
            except OSError as error:
                raise ParameterError(f"parameter ~summary_path = {path!r}: cannot create its folder: {error}")
            if not os.access(os.path.dirname(self.summary_path), os.W_OK):
                raise ParameterError(f"parameter ~summary_path = {path!r}: its folder is not writable")
        self.frame_id = p.frame_id
        slop = p.sync_slop
        self.prefixes = tuple(p.gazebo_prefixes)
        self.world_offset = tuple(float(v) for v in p.world_offset)
        self.max_cells = p.max_cells
        self.max_stamp_lead = p.max_stamp_lead
        self.max_age = p.max_stamp_age
        self.ground_truth_size = p.ground_truth_size

        self.lock = threading.Lock()
        self.log = ThrottledLog("evaluator: ", ERROR_PERIOD)
        self.mission = MissionEvaluator(self.safety_radius, self.safety_mode)
        self.stats_pub = rospy.Publisher("~stats", EvaluationStats, queue_size=10)
        self.ground_truth_pub = rospy.Publisher("Ground_Truth_Occupancy_Grid", OccupancyGrid, queue_size=2,
                                                latch=True)
        rospy.Subscriber("sim/people", People, self.on_people, queue_size=5)
        rospy.Subscriber("gazebo/model_states", ModelStates, self.on_model_states, queue_size=2)
        rospy.Subscriber("mavros/local_position/pose", PoseStamped, self.on_pose, queue_size=20)
        rospy.Subscriber("mavros/extended_state", ExtendedState, self.on_extended_state, queue_size=10)
        rospy.Subscriber("mavros/state", State, self.on_state, queue_size=10)
        grids = message_filters.Subscriber("occupancy_output", numpy_msg(OccupancyGrid), queue_size=2,
                                           buff_size=2 ** 26)
        targets = message_filters.Subscriber("Debug_Landing_Targets", LandingTargets, queue_size=2)
        self.grid_topic = grids.sub.resolved_name
        self.sync = message_filters.ApproximateTimeSynchronizer(
            [Gate(grids, self.accept_grid), Gate(targets, self.accept_targets)], queue_size=5, slop=slop)
        self.sync.registerCallback(self.on_map)
        self.summary_written = False
        rospy.on_shutdown(self.on_shutdown)
        self.timer = rospy.Timer(rospy.Duration(1.0 / rate), self.on_tick)
        rospy.loginfo("evaluator: safety radius %.2f m, ground truth from %s and %s (world offset %s), "
                      "published on %s, summary %s", self.safety_radius, rospy.resolve_name("sim/people"),
                      rospy.resolve_name("gazebo/model_states"), self.world_offset,
                      self.ground_truth_pub.resolved_name, self.summary_path or "not written")

    # ------------------------------------------------------------------ inputs
    def _header_ok(self, header, what):
        """The message's frame is ours (or empty) and its stamp, unless zero (unset), is near now."""
        if header.frame_id not in ("", self.frame_id):
            self.log(f"dropped {what} in frame '{header.frame_id}': expected '{self.frame_id}'")
            return False
        stamp = header.stamp.to_sec()
        problem = None if stamp == 0.0 else stamp_problem(rospy.get_time(), stamp, self.max_stamp_lead,
                                                           self.max_age)[1]
        if problem:
            self.log(f"dropped {what}: {problem}")
        return problem is None

    @guarded()
    def accept_grid(self, msg):
        if not self._header_ok(msg.header, "map"):
            return False
        info, origin = msg.info, msg.info.origin.position
        error = evaluation.grid_geometry_error(info.width, info.height, info.resolution,
                                               (origin.x, origin.y, origin.z), self.max_cells, self.safety_radius)
        if error:
            self.log(f"dropped map on {self.grid_topic}: {error}")
        return error is None

    @guarded()
    def accept_targets(self, msg):
        return self._header_ok(msg.header, "targets")

    @guarded()
    def on_people(self, msg):
        if not self._header_ok(msg.header, "people"):
            return
        positions = [(p.position.x, p.position.y) for p in msg.people]
        if not all(math.isfinite(v) for xy in positions for v in xy):
            self.log("dropped people: a position is not finite")
            return
        with self.lock:
            self.mission.update_people(rospy.get_time(), positions)

    @guarded()
    def on_model_states(self, msg):
        if len(msg.name) != len(msg.pose):
            self.log(f"dropped model states: {len(msg.name)} names but {len(msg.pose)} poses")
            return
        people = evaluation.gazebo_people(msg.name, [(p.position.x, p.position.y) for p in msg.pose],
                                          self.prefixes, self.world_offset)
        if not np.isfinite(people).all():
            self.log("dropped model states: a person's position is not finite")
            return
        with self.lock:
            self.mission.update_people(rospy.get_time(), people)

    @guarded()
    def on_pose(self, msg):
        p = msg.pose.position
        if not self._header_ok(msg.header, "pose"):
            return
        if not all(math.isfinite(v) for v in (p.x, p.y, p.z)):
            self.log(f"dropped pose: position ({p.x}, {p.y}, {p.z}) is not finite")
            return
        with self.lock:
            self.mission.update_pose(rospy.get_time(), (p.x, p.y, p.z))

    @guarded()
    def on_state(self, msg):
        if self._header_ok(msg.header, "state"):
            with self.lock:
                self.mission.update_state(rospy.get_time(), mode=msg.mode)

    @guarded()
    def on_extended_state(self, msg):
        if not self._header_ok(msg.header, "extended state"):
            return
        with self.lock:
            touchdown = self.mission.update_state(rospy.get_time(), landed_state=msg.landed_state)
            stats = self.mission.stats() if touchdown else None
        if touchdown:
            rospy.loginfo("evaluator: touchdown, nearest person %.2f m (safety radius %.2f m): %s",
                          stats["touchdown_distance"], self.safety_radius,
                          "success" if stats["success"] else "FAILURE")
            self.publish(stats)
            self.write_summary()

    @guarded()
    def on_map(self, grid_msg, targets_msg):
        try:
            grid, meta = conversions.grid_to_array(grid_msg)
        except conversions.ConversionError as error:
            self.log(f"dropped map on {self.grid_topic}: {error}")
            return
        points = [(t.x, t.y) for t in targets_msg.targets]
        if not all(math.isfinite(v) for xy in points for v in xy):
            self.log("dropped targets: a target position is not finite")
            return
        with self.lock:
            evaluated = self.mission.update_grid(rospy.get_time(), grid, meta, points) is not None
            people = self.mission.people
        if not evaluated:
            rospy.logwarn_throttle(10.0, "evaluator: no ground-truth people yet; map not evaluated")
            return
        if self.ground_truth_pub.get_num_connections():  # a grid of every cell: built only for a listener
            self.publish_ground_truth(people, meta, grid.shape, points, grid_msg.header.stamp)

    # ------------------------------------------------------------------ outputs
    @guarded()
    def on_tick(self, _event):
        with self.lock:
            stats = self.mission.sample(rospy.get_time())
        self.publish(stats)

    def publish_ground_truth(self, people, meta, shape, targets, stamp):
        """The ground truth of an evaluated map (``meta``, ``shape``), in the authors' convention, on
        the square of ``ground_truth_size`` around the map origin (0: on the map's own cells)."""
        if self.ground_truth_size:
            meta, shape = evaluation.ground_truth_square(meta, self.ground_truth_size)
        if shape[0] * shape[1] > self.max_cells:
            self.log(f"ground truth not published: {shape[0]} x {shape[1]} cells of {meta.resolution} m exceed "
                          f"max_cells = {self.max_cells} (lower ~ground_truth_size or raise ~max_cells)")
            return
        grid = evaluation.ground_truth_grid(people, meta, shape, self.safety_radius, self.safety_mode, targets)
        msg = conversions.array_to_grid(grid, meta, stamp=stamp)
        msg.header.frame_id = self.frame_id
        self.ground_truth_pub.publish(msg)

    def publish(self, stats):
        msg = EvaluationStats(**stats)
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = self.frame_id
        self.stats_pub.publish(msg)

    @guarded()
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
