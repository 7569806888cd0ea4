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
from safety_pipeline.nodes.params import Alias, ParameterError, finite, get_param, ignore_params

NumpyGrid = numpy_msg(OccupancyGrid)
# Candidate cells drawn in ~markers at most (evenly thinned beyond), so that building and
# serialising the marker stays a few ms on large maps.
MARKER_CANDIDATES = 5000
LOG_PERIOD = 5.0   # s between two error lines of the same kind


AUTHORS_NO_EFFECT = {
    "debug": "the authors' console output switch; timings go to ~debug, states to the log",
    "show_occupancy_map": "the authors' switch for occupancy_output, which is always published",
    "mark_safety_area": "the authors' switch for the safety-area marker; ~markers always draws it (safety_circle)",
    "safety_area": "the authors' marker topic name; the safety circle is in ~markers, namespace safety_circle",
}


class _NumpyData(np.ndarray):
    """Grid data for a numpy_msg publisher: Debian's generated serialize_numpy still calls
    ndarray.tostring(), which numpy 2 removed; this view offers it as tobytes()."""

    tostring = np.ndarray.tobytes


class LandingCommander:
    def __init__(self):
        positive = (finite(lambda v: v > 0), "finite, > 0")
        nonneg = (finite(lambda v: v >= 0), "finite, >= 0")
        self.log = ThrottledLog("landing_commander: ", LOG_PERIOD)
        ignore_params(AUTHORS_NO_EFFECT)
        self.search_config = landing.SearchConfig(
            safety_dist=get_param("safety_dist", 2.0, float, finite(lambda v: 0 < v <= 50), "in (0, 50] m"),
            safety_mode=get_param("safety_mode", "kernel", str, lambda v: v in landing.SAFETY_MODES,
                                  "one of " + ", ".join(landing.SAFETY_MODES)),
            occupied_threshold=get_param("occupied_threshold", 50, int, lambda v: 1 <= v <= 100, "in 1..100"),
            unknown_is_free=get_param("unknown_is_free", False, bool),
            selection=get_param("selection", "nearest", str, lambda v: v in landing.SELECTIONS,
                                "one of " + ", ".join(landing.SELECTIONS)),
            max_targets=get_param("max_targets", 20, int, lambda v: v >= 1, ">= 1"),
            score_clearance_weight=get_param("score_clearance_weight", 2.0, float, *nonneg),
            score_clearance_goal=get_param("score_clearance_goal", 4.0, float, finite(lambda v: 0 < v <= 50),
                                           "in (0, 50] m"),
            score_pool=get_param("score_pool", 64, int, lambda v: v >= 1, ">= 1"),
            dynamic_stride=get_param("dynamic_stride", False, bool),
            stride_coef=get_param("stride_coef", 0.02, float, *positive),
            target_proc_time=get_param("target_proc_time", 20.0, float, *positive),
            minimum_stride=self._minimum_stride(),
            selection_margin=get_param("selection_margin", 0.5, float, finite(lambda v: 0 <= v <= 10), "in [0, 10] m"),
            max_candidates=get_param("max_candidates", 1_000_000, int, lambda v: v >= 1, ">= 1"))
        self.limits = landing.GridLimits(
            min_resolution=get_param("min_resolution", 0.05, float, *positive),
            max_resolution=get_param("max_resolution", 10.0, float, *positive),
            max_extent=get_param("max_extent", 5000.0, float, *positive),
            max_cells=get_param("max_cells", 9_000_000, int, lambda v: v >= 1, ">= 1"))
        if self.limits.min_resolution > self.limits.max_resolution:
            raise ParameterError(f"parameter ~min_resolution = {self.limits.min_resolution} exceeds "
                                 f"~max_resolution = {self.limits.max_resolution}")
        fsm_config = FsmConfig(
            approach_altitude=get_param("approach_altitude", 10.0, float, *positive),
            arrival_tolerance=get_param("arrival_tolerance", 0.3, float, *positive),
            map_timeout=get_param("map_timeout", 3.0, float, *positive),
            descent=get_param("descent", "auto_land", str, lambda v: v in DESCENTS, "one of " + ", ".join(DESCENTS)),
            descent_rate=get_param("descent_rate", 1.0, float, *positive),
            land_speed=get_param("land_speed", 0.7, float, *positive),
            touchdown_margin=get_param("touchdown_margin", 2.0, float, *nonneg),
            offboard_warmup=get_param("offboard_warmup", 1.0, float, finite(lambda v: v >= 1.0),
                                      ">= 1.0 (PX4 wants the stream for 1 s before OFFBOARD)"),
            request_interval=get_param("request_interval", 1.0, float, *positive),
            engage_on_offboard=get_param("engage_on_offboard", True, bool),
            auto_engage=get_param("auto_engage", False, bool),
            max_target_distance=get_param("max_target_distance", 100.0, float, *positive),
            max_descent_map_age=descent_map_age(self.search_config.safety_dist,
                                                get_param("walking_speed", 1.5, float, *positive)))
        self.max_stamp_lead = get_param("max_stamp_lead", 0.5, float, *nonneg)
        self.max_stamp_age = get_param("max_stamp_age", 60.0, float, *positive)
        self.land_to_base = get_param("land_to_base", False, bool)
        self.home = (0.0, 0.0)   # frame_id x, y: mavros/home_position/home once it comes, the local origin until then
        self.fcu_timeout = get_param("fcu_timeout", 1.5, float, *positive)
        rate = get_param("setpoint_rate", 30.0, float, finite(lambda v: 20.0 <= v <= 200.0), "in 20..200 Hz")
        self.frame_id = get_param("frame_id", "map", str, lambda v: len(v) > 0, "a non-empty frame name")
        self.pose_source = get_param("pose_source", "topic", str, lambda v: v in ("topic", "tf"), "topic or tf")
        self.base_frame = get_param("base_frame", "base_link", str, lambda v: len(v) > 0, "a non-empty frame name",
                                    aliases=(Alias("robot_frame", note="the authors' name"),))
        # Predicted occupancy of the people tracks (beyond the paper; docs/nodes/people_tracker.md).
        self.predict = get_param("predict", False, bool)
        self.prediction_horizon = get_param("prediction_horizon", 3.0, float, *positive)
        self.prediction_sigma = get_param("prediction_sigma", 2.0, float, *nonneg)
        self.prediction_max_std = get_param("prediction_max_std", 0.5, float, *positive)
        self.person_radius = get_param("person_radius", 0.4, float, *nonneg)
        self.path_min_speed = get_param("path_min_speed", 0.5, float, *nonneg)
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
    def _minimum_stride():
        """~minimum_stride: the authors' float (2.0) is read as the int it means, with one warning."""
        value = int(get_param("minimum_stride", 1, float, finite(lambda v: v >= 1 and v.is_integer()),
                              "a whole number >= 1"))
        if isinstance(rospy.get_param("~minimum_stride", 1), float):
            rospy.logwarn("parameter ~minimum_stride as a float (the authors' type) is deprecated: read as the "
                          "int %d; set an int instead (a stride above 1 skips candidates, it never makes a "
                          "target less safe)", value)
        return value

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
        walking = prediction.moving(state, covariance, self.path_min_speed, self.prediction_sigma)
        self.tracks_msg = (msg.header.stamp, arrays, walking)
        stamp = msg.header.stamp.to_sec()
        radius = self.search_config.safety_dist

        def paths_reach(point, start, end):
            if start - stamp > self.map_timeout:
                return False   # tracks stopped (clouds stopped): the map goes stale too, and aborts
            reach = prediction.paths_reaching(walking, point, radius, start - stamp, end - stamp)
            reached = bool(reach.any())
            if reached:   # the descent aborts: say who
                who = [f"track {i} at ({x:.1f}, {y:.1f}) m, ({vx:.2f}, {vy:.2f}) m/s"
                       for i, (x, y, vx, vy) in zip(ids[reach], walking[reach])]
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
        their uncertainty), and along their mean paths until a touchdown (moving tracks)."""
        if self.tracks_msg is None:
            return np.zeros(shape, bool)
        tracks_stamp, (_ids, state, covariance), walking = self.tracks_msg
        lead = (stamp - tracks_stamp).to_sec()
        if lead > self.map_timeout:
            rospy.logwarn_throttle(5.0, f"landing_commander: tracks {lead:.1f} s older than the map: not used")
            return np.zeros(shape, bool)
        discs = prediction.predicted_cells(state, covariance, self.prediction_horizon, shape, meta.resolution,
                                         *origin, lead=lead, person_radius=self.person_radius,
                                         sigma=self.prediction_sigma, max_std=self.prediction_max_std)
        # and each moving track's mean path until a descent from the approach altitude would touch down
        touchdown = self.fsm.touchdown_in(self.fsm.config.approach_altitude)
        return discs | prediction.path_cells(walking, lead, lead + touchdown, shape, meta.resolution, *origin,
                                           radius=self.person_radius)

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
        cells = None
        if self.predict:
            cells = self.predicted(grid.shape, meta, (origin_x, origin_y), msg.header.stamp)
            mask = np.where(cells, np.int8(100), np.int8(0))
            self.predicted_pub.publish(NumpyGrid(header=msg.header, info=msg.info, data=mask.ravel().view(_NumpyData)))
        t1 = time.perf_counter()
        pose = self.current_pose()
        ref = self.home if self.land_to_base or pose is None else pose[0][:2]
        result = self.search.update(grid, meta.resolution, origin_x, origin_y, *ref, predicted=cells)
        if cells is not None:
            grid = np.where(cells, np.int8(landing.OUTPUT_INFLATED), grid)   # shown as inflated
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
        self.publish_outputs(msg, grid, meta, (origin_x, origin_y), result, active)
        t3 = time.perf_counter()
        debug = LandingCommanderDebug(
            convert_ms=(t1 - t0) * 1e3, output_ms=(t3 - t2) * 1e3, map_width=grid.shape[1], map_height=grid.shape[0],
            map_area=grid.size * meta.resolution ** 2, stride=result.stride, candidates=result.candidates,
            state=state, reason=reason, **result.timings)
        debug.header = msg.header
        self.debug_pub.publish(debug)

    def publish_outputs(self, msg, grid, meta, origin, result, active):
        active_cell = None if active is None else replace(meta, origin_x=origin[0], origin_y=origin[1]).world_to_cell(*active)
        out = landing.occupancy_output(grid, result, self.search_config.occupied_threshold, active_cell)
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
