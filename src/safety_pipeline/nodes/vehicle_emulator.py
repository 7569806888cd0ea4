"""vehicle_emulator: a PX4-like multirotor speaking MAVLink 2, stepped on the ROS clock.

The core (``safety_pipeline.sim.vehicle`` and ``vehicle_mavlink``) is ROS-free; this node reads
the parameters, opens the link (``~link_url``, the fcu_url syntax) and steps the emulator at
``~rate`` Hz of ROS time, so with ``use_sim_time`` it follows the simulator's /clock.
"""
import math

import rospy

from safety_pipeline.nodes.params import Param, ParameterError, read_params
from safety_pipeline.sim.mavlink_link import (FcuUrlError, MavlinkEndpoint, open_transport, parse_fcu_url,
                                              signing_key)
from safety_pipeline.sim.vehicle import Vehicle, VehicleConfig
from safety_pipeline.sim.vehicle_mavlink import VehicleEmulator


_POSITIVE = dict(valid=lambda v: math.isfinite(v) and v > 0.0, expectation="a finite number > 0")
PARAMS = (
    Param("link_url", "udp://:14557@127.0.0.1:14540", str, "its link, in `fcu_url` syntax (see "
          "[mavros_bridge](mavros_bridge.md#fcu_url)): PX4 SITL's onboard port, talking to MAVROS's"),
    Param("system_id", 1, int, "its MAVLink system id (`?ids=` in `link_url` overrides it)", lambda v: 1 <= v <= 255,
          "in 1..255"),
    Param("component_id", 1, int, "its MAVLink component id", lambda v: 1 <= v <= 255, "in 1..255"),
    Param("rate", 50.0, float, "steps (and LOCAL_POSITION_NED) per second of ROS time",
          lambda v: 1.0 <= v <= 1000.0, "in 1..1000 Hz"),
    Param("max_speed_xy", 5.0, float, "m/s (MPC_XY_CRUISE)", **_POSITIVE),
    Param("max_speed_up", 3.0, float, "m/s (MPC_Z_VEL_MAX_UP)", **_POSITIVE),
    Param("max_speed_down", 1.5, float, "m/s (MPC_Z_VEL_MAX_DN)", **_POSITIVE),
    Param("max_accel_xy", 3.0, float, "m/s² (MPC_ACC_HOR)", **_POSITIVE),
    Param("max_accel_z", 3.0, float, "m/s²", **_POSITIVE),
    Param("position_gain", 1.0, float, "1/s (MPC_XY_P, MPC_Z_P)", **_POSITIVE),
    Param("max_yaw_rate_deg", 45.0, float, "deg/s (MPC_YAWRAUTO_MAX)", **_POSITIVE),
    Param("land_speed", 0.7, float, "m/s, AUTO.LAND descent (MPC_LAND_SPEED)", **_POSITIVE),
    Param("takeoff_altitude", 2.5, float, "m, AUTO.TAKEOFF height (MIS_TAKEOFF_ALT)", **_POSITIVE),
    Param("stream_timeout", 0.5, float, "s: a longer setpoint gap breaks the OFFBOARD stream (< 2 Hz)", **_POSITIVE),
    Param("stream_min_duration", 1.0, float, "s of stream before OFFBOARD is accepted", **_POSITIVE),
    Param("land_detect_time", 1.0, float, "s on the ground and still -> landed", **_POSITIVE),
    Param("disarm_delay", 2.0, float, "s landed -> auto-disarm (COM_DISARM_LAND)", **_POSITIVE),
    Param("tilt", True, bool, "roll/pitch from the acceleration (false: the vehicle stays level)"),
    Param("attitude_time_constant", 0.15, float, "s, first-order lag of roll/pitch behind the acceleration "
          "(about 1 / MC_ROLL_P); 0: none", lambda v: 0.0 <= v <= 10.0, "in [0, 10] s"),
    Param("signing_key", "", str, "MAVLink 2 signing of its link, as mavros_bridge's; empty: off"),
)


class VehicleEmulatorNode:
    def __init__(self):
        p = read_params(PARAMS)
        url, system_id, component_id, rate = p.link_url, p.system_id, p.component_id, p.rate
        config = VehicleConfig(
            max_speed_xy=p.max_speed_xy, max_speed_up=p.max_speed_up, max_speed_down=p.max_speed_down,
            max_accel_xy=p.max_accel_xy, max_accel_z=p.max_accel_z, position_gain=p.position_gain,
            max_yaw_rate=math.radians(p.max_yaw_rate_deg), land_speed=p.land_speed,
            takeoff_altitude=p.takeoff_altitude, stream_timeout=p.stream_timeout,
            stream_min_duration=p.stream_min_duration, land_detect_time=p.land_detect_time,
            disarm_delay=p.disarm_delay, tilt=p.tilt,
            attitude_time_constant=p.attitude_time_constant)
        key = signing_key(p.signing_key)
        try:
            parsed = parse_fcu_url(url)
            system_id, component_id = parsed.ids or (system_id, component_id)
            endpoint = MavlinkEndpoint(open_transport(parsed), system_id, component_id, signing_key=key)
        except FcuUrlError as error:
            raise ParameterError(f"parameter ~link_url = {url!r} is unusable: {error}") from error
        self.emulator = VehicleEmulator(Vehicle(config=config), endpoint, log=rospy.loginfo)
        self.timer = rospy.Timer(rospy.Duration(1.0 / rate), self.on_tick)
        rospy.on_shutdown(self.close)
        rospy.loginfo("vehicle_emulator: PX4-like vehicle %d on %s at %g Hz", system_id, url, rate)

    def on_tick(self, _event):
        try:
            self.emulator.step(rospy.get_time())
        except OSError:
            if not rospy.is_shutdown():
                raise  # the link closed under a last tick at shutdown is expected, nothing else

    def close(self):
        # No join: on sim time a stopped /clock would keep the timer asleep for ever.
        self.timer.shutdown()
        self.emulator.endpoint.close()
