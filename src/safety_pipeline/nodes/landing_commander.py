"""landing_commander: the landing-zone search and the landing state machine on ROS (docs/nodes/landing_commander.md).

Event-driven: every ``projected_map`` is searched when it arrives (core ``LandingSearch``) and
its outputs published; a timer at ``~setpoint_rate`` steps the state machine (core
``LandingStateMachine``) and streams ``mavros/setpoint_position/local``; mode requests go to
``mavros/set_mode`` from a worker thread so that a slow service never stalls the stream.
Hostile input (stamps from the future or another clock, grids beyond the bounds, anything a
callback did not foresee) is dropped with one throttled error; the node serves the next message.
"""
import math
import queue
import threading
import time
from dataclasses import replace

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import Point, PoseStamped
from mavros_msgs.msg import ExtendedState, HomePosition, State
from mavros_msgs.srv import SetMode
from nav_msgs.msg import OccupancyGrid
from rospy.numpy_msg import numpy_msg
from std_srvs.srv import Trigger, TriggerResponse
from visualization_msgs.msg import Marker, MarkerArray

from safety_pipeline import conversions
from safety_pipeline.core import landing, prediction
from safety_pipeline.core.landing_fsm import DESCENTS, FcuStatus, FsmConfig, LandingStateMachine, descent_map_age
from safety_pipeline.core.stamps import stamp_problem
from safety_pipeline.msg import LandingCommanderDebug, LandingTarget, LandingTargets, Tracks
from safety_pipeline.nodes.callbacks import ThrottledLog, guarded
from safety_pipeline.nodes.params import Alias, Param, ParameterError, finite, ignore_params, read_params

NumpyGrid = numpy_msg(OccupancyGrid)
# Candidate cells drawn in ~markers at most (evenly thinned beyond), so that building and
# serialising the marker stays a few ms on large maps.
MARKER_CANDIDATES = 5000
LOG_PERIOD = 5.0   # s between two error lines of the same kind
TRAIL = 50         # value of a trail cell in ~predicted (a predicted one is 100)


AUTHORS_NO_EFFECT = {
    "debug": "the authors' console output switch; timings go to ~debug, states to the log",
    "show_occupancy_map": "the authors' switch for occupancy_output, which is always published",
    "mark_safety_area": "the authors' switch for the safety-area marker; ~markers always draws it (safety_circle)",
    "safety_area": "the authors' marker topic name; the safety circle is in ~markers, namespace safety_circle",
}


POSITIVE = dict(valid=finite(lambda v: v > 0), expectation="finite, > 0")
NONNEG = dict(valid=finite(lambda v: v >= 0), expectation="finite, >= 0")
FRAME = dict(valid=lambda v: len(v) > 0, expectation="a non-empty frame name")
SEARCH, BOUNDS, MACHINE, PREDICTION = "Search", "Input bounds", "State machine and frames", "Predicted occupancy"
PARAMS = (
    Param("safety_radius", 2.0, float, "m, safety radius around every occupied (and unknown) cell",
          finite(lambda v: 0 < v <= 50), "in (0, 50] m", aliases=(Alias("safety_dist", note="the authors' name"),),
          group=SEARCH),
    Param("safety_mode", "kernel", str, "`kernel` (the paper's square mean kernel) or `clearance` (Euclidean disc)",
          lambda v: v in landing.SAFETY_MODES, "one of " + ", ".join(landing.SAFETY_MODES), group=SEARCH),
    Param("occupied_threshold", 50, int, "grid value from which a cell is occupied", lambda v: 1 <= v <= 100,
          "in 1..100", group=SEARCH),
    Param("unknown_is_free", False, bool, "unknown cells count as free (unsafe); the border band is never a candidate",
          group=SEARCH),
    Param("selection", "nearest", str, "`nearest` or `score` (distance weighed against clearance; the node alone "
          "defaults to the paper's nearest cell, safety_pipeline.launch sets score with method predict)",
          lambda v: v in landing.SELECTIONS, "one of " + ", ".join(landing.SELECTIONS), group=SEARCH),
    Param("max_targets", 20, int, "targets published, best first", lambda v: v >= 1, ">= 1", group=SEARCH),
    Param("score_clearance_weight", 2.0, float, "m of extra flight per m of clearance below the goal "
          "(`selection: score`)", group=SEARCH, **NONNEG),
    Param("score_clearance_goal", 4.0, float, "m of clearance that costs nothing; also the cap of published "
          "clearances", finite(lambda v: 0 < v <= 50), "in (0, 50] m", group=SEARCH),
    Param("score_pool", 64, int, "nearest candidates ranked by score", lambda v: v >= 1, ">= 1", group=SEARCH),
    Param("dynamic_stride", False, bool, "Eq. 3-4 stride for very large maps", group=SEARCH),
    Param("stride_coef", 0.02, float, "a of Eq. 4, initial value (corrected from the measured times)",
          group=SEARCH, **POSITIVE),
    Param("target_proc_time", 20.0, float, "ms, T of Eq. 4", group=SEARCH, **POSITIVE),
    Param("minimum_stride", 1, float, "cells, a whole number; a float (the authors' 2.0) is read as the int, "
          "with a warning", finite(lambda v: v >= 1 and v.is_integer()), "a whole number >= 1", group=SEARCH),
    Param("selection_margin", 0.5, float, "m: a new target must be free within `safety_radius + selection_margin`; "
          "the active one stays valid, and its descent goes on, while it is free within `safety_radius` (see below)",
          finite(lambda v: 0 <= v <= 10), "in [0, 10] m", group=SEARCH),
    Param("max_candidates", 1_000_000, int, "candidates at most per map: beyond, the stride is raised (bounds the "
          "k-d tree)", lambda v: v >= 1, ">= 1", group=SEARCH),
    Param("min_resolution", 0.05, float, "m, smallest acceptable grid resolution", group=BOUNDS, **POSITIVE),
    Param("max_resolution", 10.0, float, "m, largest acceptable grid resolution", group=BOUNDS, **POSITIVE),
    Param("max_extent", 5000.0, float, "m, the longest grid side and the farthest a grid corner may lie from the "
          "`frame_id` origin", group=BOUNDS, **POSITIVE),
    Param("max_cells", 9_000_000, int, "width × height of an acceptable grid; see "
          "[results](../results.md#landing-search) for the cost of a search at this budget",
          lambda v: v >= 1, ">= 1", group=BOUNDS),
    Param("approach_altitude", 10.0, float, "m, z of the approach in `frame_id`", group=MACHINE, **POSITIVE),
    Param("arrival_tolerance", 0.3, float, "m, 3-D distance to the approach setpoint that counts as arrived; "
          "AUTO.LAND holds the point where it is switched on, so this is lost from the safety margin at touchdown",
          group=MACHINE, **POSITIVE),
    Param("map_timeout", 3.0, float, "s without a valid map, or of map age (see Failsafes), before holding; never "
          "descend", group=MACHINE, **POSITIVE),
    Param("descent", "auto_land", str, "`auto_land` (PX4 AUTO.LAND, the paper) or `offboard` (a controlled descent)",
          lambda v: v in DESCENTS, "one of " + ", ".join(DESCENTS), group=MACHINE),
    Param("descent_rate", 1.0, float, "m/s of the offboard descent", group=MACHINE, **POSITIVE),
    Param("land_speed", 0.7, float, "m/s, AUTO.LAND's descent speed (PX4's `MPC_LAND_SPEED`), which gives the "
          "expected touchdown time; `descent: offboard` uses `descent_rate`", group=PREDICTION, **POSITIVE),
    Param("touchdown_margin", 2.0, float, "s after the expected touchdown during which a predicted path must keep "
          "clear of the target too", group=PREDICTION, **NONNEG),
    Param("offboard_warmup", 1.0, float, "s of setpoint stream before OFFBOARD is requested",
          finite(lambda v: v >= 1.0), ">= 1.0 (PX4 wants the stream for 1 s before OFFBOARD)", group=MACHINE),
    Param("request_interval", 1.0, float, "s between repeated set_mode requests", group=MACHINE, **POSITIVE),
    Param("engage_on_offboard", True, bool, "the pilot's switch to OFFBOARD engages (the authors' behaviour): a "
          "change into OFFBOARD from another mode seen by the node; a vehicle already flying in OFFBOARD under "
          "another controller (a mission's take-off) is left alone", group=MACHINE),
    Param("auto_engage", False, bool, "engage as soon as armed and airborne (landed state known and not ON_GROUND)",
          group=MACHINE),
    Param("max_target_distance", 100.0, float, "m, horizontal: a target farther from the vehicle is never selected "
          "nor flown to", group=MACHINE, **POSITIVE),
    Param("walking_speed", 1.5, float, "m/s of an unseen person: the touchdown is made on a map at most "
          "`safety_radius / walking_speed` old (1.33 s with the defaults); an older one pauses the last part of the "
          "descent", group=MACHINE, **POSITIVE),
    Param("max_stamp_lead", 0.5, float, "s a `header.stamp` or `map_load_time` (maps, tracks) may lie ahead of now "
          "(clock skew between machines)", group=BOUNDS, **NONNEG),
    Param("max_stamp_age", 60.0, float, "s; an older stamp is taken for one of another clock and the message is "
          "dropped (replay bags with `use_sim_time` and `--clock`)", group=BOUNDS, **POSITIVE),
    Param("land_to_base", False, bool, "rank by distance to home instead of the vehicle: the position of "
          "`mavros/home_position/home` (frame `frame_id`) once one has come, the local origin until then",
          group=SEARCH),
    Param("fcu_timeout", 1.5, float, "s without any FCU message (`mavros/state`, `extended_state`, "
          "`local_position/pose`) after which the FCU link counts as lost: command nothing", group=MACHINE,
          **POSITIVE),
    Param("setpoint_rate", 30.0, float, "Hz of the setpoint stream", finite(lambda v: 20.0 <= v <= 200.0),
          "in 20..200 Hz", group=MACHINE),
    Param("frame_id", "map", str, "frame of the targets and setpoints (the MAVROS local ENU frame)", group=MACHINE,
          **FRAME),
    Param("pose_source", "topic", str, "`topic` (`mavros/local_position/pose`) or `tf` (`frame_id` → `base_frame`)",
          lambda v: v in ("topic", "tf"), "topic or tf", group=MACHINE),
    Param("base_frame", "base_link", str, "the vehicle frame looked up with `pose_source: tf`", aliases=(Alias("robot_frame", note="the authors' name"),), group=MACHINE, **FRAME),
    Param("predict", False, bool, "true: subscribe `tracks` and mark the cells the tracked people may reach as "
          "obstacles (the node alone defaults to the paper; every launch with a tracker, `safety_pipeline.launch`, "
          "`sim.launch`, `mission.launch`, sets it true)", group=PREDICTION),
    Param("prediction_horizon", 3.0, float, "s of each track's path marked", group=PREDICTION, **POSITIVE),
    Param("prediction_sigma", 2.0, float, "standard deviations of position uncertainty widening the path",
          group=PREDICTION, **NONNEG),
    Param("prediction_max_std", 0.5, float, "m, cap of the position std that widens the path", group=PREDICTION,
          **POSITIVE),
    Param("person_radius", 0.4, float, "m, body radius around the predicted path", group=PREDICTION, **NONNEG),
    Param("path_min_speed", 0.5, float, "m/s; a track seen slower than this, or slower than `prediction_sigma` "
          "standard deviations of its velocity, counts as standing where it is; one coasting unseen keeps what it "
          "was when last seen", group=PREDICTION, **NONNEG),
    Param("standing_memory", 60.0, float, "s a standing person found at the target (the descent aborted) stays an "
          "obstacle where found after the track is lost; 0: not kept", group=PREDICTION, **NONNEG),
    Param("trail_memory", 60.0, float, "s the trail of a person seen walking (`person_radius` around each position) "
          "stays out of the choice of targets, while a candidate is left off the trails: people come back the way "
          "they went, out of the camera's view (joggers on a loop, a footpath); 0: no trails", group=PREDICTION,
          **NONNEG),
)


class _NumpyData(np.ndarray):
    """Grid data for a numpy_msg publisher: Debian's generated serialize_numpy still calls
    ndarray.tostring(), which numpy 2 removed; this view offers it as tobytes()."""

    tostring = np.ndarray.tobytes


class LandingCommander:
    def __init__(self):
        self.log = ThrottledLog("landing_commander: ", LOG_PERIOD)
        ignore_params(AUTHORS_NO_EFFECT)
        p = read_params(PARAMS)
        self.search_config = landing.SearchConfig(
            safety_dist=p.safety_radius, safety_mode=p.safety_mode, occupied_threshold=p.occupied_threshold,
            unknown_is_free=p.unknown_is_free, selection=p.selection, max_targets=p.max_targets,
            score_clearance_weight=p.score_clearance_weight, score_clearance_goal=p.score_clearance_goal,
            score_pool=p.score_pool, dynamic_stride=p.dynamic_stride, stride_coef=p.stride_coef,
            target_proc_time=p.target_proc_time, minimum_stride=self._minimum_stride(p.minimum_stride),
            selection_margin=p.selection_margin, max_candidates=p.max_candidates)
        self.limits = landing.GridLimits(min_resolution=p.min_resolution, max_resolution=p.max_resolution,
                                         max_extent=p.max_extent, max_cells=p.max_cells)
        if self.limits.min_resolution > self.limits.max_resolution:
            raise ParameterError(f"parameter ~min_resolution = {self.limits.min_resolution} exceeds "
                                 f"~max_resolution = {self.limits.max_resolution}")
        fsm_config = FsmConfig(
            approach_altitude=p.approach_altitude, arrival_tolerance=p.arrival_tolerance, map_timeout=p.map_timeout,
            descent=p.descent, descent_rate=p.descent_rate, land_speed=p.land_speed,
            touchdown_margin=p.touchdown_margin, offboard_warmup=p.offboard_warmup,
            request_interval=p.request_interval, engage_on_offboard=p.engage_on_offboard,
            auto_engage=p.auto_engage, max_target_distance=p.max_target_distance,
            max_descent_map_age=descent_map_age(p.safety_radius, p.walking_speed))
        self.max_stamp_lead = p.max_stamp_lead
        self.max_stamp_age = p.max_stamp_age
        self.land_to_base = p.land_to_base
        self.home = (0.0, 0.0)   # frame_id x, y: mavros/home_position/home once it comes, the local origin until then
        self.fcu_timeout = p.fcu_timeout
        rate = p.setpoint_rate
        self.frame_id = p.frame_id
        self.pose_source = p.pose_source
        self.base_frame = p.base_frame
        # Predicted occupancy of the people tracks (beyond the paper; docs/nodes/people_tracker.md).
        self.predict = p.predict
        self.prediction_horizon = p.prediction_horizon
        self.prediction_sigma = p.prediction_sigma
        self.prediction_max_std = p.prediction_max_std
        self.person_radius = p.person_radius
        self.standing_spots = prediction.Sightings(p.standing_memory)
        self.trails = prediction.Sightings(p.trail_memory)
        self.walking_rule = prediction.WalkingRule(p.path_min_speed, p.prediction_sigma)
        self.map_timeout = fsm_config.map_timeout
        self.tracks_msg = None

        self.search = landing.LandingSearch(self.search_config)
        self.lock = threading.Lock()
        self.fsm = LandingStateMachine(fsm_config, clock=rospy.get_time)
        self.fcu = FcuStatus()
        self.last_fcu_time = None
        self.landed_state = 0
        self.pose_msg = None
        self.last_state = None
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)

        self.occupancy_pub = rospy.Publisher("occupancy_output", NumpyGrid, queue_size=1)
        self.targets_pub = rospy.Publisher("Debug_Landing_Targets", LandingTargets, queue_size=1)
        self.debug_pub = rospy.Publisher("~debug", LandingCommanderDebug, queue_size=5)
        self.markers_pub = rospy.Publisher("~markers", MarkerArray, queue_size=1)
        if self.predict:
            self.predicted_pub = rospy.Publisher("~predicted", NumpyGrid, queue_size=1)
        self.setpoint_pub = rospy.Publisher("mavros/setpoint_position/local", PoseStamped, queue_size=10)
        self.set_mode = rospy.ServiceProxy("mavros/set_mode", SetMode)
        self.mode_requests = queue.Queue(maxsize=1)
        threading.Thread(target=self._mode_worker, daemon=True).start()

        rospy.Subscriber("mavros/state", State, self.on_state, queue_size=10)
        rospy.Subscriber("mavros/extended_state", ExtendedState, self.on_extended_state, queue_size=10)
        self.home_sub = rospy.Subscriber("mavros/home_position/home", HomePosition, self.on_home, queue_size=2)
        if self.pose_source == "topic":
            rospy.Subscriber("mavros/local_position/pose", PoseStamped, self.on_pose, queue_size=10)
        self.map_sub = rospy.Subscriber("projected_map", NumpyGrid, self.on_map, queue_size=1, buff_size=2 ** 26)
        if self.predict:
            self.tracks_sub = rospy.Subscriber("tracks", Tracks, self.on_tracks, queue_size=1)
        rospy.Service("~engage", Trigger, self.on_engage)
        self.timer = rospy.Timer(rospy.Duration(1.0 / rate), self.on_tick)

    @staticmethod
    def _minimum_stride(value):
        """~minimum_stride: the authors' float (2.0) is read as the int it means, with one warning."""
        if isinstance(rospy.get_param("~minimum_stride", 1), float):
            rospy.logwarn("parameter ~minimum_stride as a float (the authors' type) is deprecated: read as the "
                          "int %d; set an int instead (a stride above 1 skips candidates, it never makes a "
                          "target less safe)", value)
        return int(value)

    def fresh_stamp(self, stamp, load_time=0.0):
        """The observation time (s) of a message stamped ``stamp`` (and ``map_load_time``), or raise
        ConversionError when a time is ahead of now or from another clock (core stamp_problem)."""
        observed_at, problem = stamp_problem(rospy.get_time(), stamp.to_sec(), self.max_stamp_lead,
                                             self.max_stamp_age, load_time)
        if problem:
            raise conversions.ConversionError(problem)
        return observed_at

    # ------------------------------------------------------------------ inputs
    @guarded()
    def on_state(self, msg):
        with self.lock:
            self.fcu = FcuStatus(connected=msg.connected, armed=msg.armed, mode=msg.mode,
                                 landed_state=self.landed_state)
            self.last_fcu_time = rospy.get_time()

    @guarded()
    def on_extended_state(self, msg):
        with self.lock:
            self.landed_state = msg.landed_state
            self.fcu = FcuStatus(self.fcu.connected, self.fcu.armed, self.fcu.mode, msg.landed_state)
            self.last_fcu_time = rospy.get_time()

    @guarded()
    def on_home(self, msg):
        p = msg.position
        if msg.header.frame_id.strip("/") not in ("", self.frame_id) or not all(map(math.isfinite, (p.x, p.y))):
            self.log(f"dropped home position on {self.home_sub.resolved_name}: frame "
                                f"'{msg.header.frame_id}' (not '{self.frame_id}') or not finite ({p.x}, {p.y})")
            return
        if self.home == (0.0, 0.0) and (p.x, p.y) != (0.0, 0.0):
            rospy.loginfo("landing_commander: home at (%.2f, %.2f) from %s", p.x, p.y, self.home_sub.resolved_name)
        self.home = (p.x, p.y)

    @guarded()
    def on_pose(self, msg):
        p, q = msg.pose.position, msg.pose.orientation
        if not all(math.isfinite(v) for v in (p.x, p.y, p.z, q.x, q.y, q.z, q.w)):
            self.log(f"dropped pose: not finite, position ({p.x}, {p.y}, {p.z})")
            return
        self.pose_msg = msg
        self.last_fcu_time = rospy.get_time()

    @guarded()
    def on_tracks(self, msg):
        try:
            self.fresh_stamp(msg.header.stamp)
            if msg.header.frame_id != self.frame_id:
                raise conversions.ConversionError(f"tracks are in frame '{msg.header.frame_id}', not '{self.frame_id}'")
            arrays = conversions.msg_to_tracks(msg)
        except conversions.ConversionError as error:
            self.log(f"dropped tracks on {self.tracks_sub.resolved_name}: {error}")
            return
        ids, state, covariance = arrays
        # For the mean paths until touchdown only the tracks that walk keep their velocity
        # (extrapolated over seconds, noise reads as a walk); the discs keep every track's.
        last_seen = np.array([t.last_seen for t in msg.tracks], dtype=float)
        last_seen = np.where(np.isfinite(last_seen), last_seen, np.inf)
        walking = self.walking_rule(ids, state, covariance, last_seen)
        self.tracks_msg = (msg.header.stamp, arrays, walking)
        stamp = msg.header.stamp.to_sec()
        walks_in_view = (last_seen <= 0.0) & (np.hypot(walking[:, 2], walking[:, 3]) > 0.0)
        with self.lock:
            self.trails.add(stamp, walking[walks_in_view, :2])
        radius = self.search_config.safety_dist

        def paths_reach(point, start, end):
            if start - stamp > self.map_timeout:
                return False   # tracks stopped (clouds stopped): the map goes stale too, and aborts
            reach = prediction.paths_reaching(walking, point, radius, start - stamp, end - stamp)
            reached = bool(reach.any())
            if reached:   # the descent aborts: say who, and remember where people stand
                who = [f"track {i} at ({x:.1f}, {y:.1f}) m, ({vx:.2f}, {vy:.2f}) m/s"
                       for i, (x, y, vx, vy) in zip(ids[reach], walking[reach])]
                standing = reach & (np.hypot(walking[:, 2], walking[:, 3]) == 0.0)
                self.standing_spots.add(stamp, walking[standing, :2])   # the fsm calls this under self.lock
                rospy.loginfo_throttle(1.0, "landing_commander: target (%.2f, %.2f) reached before touchdown (%.1f s) by %s"
                                       % (point[0], point[1], end - start, "; ".join(who)))
            return reached
        with self.lock:
            self.fsm.on_tracks(paths_reach)

    def moving_tracks(self):
        """'n of m' tracks of the latest tracks message that move (prediction.moving)."""
        if self.tracks_msg is None:
            return "no"
        walking = self.tracks_msg[2]
        speeds = np.hypot(walking[:, 2], walking[:, 3])
        return f"{int((speeds > 0.0).sum())} of {len(speeds)}"

    def predicted(self, shape, meta, origin, stamp):
        """bool mask of the cells the tracked people may reach: within prediction_horizon (widened by
        their uncertainty), along their mean paths until a touchdown (moving tracks), and around
        the spots where standing people were found at a target (``standing_memory``)."""
        with self.lock:
            spots = self.standing_spots.at(stamp.to_sec())
        mask = prediction.predicted_cells(np.column_stack([spots, np.zeros_like(spots)]), np.zeros((len(spots), 4, 4)),
                                          0.0, shape, meta.resolution, *origin, person_radius=self.person_radius,
                                          sigma=0.0)
        if self.tracks_msg is None:
            return mask
        tracks_stamp, (_ids, state, covariance), walking = self.tracks_msg
        lead = (stamp - tracks_stamp).to_sec()
        if lead > self.map_timeout:
            rospy.logwarn_throttle(5.0, f"landing_commander: tracks {lead:.1f} s older than the map: not used")
            return mask
        mask |= prediction.predicted_cells(state, covariance, self.prediction_horizon, shape, meta.resolution,
                                           *origin, lead=lead, person_radius=self.person_radius,
                                           sigma=self.prediction_sigma, max_std=self.prediction_max_std)
        # and each moving track's mean path until a descent from the approach altitude would touch down
        touchdown = self.fsm.touchdown_in(self.fsm.config.approach_altitude)
        return mask | prediction.path_cells(walking, lead, lead + touchdown, shape, meta.resolution, *origin,
                                            radius=self.person_radius)

    def trail_cells(self, shape, meta, origin, stamp):
        """bool mask of the cells within ``person_radius`` of where people were seen walking in the
        last ``trail_memory`` s."""
        with self.lock:
            points = self.trails.at(stamp.to_sec())
        return prediction.trail_cells(points, self.person_radius, shape, meta.resolution, *origin)

    def on_engage(self, _request):
        with self.lock:
            ok, message = self.fsm.engage()
        rospy.loginfo("landing_commander: engage request: %s", message)
        return TriggerResponse(success=ok, message=message)

    def current_pose(self):
        """(position (x, y, z), orientation) of the vehicle in frame_id, or None."""
        if self.pose_source == "topic":
            msg = self.pose_msg
            if msg is None:
                return None
            p = msg.pose.position
            return (p.x, p.y, p.z), msg.pose.orientation
        try:
            tf = self.tf_buffer.lookup_transform(self.frame_id, self.base_frame, rospy.Time(0))
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException) as error:
            rospy.logwarn_throttle(5.0, f"landing_commander: no pose from tf {self.frame_id} -> {self.base_frame}: {error}")
            return None
        t = tf.transform.translation
        return (t.x, t.y, t.z), tf.transform.rotation

    def grid_origin(self, meta):
        """Origin (x, y) of the grid in frame_id; raises ConversionError naming the problem."""
        if meta.frame_id in ("", self.frame_id):
            return meta.origin_x, meta.origin_y
        try:
            tf = self.tf_buffer.lookup_transform(self.frame_id, meta.frame_id, rospy.Time(0))
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException) as error:
            raise conversions.ConversionError(
                f"cannot transform grid frame '{meta.frame_id}' to '{self.frame_id}': {error}") from error
        q = tf.transform.rotation
        if abs(q.x) > 1e-6 or abs(q.y) > 1e-6 or abs(q.z) > 1e-6:
            raise conversions.ConversionError(
                f"grid frame '{meta.frame_id}' is rotated relative to '{self.frame_id}'; only translations are supported")
        return meta.origin_x + tf.transform.translation.x, meta.origin_y + tf.transform.translation.y

    # ------------------------------------------------------------------ map update
    def accept_map(self, msg):
        """(grid, meta, origin (x, y) in frame_id, observation time) of a map, or raise
        ConversionError: its stamps first (before any tf lookup), then its size (before touching the
        data), its content, its frame and its position."""
        info = msg.info
        observed_at = self.fresh_stamp(msg.header.stamp, info.map_load_time.to_sec())
        problem = landing.grid_size_problem(info.width, info.height, info.resolution, self.limits)
        if problem:
            raise conversions.ConversionError(problem)
        grid, meta = conversions.grid_to_array(msg)
        origin = self.grid_origin(meta)
        problem = landing.grid_origin_problem(*origin, info.width, info.height, meta.resolution, self.limits)
        if problem:
            raise conversions.ConversionError(problem)
        return grid, meta, origin, observed_at

    @guarded()
    def on_map(self, msg):
        t0 = time.perf_counter()
        try:
            grid, meta, (origin_x, origin_y), observed_at = self.accept_map(msg)
        except conversions.ConversionError as error:
            self.log(f"dropped map on {self.map_sub.resolved_name}: {error}")
            return
        cells = trails = None
        if self.predict:
            cells = self.predicted(grid.shape, meta, (origin_x, origin_y), msg.header.stamp)
            trails = self.trail_cells(grid.shape, meta, (origin_x, origin_y), msg.header.stamp)
            mask = np.where(cells, np.int8(100), np.where(trails, np.int8(TRAIL), np.int8(0)))
            self.predicted_pub.publish(NumpyGrid(header=msg.header, info=msg.info, data=mask.ravel().view(_NumpyData)))
        t1 = time.perf_counter()
        pose = self.current_pose()
        ref = self.home if self.land_to_base or pose is None else pose[0][:2]
        result = self.search.update(grid, meta.resolution, origin_x, origin_y, *ref, predicted=cells, avoided=trails)
        if result.avoided:
            cells = cells | trails
        elif trails is not None and trails.any():
            rospy.loginfo_throttle(LOG_PERIOD, "landing_commander: every candidate lies on a trail of the last %.0f s "
                                   "(~trail_memory): trails not avoided" % self.trails.memory)
        if pose is not None:
            far = sum(not self.fsm.within_reach(target, pose[0]) for target in result.targets)
            if far:
                rospy.loginfo_throttle(LOG_PERIOD, "landing_commander: %d of %d targets lie farther than "
                                       "~max_target_distance = %.1f m from the vehicle: not candidates"
                                       % (far, len(result.targets), self.fsm.config.max_target_distance))
        with self.lock:
            # observed_at: the older of header.stamp and map_load_time (the temporal octomap's newest observation)
            self.fsm.on_map(result.targets, result.is_free, result.unobstructed, observed_at, result.seen_afresh)
        self.on_tick(None)  # re-validate (retarget, abort) on this map at once, not at the next tick
        with self.lock:
            active, state, reason = self.fsm.target, self.fsm.state, self.fsm.reason
        if active is not None and not result.is_free(*active):
            active = None   # aborting from a target this map holds unsafe: not shown as a target
        t2 = time.perf_counter()
        self.publish_outputs(msg, grid, meta, (origin_x, origin_y), result, active, cells)
        t3 = time.perf_counter()
        debug = LandingCommanderDebug(
            convert_ms=(t1 - t0) * 1e3, output_ms=(t3 - t2) * 1e3, map_width=grid.shape[1], map_height=grid.shape[0],
            map_area=grid.size * meta.resolution ** 2, stride=result.stride, candidates=result.candidates,
            state=state, reason=reason, **result.timings)
        debug.header = msg.header
        self.debug_pub.publish(debug)

    def publish_outputs(self, msg, grid, meta, origin, result, active, predicted):
        active_cell = None if active is None else replace(meta, origin_x=origin[0], origin_y=origin[1]).world_to_cell(*active)
        out = landing.occupancy_output(grid, result, self.search_config.occupied_threshold, active_cell, predicted)
        targets = LandingTargets(header=msg.header, active_index=-1)
        targets.header.frame_id = self.frame_id
        for (x, y), d, c in zip(result.targets, result.distances, result.clearances):
            targets.targets.append(LandingTarget(x=x, y=y, distance=d, clearance=c))
        if active is not None:
            same_cell = 0.5 * meta.resolution
            matches = [i for i, t in enumerate(targets.targets)
                       if abs(t.x - active[0]) < same_cell and abs(t.y - active[1]) < same_cell]
            if matches:
                targets.active_index = matches[0]
            else:
                targets.targets.append(LandingTarget(x=active[0], y=active[1], distance=math.nan, clearance=math.nan))
                targets.active_index = len(targets.targets) - 1
        self.occupancy_pub.publish(NumpyGrid(header=msg.header, info=msg.info, data=out.ravel().view(_NumpyData)))
        self.targets_pub.publish(targets)
        if self.markers_pub.get_num_connections():  # thousands of points: built only for a viewer
            self.markers_pub.publish(self.markers(msg.header.stamp, result, active))

    def markers(self, stamp, result, active):
        def marker(ns, kind, color):
            m = Marker(ns=ns, id=0, type=kind, action=Marker.ADD)
            m.header.frame_id, m.header.stamp = self.frame_id, stamp
            m.pose.orientation.w = 1.0
            m.color.r, m.color.g, m.color.b, m.color.a = color
            return m
        candidates = marker("candidates", Marker.POINTS, (0.1, 0.9, 0.2, 0.6))
        candidates.scale.x = candidates.scale.y = 0.5 * result.resolution
        step = max(1, math.ceil(result.candidates / MARKER_CANDIDATES))
        candidates.points = [Point(x=x, y=y, z=0.05) for x, y in result.index.points[::step].tolist()]
        ranked = marker("targets", Marker.POINTS, (1.0, 0.9, 0.1, 1.0))
        ranked.scale.x = ranked.scale.y = max(0.5, result.resolution)
        ranked.points = [Point(x=x, y=y, z=0.07) for x, y in result.targets.tolist()]
        target = marker("active_target", Marker.SPHERE, (1.0, 0.1, 0.1, 1.0))
        circle = marker("safety_circle", Marker.LINE_STRIP, (1.0, 0.6, 0.0, 1.0))
        circle.scale.x = 0.1
        if active is None:
            target.action = circle.action = Marker.DELETE
        else:
            target.pose.position = Point(x=active[0], y=active[1], z=0.1)
            target.scale.x = target.scale.y = target.scale.z = 0.8
            angles = np.linspace(0.0, 2.0 * math.pi, 49)
            r = self.search_config.safety_dist
            circle.points = [Point(x=active[0] + r * math.cos(a), y=active[1] + r * math.sin(a), z=0.05) for a in angles]
        return MarkerArray(markers=[candidates, ranked, target, circle])

    # ------------------------------------------------------------------ control tick
    @guarded()
    def on_tick(self, _event):
        pose = self.current_pose()
        with self.lock:
            fcu = self.fcu
            if self.last_fcu_time is None or rospy.get_time() - self.last_fcu_time > self.fcu_timeout:
                fcu = replace(fcu, connected=False)  # nothing from the FCU: the link is down
            command = self.fsm.step(fcu, pose[0] if pose else None)
            state, reason = self.fsm.state, self.fsm.reason
        if (state, reason) != self.last_state:
            target = "" if self.fsm.target is None else " target (%.2f, %.2f)" % self.fsm.target
            tracks = "" if not self.predict else f", {self.moving_tracks()} moving tracks"
            rospy.loginfo("landing_commander: state %s (%s)%s%s", state, reason, target, tracks)
            self.last_state = (state, reason)
        if command.setpoint is not None:
            setpoint = PoseStamped()
            setpoint.header.stamp = rospy.Time.now()
            setpoint.header.frame_id = self.frame_id
            setpoint.pose.position = Point(*command.setpoint)
            setpoint.pose.orientation = pose[1]
            self.setpoint_pub.publish(setpoint)
        if command.mode is not None:
            try:
                self.mode_requests.put_nowait(command.mode)
            except queue.Full:
                rospy.logwarn("landing_commander: set_mode %s not sent: the previous request is still pending",
                              command.mode)

    def _mode_worker(self):
        while not rospy.is_shutdown():
            mode = self.mode_requests.get()
            try:
                response = self.set_mode(base_mode=0, custom_mode=mode)
                rospy.loginfo("landing_commander: set_mode %s: mode_sent=%s", mode, response.mode_sent)
            except (rospy.ServiceException, rospy.ROSException) as error:
                rospy.logerr("landing_commander: set_mode %s failed: %s", mode, error)
