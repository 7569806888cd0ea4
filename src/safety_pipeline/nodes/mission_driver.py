"""mission_driver: flies a scenario's mission through /mavros only (take-off, survey, engage).

The plan (``safety_pipeline.sim.mission``) is ROS-free; this node feeds it the MAVROS state,
streams its setpoints at ``~setpoint_rate`` and makes its requests (set_mode, arming, the landing
commander's engage) on a worker thread, so that a slow service never stalls the stream.
"""
import queue
import threading

import rospy
from geometry_msgs.msg import PoseStamped
from mavros_msgs.msg import ExtendedState, State
from mavros_msgs.srv import CommandBool, SetMode
from std_msgs.msg import String
from std_srvs.srv import Trigger

from safety_pipeline.nodes.params import Alias, Param, ParameterError, read_params
from safety_pipeline.sim.mission import MissionError, MissionPlan, Vehicle, parse_mission
from safety_pipeline.sim.scenario import load_scenario
from safety_pipeline.sim.spec import ScenarioError

_ON_GROUND = ExtendedState.LANDED_STATE_ON_GROUND
PARAMS = (
    Param("scenario", "", str, "scenario YAML or SDF world whose `mission:` section is flown (an SDF has no "
          "mission: defaults); empty: `mission`"),
    Param("mission", {"home": [0.0, 0.0], "takeoff_altitude": 10.0, "survey_speed": 2.0, "survey_duration": 30.0,
                      "engage_time": 30.0, "engage": "service"}, dict,
          "the mission flown when there is no `scenario`, with the keys of a scenario's `mission:` section"),
    Param("setpoint_rate", 20.0, float, "Hz of the setpoint stream", lambda v: 5.0 <= v <= 100.0, "in 5..100 Hz",
          aliases=(Alias("rate"),)),
    Param("frame_id", "map", str, "setpoint frame", bool,
          "a non-empty frame name"),
    Param("offboard_warmup", 1.5, float, "s of stream before OFFBOARD is requested", lambda v: 1.0 <= v <= 10.0,
          "in 1..10 s"),
    Param("arrival_tolerance", 0.5, float, "m, arrival at take-off height and at the survey start",
          lambda v: 0.05 <= v <= 5.0, "in 0.05..5 m", aliases=(Alias("tolerance"),)),
    Param("request_interval", 1.0, float, "s between repeated requests", lambda v: 0.1 <= v <= 10.0, "in 0.1..10 s"),
)


class MissionDriver:
    def __init__(self):
        p = read_params(PARAMS)
        scenario = p.scenario
        try:
            if scenario:
                mission = parse_mission(load_scenario(scenario).mission, f"{scenario}: mission")
            else:
                mission = parse_mission(p.mission, "parameter ~mission")
        except (ScenarioError, MissionError) as error:
            raise ParameterError(str(error)) from error
        rate = p.setpoint_rate
        self.frame_id = p.frame_id
        self.plan = MissionPlan(mission, warmup=p.offboard_warmup, tolerance=p.arrival_tolerance,
                                retry=p.request_interval, log=rospy.loginfo)
        self.lock = threading.Lock()
        self.state = State()
        self.landed_state = 0
        self.pose = None
        self.setpoint_pub = rospy.Publisher("mavros/setpoint_position/local", PoseStamped, queue_size=10)
        self.status_pub = rospy.Publisher("~status", String, queue_size=1, latch=True)
        self.set_mode = rospy.ServiceProxy("mavros/set_mode", SetMode)
        self.arming = rospy.ServiceProxy("mavros/cmd/arming", CommandBool)
        self.engage = rospy.ServiceProxy("landing_commander/engage", Trigger)
        rospy.Subscriber("mavros/state", State, self.on_state, queue_size=10)
        rospy.Subscriber("mavros/extended_state", ExtendedState, self.on_extended_state, queue_size=10)
        rospy.Subscriber("mavros/local_position/pose", PoseStamped, self.on_pose, queue_size=10)
        self.requests = queue.Queue()
        threading.Thread(target=self._worker, daemon=True).start()
        self.published_phase = None
        self.timer = rospy.Timer(rospy.Duration(1.0 / rate), self.on_tick)
        rospy.loginfo("mission_driver: altitude %g m, %d survey point(s), survey %g s, engage by %s",
                      mission.altitude, len(mission.waypoints), mission.survey_duration, mission.engage)

    def on_state(self, msg):
        self.state = msg

    def on_extended_state(self, msg):
        self.landed_state = msg.landed_state

    def on_pose(self, msg):
        self.pose = msg

    def on_tick(self, _event):
        try:
            self._tick()
        except rospy.ROSException:
            if not rospy.is_shutdown():
                raise  # a publish to a topic closed at shutdown is expected, nothing else

    def _tick(self):
        pose, state = self.pose, self.state
        if pose is None:
            return
        p = pose.pose.position
        vehicle = Vehicle(connected=state.connected, armed=state.armed, mode=state.mode,
                          on_ground=self.landed_state == _ON_GROUND, position=(p.x, p.y, p.z))
        with self.lock:
            setpoint, request = self.plan.update(rospy.get_time(), vehicle)
            phase = self.plan.phase
        if setpoint is not None:
            msg = PoseStamped()
            msg.header.stamp, msg.header.frame_id = rospy.Time.now(), self.frame_id
            msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = setpoint
            msg.pose.orientation = pose.pose.orientation  # keep the heading
            self.setpoint_pub.publish(msg)
        if request is not None:
            self.requests.put(request)
        if phase != self.published_phase:
            self.published_phase = phase
            self.status_pub.publish(String(data=phase))

    def _worker(self):
        while not rospy.is_shutdown():
            try:
                request = self.requests.get(timeout=0.5)
            except queue.Empty:
                continue
            ok = self._execute(request)
            with self.lock:
                self.plan.done(request, ok)

    def _execute(self, request):
        try:
            if request[0] == "mode":
                ok = self.set_mode(custom_mode=request[1]).mode_sent
            elif request[0] == "arm":
                ok = self.arming(value=True).success
            else:
                response = self.engage()
                ok = response.success
                rospy.loginfo("mission_driver: landing commander engage: %s", response.message)
        except (rospy.ServiceException, rospy.ROSException) as error:
            rospy.logwarn_throttle(5.0, f"mission_driver: {' '.join(map(str, request))} failed: {error}")
            return False
        if not ok:
            rospy.logwarn_throttle(5.0, f"mission_driver: {' '.join(map(str, request))} refused")
        return ok
