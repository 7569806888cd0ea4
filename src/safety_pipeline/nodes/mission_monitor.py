"""mission_monitor: ends a simulated mission and records what the evaluator does not (docs/nodes/mission_monitor.md).

Collects each pipeline module's processing time from its ``~debug`` topic, optionally injects a
fault (``~fault``: ``stop_map`` kills the map node when the commander first descends,
``freeze_bridge`` stops the MAVROS bridge's process for ``~freeze_duration`` s when the commander
first approaches: the link is cut both ways; ``kill_detector`` kills the point cloud generator when
the commander first engages (HOLD, APPROACH or DESCEND), and records when its respawned process
publishes again), sends an intruder walker onto the landing commander's active target (core
``Intrusion``; with ``~intrude_timing: touchdown`` at the speed that brings it there at touchdown)
and measures the commander's reaction, paces ``~paced_walker`` to reach ``~paced_goal`` at
touchdown, records which people (ground truth) came into the camera's image while the vehicle
flew (core ``PeopleInView``), and ends the mission ``~linger`` s after touchdown or at ``~max_duration`` (sim time):
it writes its summary JSON, and beside it (``.npz``) the last ``occupancy_output`` before the
(last) descent with the ground-truth people of that moment (for the mission figure), and shuts
down; launched ``required``, it takes the whole launch down with it.
"""
import json
import math
import os
import signal
import xmlrpc.client

import numpy as np
import rosgraph
import rosnode
import rospkg
import rospy
from geometry_msgs.msg import PoseStamped
from mavros_msgs.msg import ExtendedState
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import CameraInfo
from rospy.numpy_msg import numpy_msg
from std_msgs.msg import String

from safety_pipeline import conversions
from safety_pipeline.core.geometry import transform
from safety_pipeline.core.landing_fsm import PREDICTED_INTRUSION
from safety_pipeline.msg import (LandingCommanderDebug, LandingTargets, People, Person, PointCloudGeneratorDebug,
                                 TemporalOctomapDebug)
from safety_pipeline.nodes.params import Param, ParameterError, read_params
from safety_pipeline.sim.camera import optical_pose
from safety_pipeline.tools.monitor import (Intrusion, MissionEnd, ModuleTimings, PeopleInView, near_cells,
                                           time_to_touchdown, touchdown_speed)

# Injected faults and the commander states whose first appearance triggers each.
FAULTS = {"": (), "stop_map": ("DESCEND",), "freeze_bridge": ("APPROACH",),
          "kill_detector": ("HOLD", "APPROACH", "DESCEND")}
AIRBORNE = 1.0    # m above the ground from which what the camera sees counts as seen in flight
KILL_GRACE = 1.0  # s after a kill within which the killed process's last messages may still arrive
MODULES = (("point_cloud_generator", "point_cloud_generator/debug", PointCloudGeneratorDebug),
           ("temporal_octomap", "temporal_octomap/debug", TemporalOctomapDebug),
           ("landing_commander", "landing_commander/debug", LandingCommanderDebug))

_NODE = dict(valid=lambda v: v != "", expectation="a node name")
PARAMS = (
    Param("summary_path", "mission_monitor.json", str, "JSON file, relative to ROS_HOME", lambda v: v != "",
          "a file name"),
    Param("max_duration", 300.0, float, "s of sim time after which the mission ends (timeout)", lambda v: v > 0,
          "> 0 s"),
    Param("linger", 1.0, float, "s of sim time after touchdown before the mission ends", lambda v: v >= 0, ">= 0 s"),
    Param("intruder", "", str, "walker sent onto the active target; empty: none"),
    Param("intrude_on", "DESCEND", str, "the commander state that sends the intruder",
          lambda v: v in ("APPROACH", "DESCEND"), "APPROACH or DESCEND"),
    Param("intrude_timing", "now", str, "`now`: the intruder walks at its own speed; `touchdown`: at the speed "
          "(0.3-2.0 m/s) that brings it onto the target as the vehicle touches down, updated as the vehicle goes "
          "(rest of the approach at `approach_speed`, then altitude / `land_speed`; from "
          "`mavros/local_position/pose`), so it enters the safety radius in the descent's last seconds",
          lambda v: v in ("now", "touchdown"), "now or touchdown"),
    Param("land_speed", 0.7, float, "m/s, the vehicle's AUTO.LAND speed", lambda v: v > 0, "> 0 m/s"),
    Param("approach_speed", 3.0, float, "m/s, the mean speed of the rest of an approach", lambda v: v > 0,
          "> 0 m/s"),
    Param("paced_walker", "", str, "a walker paced to reach `paced_goal` at touchdown (above); empty: none"),
    Param("paced_goal", [0.0, 0.0], list, "[x, y] m the paced walker walks to (its own waypoint)",
          lambda v: len(v) == 2 and all(isinstance(c, (int, float)) and math.isfinite(c) for c in v),
          "[x, y] of finite numbers"),
    Param("safety_radius", 2.0, float, "m, the radius the intruder is sent into", lambda v: v > 0, "> 0 m"),
    Param("fault", "", str, "the injected fault: empty (none), `stop_map`, `freeze_bridge` or `kill_detector`",
          lambda v: v in FAULTS, "'', stop_map, freeze_bridge or kill_detector"),
    Param("map_node", "/temporal_octomap", str, "the node `stop_map` kills", **_NODE),
    Param("detector_node", "/point_cloud_generator", str, "the node `kill_detector` kills", **_NODE),
    Param("bridge_node", "/mavros", str, "the node `freeze_bridge` stops", **_NODE),
    Param("freeze_duration", 3.0, float, "s the bridge stays stopped (`freeze_bridge`)", lambda v: 0 < v <= 60,
          "in (0, 60] s"),
)


class MissionMonitor:
    def __init__(self):
        p = read_params(PARAMS)
        self.summary_path = os.path.join(rospkg.get_ros_home(), os.path.expanduser(p.summary_path))
        try:
            os.makedirs(os.path.dirname(self.summary_path), exist_ok=True)
        except OSError as error:
            raise ParameterError(f"parameter ~summary_path = {p.summary_path!r}: cannot create its folder: {error}")
        max_duration, linger, walker, trigger, radius = p.max_duration, p.linger, p.intruder, p.intrude_on, \
            p.safety_radius
        self.intrude_timing = p.intrude_timing
        self.land_speed = p.land_speed
        self.approach_speed = p.approach_speed
        self.paced_walker = p.paced_walker
        self.paced_goal = tuple(p.paced_goal)
        self.paced_position = None  # the paced walker's latest position
        self.sent_speed = {}        # walker -> the speed it was last sent at (0: its own)
        self.active = None          # the commander's active target (x, y) of its latest update
        self.fault = p.fault
        self.map_node = p.map_node
        self.detector_node = p.detector_node
        self.bridge_node = p.bridge_node
        self.freeze_duration = p.freeze_duration
        self.fault_time = None
        self.fault_end = None
        self.frozen_pid = None
        self.end = MissionEnd(max_duration, linger)
        self.timings = ModuleTimings()
        self.intrusion = Intrusion(walker, trigger, radius) if walker else None
        self.targets = None
        self.states = []         # (t, state, reason) on every change of the commander's state or reason
        self.mission_status = []
        self.done = False
        self.grid = None         # (array, GridMeta) of the last occupancy_output before the descent
        self.predicted = None    # (array, GridMeta) of the commander's latest predicted cells (with predict)
        self.people = np.zeros((0, 2))
        self.vehicle = None      # the vehicle's (x, y, z) in the local frame
        self.T_map_base = None   # and its pose (4x4)
        self.camera = None       # (K, width, height) of the left camera
        self.in_view = PeopleInView()
        self.bad_grids = 0
        self.goal_pub = rospy.Publisher("sim/walker_goal", Person, queue_size=1, latch=True)
        for module, topic, kind in MODULES:
            rospy.Subscriber(topic, kind, self.on_debug, callback_args=module, queue_size=50)
        rospy.Subscriber("Debug_Landing_Targets", LandingTargets, self.on_targets, queue_size=5)
        rospy.Subscriber("sim/people", People, self.on_people, queue_size=5)
        for topic in ("occupancy_output", "landing_commander/predicted"):
            rospy.Subscriber(topic, numpy_msg(OccupancyGrid), self.on_grid, callback_args=topic, queue_size=1,
                             buff_size=2 ** 26)
        rospy.Subscriber("mavros/extended_state", ExtendedState, self.on_extended_state, queue_size=10)
        rospy.Subscriber("mavros/local_position/pose", PoseStamped, self.on_pose, queue_size=1)
        rospy.Subscriber("stereo/left/camera_info", CameraInfo, self.on_camera_info, queue_size=1)
        rospy.Subscriber("mission_driver/status", String, self.on_status, queue_size=10)
        rospy.on_shutdown(lambda: self.finish("shutdown"))
        self.timer = rospy.Timer(rospy.Duration(0.1), self.on_tick)
        rospy.loginfo("mission_monitor: summary %s, at most %.0f s%s", self.summary_path, max_duration,
                      f", intruder {walker!r} on {trigger}" if walker else "")

    def on_debug(self, msg, module):
        self.timings.add(module, msg.total_ms)
        if module == "point_cloud_generator":  # where a pair's time goes: the network, and the pair's age
            self.timings.add("detector_network", msg.detect_ms)
            self.timings.add("detector_pair_age", 1000 * (rospy.get_time() - msg.header.stamp.to_sec()))
        # The respawned detector's first message: one the killed process still had on its way (stamped
        # before the kill, or just after) is not it; a new process needs seconds to start.
        if module == "point_cloud_generator" and self.fault == "kill_detector" and self.fault_time is not None \
                and self.fault_end is None and msg.header.stamp.to_sec() > self.fault_time + KILL_GRACE:
            self.fault_end = rospy.get_time()
            rospy.logwarn("mission_monitor: fault kill_detector: %s publishes again after %.1f s", self.detector_node,
                          self.fault_end - self.fault_time)
        if module == "landing_commander":
            self.on_commander(msg)

    def inject_fault(self):
        self.fault_time = rospy.get_time()
        if self.fault in ("stop_map", "kill_detector"):
            node = self.map_node if self.fault == "stop_map" else self.detector_node
            killed, failed = rosnode.kill_nodes([node])
            rospy.logwarn("mission_monitor: fault %s: killed %s%s", self.fault, killed,
                          f" (failed: {failed})" if failed else "")
            return
        try:
            uri = rosnode.get_api_uri(rosgraph.Master(rospy.get_name()), self.bridge_node)
            pid = xmlrpc.client.ServerProxy(uri).getPid(rospy.get_name())[2]
            os.kill(pid, signal.SIGSTOP)
            self.frozen_pid = pid
        except (OSError, TypeError, rosnode.ROSNodeIOException, xmlrpc.client.Error) as error:
            rospy.logerr("mission_monitor: fault freeze_bridge: cannot stop %s: %s", self.bridge_node, error)
            return
        rospy.logwarn("mission_monitor: fault freeze_bridge: %s (pid %d) stopped for %.1f s", self.bridge_node, pid,
                      self.freeze_duration)

        rospy.Timer(rospy.Duration(self.freeze_duration), lambda _event: self.resume_bridge(), oneshot=True)

    def resume_bridge(self):
        if self.frozen_pid is None:
            return
        os.kill(self.frozen_pid, signal.SIGCONT)
        self.frozen_pid = None
        self.fault_end = rospy.get_time()
        rospy.logwarn("mission_monitor: fault freeze_bridge: %s resumed", self.bridge_node)

    def on_targets(self, msg):
        self.targets = msg

    def on_commander(self, msg):
        if self.fault and self.fault_time is None and msg.state in FAULTS[self.fault]:
            self.inject_fault()
        if not self.states or self.states[-1][1:] != (msg.state, msg.reason):
            self.states.append((rospy.get_time(), msg.state, msg.reason))
        targets = self.targets
        if targets is not None and targets.header.stamp == msg.header.stamp:
            ok = 0 <= targets.active_index < len(targets.targets)
            self.active = (targets.targets[targets.active_index].x, targets.targets[targets.active_index].y) if ok else None
        active = self.active   # when the targets of this map have not arrived: the last
        self.pace(msg.state, active)
        if self.intrusion is None:
            return
        predicted, radius = self.predicted, self.intrusion.safety_radius
        # The commander's prediction gave the goal up: its predicted cells reach it, or its
        # predicted paths until touchdown did (the reason it gives).
        near = None if predicted is None else \
            lambda point: PREDICTED_INTRUSION in msg.reason or near_cells(*predicted, point, radius)
        goal = self.intrusion.on_commander(rospy.get_time(), msg.state, active, near)  # when it reacted
        intrusion = self.intrusion
        timed = self.intrude_timing == "touchdown" and intrusion.position is not None and self.vehicle is not None
        if goal is not None:
            speed = self.timed_speed(intrusion.position, goal, active, msg.state) if timed and goal != intrusion.start \
                else None
            self.send(intrusion.walker, goal, msg.state, speed)
        elif timed and intrusion.goal is not None and intrusion.intrusion_time is None and not intrusion.preempted \
                and msg.state in ("APPROACH", "DESCEND") and active is not None \
                and math.dist(active, intrusion.goal) < 0.5:
            # The walker on its way to the target: its speed follows the vehicle's progress.
            speed = self.timed_speed(intrusion.position, intrusion.goal, active, msg.state)
            if abs(speed - self.sent_speed.get(intrusion.walker, -1.0)) > 0.05:
                self.send(intrusion.walker, intrusion.goal, msg.state, speed)

    def pace(self, state, active):
        """The paced walker walks on to paced_goal at the speed that brings it there as the vehicle
        touches down on its active target, whichever that is."""
        walker = self.paced_position
        if walker is None or self.vehicle is None or active is None or state not in ("APPROACH", "DESCEND") \
                or math.dist(walker, self.paced_goal) < 0.5:
            return
        speed = self.timed_speed(walker, self.paced_goal, active, state)
        if abs(speed - self.sent_speed.get(self.paced_walker, -1.0)) > 0.05:
            self.send(self.paced_walker, self.paced_goal, state, speed)

    def timed_speed(self, walker, goal, target, state):
        """m/s for a walker at ``walker`` to reach ``goal`` as the vehicle touches down on ``target``."""
        time_left = time_to_touchdown(self.vehicle, target or goal, state == "APPROACH", self.approach_speed,
                                      self.land_speed)
        return touchdown_speed(walker, goal, time_left)

    def send(self, name, goal, state, speed):
        """Send walker ``name`` to ``goal``, at ``speed`` (m/s) or None: its own."""
        person = Person(name=name)
        person.position.x, person.position.y = goal
        person.velocity.x = speed or 0.0
        self.sent_speed[name] = speed or 0.0
        self.goal_pub.publish(person)
        rospy.loginfo("mission_monitor: %s sent to (%.2f, %.2f) in %s%s", name, goal[0], goal[1],
                      state, f" at {speed:.2f} m/s" if speed else "")

    def _descending(self):
        return bool(self.states) and self.states[-1][1] in ("DESCEND", "LANDED")

    def on_grid(self, msg, kind):
        if kind == "occupancy_output" and self._descending():
            return
        try:
            grid = conversions.grid_to_array(msg)
        except conversions.ConversionError as error:
            self.bad_grids += 1
            rospy.logerr_throttle(5.0, f"mission_monitor: dropped a grid on {kind}: {error}")
            return
        if kind == "occupancy_output":
            self.grid = grid
        else:
            self.predicted = grid

    def on_camera_info(self, msg):
        self.camera = (np.reshape(msg.K, (3, 3)), msg.width, msg.height)

    def on_people(self, msg):
        if self.camera is not None and self.T_map_base is not None and self.vehicle[2] >= AIRBORNE:
            # the camera's mount is a few centimetres off base_link: left out
            self.in_view.update([p.name for p in msg.people], [(p.position.x, p.position.y) for p in msg.people],
                                optical_pose(self.T_map_base, (0.0, 0.0, 0.0)), *self.camera)
        if not self._descending():
            self.people = np.array([(p.position.x, p.position.y) for p in msg.people]).reshape(-1, 2)
        for person in msg.people:
            position = (person.position.x, person.position.y)
            if person.name == self.paced_walker:
                self.paced_position = position
            if self.intrusion is not None and person.name == self.intrusion.walker:
                self.intrusion.on_walker(msg.header.stamp.to_sec(), position)

    def on_pose(self, msg):
        p, q = msg.pose.position, msg.pose.orientation
        self.vehicle = (p.x, p.y, p.z)
        try:
            self.T_map_base = transform(self.vehicle, (q.x, q.y, q.z, q.w))
        except ValueError as error:   # a zero quaternion: the last good pose stays
            rospy.logerr_throttle(5.0, f"mission_monitor: a pose with an orientation that is no rotation ({error}) "
                                       "ignored for the camera's view: publish a unit quaternion")

    def on_extended_state(self, msg):
        self.end.on_landed_state(rospy.get_time(), msg.landed_state)

    def on_status(self, msg):
        self.mission_status.append((rospy.get_time(), msg.data))

    def on_tick(self, _event):
        reason = self.end.reason(rospy.get_time())
        if reason is not None:
            self.finish(reason)
            rospy.signal_shutdown(f"mission over: {reason}")

    def finish(self, reason):
        if self.done:
            return
        self.done = True
        self.resume_bridge()   # never leave a stopped process behind
        summary = {"end": reason, "end_time": rospy.get_time(), "touchdown_time": self.end.touchdown_time,
                   "timings": self.timings.summary(),
                   "commander_states": [{"t": t, "state": s, "reason": r} for t, s, r in self.states],
                   "mission_status": [{"t": t, "status": s} for t, s in self.mission_status],
                   "intrusion": self.intrusion.summary() if self.intrusion else None,
                   "bad_grids": self.bad_grids, **self.in_view.summary(),
                   "fault": {"kind": self.fault, "time": self.fault_time, "end": self.fault_end}
                   if self.fault else None}
        with open(self.summary_path, "w") as out:
            json.dump(summary, out, indent=1)
        if self.grid is not None:
            grid, meta = self.grid
            np.savez_compressed(os.path.splitext(self.summary_path)[0] + ".npz", grid=grid, people=self.people,
                                resolution=meta.resolution, origin=(meta.origin_x, meta.origin_y))
        rospy.loginfo("mission_monitor: mission over (%s), summary written to %s", reason, self.summary_path)
