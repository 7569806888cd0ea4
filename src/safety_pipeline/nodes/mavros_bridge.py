"""mavros_bridge: the MAVROS topics and services the pipeline uses, over pymavlink.

Run it under the name ``mavros`` and its private names are MAVROS's: ``/mavros/state``,
``/mavros/extended_state``, ``/mavros/local_position/pose``, ``/mavros/home_position/home``,
``/mavros/setpoint_position/local``, ``/mavros/set_mode``, ``/mavros/cmd/arming``. The MAVLink side (``safety_pipeline.sim.mavlink_*``)
is ROS-free; this node converts messages and publishes tf ``map -> base_link`` and /diagnostics.
Every callback drops what it cannot handle with a throttled error; none ends the node.
"""
import math

import rospy
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, TransformStamped
from mavros_msgs.msg import ExtendedState, HomePosition, State
from mavros_msgs.srv import CommandBool, CommandBoolResponse, SetMode, SetModeResponse

from safety_pipeline.nodes.callbacks import ThrottledLog, guarded
from safety_pipeline.nodes.params import Param, ParameterError, finite, read_params
from safety_pipeline.sim.mavlink_bridge import Bridge, SetpointError, attitude_from_quaternion
from safety_pipeline.sim.mavlink_link import (FcuUrlError, MavlinkEndpoint, open_transport, parse_fcu_url,
                                              signing_key)
from safety_pipeline.sim.vehicle import ACCEPTED

_ID = dict(valid=lambda v: 1 <= v <= 255, expectation="in 1..255")
_FRAME = dict(valid=bool, expectation="a non-empty frame name")
PARAMS = (
    Param("fcu_url", "udp://:14540@127.0.0.1:14557", str, "the link, MAVROS syntax (see below): with a remote "
          "only that address is read and written, without one the peer is learnt"),
    Param("system_id", 1, int, "our MAVLink system id (`?ids=` in `fcu_url` overrides it)", **_ID),
    Param("component_id", 240, int, "our MAVLink component id", **_ID),
    Param("target_system_id", 1, int, "the autopilot's system id; MAVLink from other systems is ignored and counted",
          **_ID),
    Param("target_component_id", 1, int, "the autopilot's component id", **_ID),
    Param("conn_timeout", 1.5, float, "s without any message from the autopilot -> connected false",
          lambda v: 0.0 < v <= 1.9, "in (0, 1.9] s (connected must drop within 2 s of link loss)"),
    Param("command_timeout", 2.0, float, "s to wait for a COMMAND_ACK", lambda v: math.isfinite(v) and v > 0.0,
          "a finite number > 0"),
    Param("heartbeat_rate", 1.0, float, "Hz, our GCS heartbeat", lambda v: 0.1 <= v <= 50.0, "in 0.1..50 Hz"),
    Param("frame_id", "map", str, "frame of the pose and home", **_FRAME),
    Param("child_frame_id", "base_link", str, "child frame of the tf", **_FRAME),
    Param("publish_tf", True, bool, "tf `frame_id -> child_frame_id` from the local position (false: as stock MAVROS, "
          "`local_position/tf/send: false`)"),
    Param("max_setpoint_distance", 1000.0, float, "m: the farthest a setpoint may lie from the vehicle's last reported position",
          finite(lambda v: v > 0.0), "a finite distance > 0 m"),
    Param("signing_key", "", str, "MAVLink 2 signing: 64 hex digits are the 32-byte key, any other text a passphrase "
          "whose SHA-256 is the key; empty: no signing"),
)
LOG_PERIOD = 5.0  # s between two lines of the same complaint


def _address(address):
    return "unknown" if address is None else "%s:%d" % address


class MavrosBridge:
    def __init__(self):
        p = read_params(PARAMS)
        url, system_id, component_id = p.fcu_url, p.system_id, p.component_id
        target_system, target_component = p.target_system_id, p.target_component_id
        conn_timeout, command_timeout, heartbeat_rate = p.conn_timeout, p.command_timeout, p.heartbeat_rate
        self.frame_id = p.frame_id
        self.child_frame_id = p.child_frame_id
        self.publish_tf = p.publish_tf
        max_setpoint_distance = p.max_setpoint_distance
        key = signing_key(p.signing_key)
        self.url = url
        self.log = ThrottledLog("mavros_bridge: ", LOG_PERIOD)
        try:
            parsed = parse_fcu_url(url)
            system_id, component_id = parsed.ids or (system_id, component_id)
            endpoint = MavlinkEndpoint(open_transport(parsed), system_id, component_id, peer_system=target_system,
                                       peer_component=target_component, peer_timeout=conn_timeout,
                                       signing_key=key, on_peer=self.on_peer)
        except FcuUrlError as error:
            raise ParameterError(f"parameter ~fcu_url = {url!r} is unusable: {error}") from error

        self.state_pub = rospy.Publisher("~state", State, queue_size=10)
        self.extended_pub = rospy.Publisher("~extended_state", ExtendedState, queue_size=10)
        self.pose_pub = rospy.Publisher("~local_position/pose", PoseStamped, queue_size=10)
        self.home_pub = rospy.Publisher("~home_position/home", HomePosition, queue_size=2)
        self.diagnostics_pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=2)
        self.tf = tf2_ros.TransformBroadcaster()
        self.bridge = Bridge(endpoint, target_system, target_component, conn_timeout=conn_timeout,
                             command_timeout=command_timeout, heartbeat_period=1.0 / heartbeat_rate,
                             max_setpoint_distance=max_setpoint_distance, on_state=self.on_state,
                             on_extended_state=self.on_extended_state, on_pose=self.on_pose,
                             on_home=self.on_home, on_text=self.on_text, on_error=self.on_bridge_error)
        self.rejected_setpoints = 0
        self.dropped = (0, 0, 0, 0)
        self.last_tf_stamp = rospy.Time(0)
        rospy.Subscriber("~setpoint_position/local", PoseStamped, self.on_setpoint, queue_size=10)
        rospy.Service("~set_mode", SetMode, self.on_set_mode)
        rospy.Service("~cmd/arming", CommandBool, self.on_arming)
        self.bridge.start()
        rospy.on_shutdown(self.bridge.close)
        self.diagnostics_timer = rospy.Timer(rospy.Duration(1.0), self.on_diagnostics)
        rospy.loginfo("mavros_bridge: %s, vehicle %d/%d, we are %d/%d, MAVLink 2 signing %s", url, target_system,
                      target_component, system_id, component_id, "on" if key else "off")

    # ---- MAVLink -> ROS (on the bridge's receive thread) ---------------------------------------
    def on_state(self, state):
        msg = State(connected=state.connected, armed=state.armed, guided=state.guided,
                    manual_input=state.manual_input, mode=state.mode, system_status=state.system_status)
        msg.header.stamp = rospy.Time.now()
        self.state_pub.publish(msg)
        if not state.connected:
            rospy.logwarn("mavros_bridge: FCU link lost (nothing for %.1f s)", self.bridge.conn_timeout)

    def on_extended_state(self, vtol_state, landed_state):
        msg = ExtendedState(vtol_state=vtol_state, landed_state=landed_state)
        msg.header.stamp = rospy.Time.now()
        self.extended_pub.publish(msg)

    def on_home(self, position, geo):
        msg = HomePosition()
        msg.header.stamp, msg.header.frame_id = rospy.Time.now(), self.frame_id
        msg.geo.latitude, msg.geo.longitude, msg.geo.altitude = geo
        msg.position.x, msg.position.y, msg.position.z = position
        msg.orientation.w = 1.0
        self.home_pub.publish(msg)

    def on_pose(self, position, attitude, _velocity):
        stamp = rospy.Time.now()
        msg = PoseStamped()
        msg.header.stamp, msg.header.frame_id = stamp, self.frame_id
        p, q = msg.pose.position, msg.pose.orientation
        p.x, p.y, p.z = position
        q.x, q.y, q.z, q.w = attitude.as_quat()
        self.pose_pub.publish(msg)
        # Stamped at receipt: on a coarse sim clock two poses can share a stamp, which tf2 rejects.
        if self.publish_tf and stamp != self.last_tf_stamp:
            self.last_tf_stamp = stamp
            transform = TransformStamped()
            transform.header = msg.header
            transform.child_frame_id = self.child_frame_id
            t = transform.transform.translation
            t.x, t.y, t.z = position
            transform.transform.rotation = q
            self.tf.sendTransform(transform)

    def on_text(self, severity, text):
        (rospy.logwarn if severity <= 4 else rospy.loginfo)("FCU: %s", text)

    def on_bridge_error(self, what, text):
        self.log(text, key=what)

    def on_peer(self, old, new):
        if old is None:
            rospy.loginfo("mavros_bridge: FCU found at %s (its first heartbeat)", _address(new))
        else:
            rospy.logwarn("mavros_bridge: FCU moved from %s to %s (silent for over %g s, then a heartbeat of "
                          "the target system and component from the new address)", _address(old),
                          _address(new), self.bridge.conn_timeout)

    # ---- ROS -> MAVLink -----------------------------------------------------------------------
    @guarded()
    def on_setpoint(self, msg):
        p, q = msg.pose.position, msg.pose.orientation
        try:
            self.bridge.send_setpoint((p.x, p.y, p.z), attitude_from_quaternion(q.x, q.y, q.z, q.w))
        except SetpointError as error:
            self.rejected_setpoints += 1
            self.log(f"setpoint dropped: {error} (parameter ~max_setpoint_distance sets the bound)", key="setpoint")

    @guarded(lambda: SetModeResponse(mode_sent=False))
    def on_set_mode(self, request):
        if not request.custom_mode:
            rospy.logerr("mavros_bridge: set_mode needs custom_mode (a PX4 mode string); base_mode alone "
                         "is not supported")
            return SetModeResponse(mode_sent=False)
        try:
            result = self.bridge.set_mode(request.custom_mode)
        except ValueError as error:
            rospy.logerr("mavros_bridge: set_mode: %s", error)
            return SetModeResponse(mode_sent=False)
        if result != ACCEPTED:
            rospy.logwarn("mavros_bridge: set_mode %s: %s", request.custom_mode, self._outcome(result))
        return SetModeResponse(mode_sent=result == ACCEPTED)

    @guarded(lambda: CommandBoolResponse(success=False))
    def on_arming(self, request):
        result = self.bridge.arm(request.value)
        if result is None:
            raise rospy.ServiceException(f"arming: {self._outcome(result)}")
        if result != ACCEPTED:
            rospy.logwarn("mavros_bridge: %s refused: %s", "arming" if request.value else "disarming",
                          self._outcome(result))
        return CommandBoolResponse(success=result == ACCEPTED, result=result)

    def _outcome(self, result):
        if result is None:
            return ("FCU not connected" if not self.bridge.state.connected
                    else f"no COMMAND_ACK within {self.bridge.command_timeout:g} s")
        return {1: "temporarily rejected", 2: "denied", 3: "unsupported", 4: "failed"}.get(result, f"result {result}")

    @guarded()
    def on_diagnostics(self, _event):
        bridge, endpoint, state = self.bridge, self.bridge.endpoint, self.bridge.state
        status = DiagnosticStatus(name="mavros_bridge: FCU link", hardware_id=self.url,
                                  level=DiagnosticStatus.OK if state.connected else DiagnosticStatus.ERROR,
                                  message="connected" if state.connected else "not connected")
        counts = {"received": endpoint.received, "foreign_system": endpoint.foreign, "garbage": endpoint.garbage,
                  "other_sender": endpoint.strangers, "bad_signature": endpoint.bad_signature,
                  "malformed": bridge.malformed, "rejected_telemetry": bridge.rejected_telemetry,
                  "receive_errors": bridge.receive_errors, "rejected_setpoints": self.rejected_setpoints}
        status.values = [KeyValue(key=k, value=str(v)) for k, v in counts.items()]
        transport = endpoint.transport  # serial: the device; UDP: the FCU's address once known
        peer = getattr(transport, "device", None) or _address(getattr(transport, "remote", None))
        status.values += [KeyValue(key="peer", value=peer),
                          KeyValue(key="signing", value="on" if endpoint.signed else "off"),
                          KeyValue(key="mode", value=state.mode)]
        dropped = (endpoint.foreign, endpoint.garbage, endpoint.strangers, endpoint.bad_signature)
        if dropped != self.dropped:
            self.log(f"ignored so far: {endpoint.foreign} message(s) from other systems than {bridge.target[0]}, "
                     f"{endpoint.garbage} chunk(s) of non-MAVLink bytes, {endpoint.bad_signature} unsigned or badly "
                     f"signed message(s), {endpoint.strangers} datagram(s) from other addresses than the FCU's "
                     f"(latest from {_address(endpoint.last_stranger)})", level=rospy.logwarn, key="dropped")
            self.dropped = dropped
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = rospy.Time.now()
        self.diagnostics_pub.publish(msg)
