"""vehicle_emulator: a PX4-like multirotor speaking MAVLink 2, stepped on the ROS clock.

The core (``safety_pipeline.sim.vehicle`` and ``vehicle_mavlink``) is ROS-free; this node reads
the parameters, opens the link (``~link_url``, the fcu_url syntax) and steps the emulator at
``~rate`` Hz of ROS time, so with ``use_sim_time`` it follows the simulator's /clock.
"""
import math

import rospy

from safety_pipeline.nodes.params import ParameterError, get_param
from safety_pipeline.sim.mavlink_link import (FcuUrlError, MavlinkEndpoint, open_transport, parse_fcu_url,
                                              signing_key)
from safety_pipeline.sim.vehicle import Vehicle, VehicleConfig
from safety_pipeline.sim.vehicle_mavlink import VehicleEmulator


def _positive(name, default):
    return get_param(name, default, float, lambda v: math.isfinite(v) and v > 0.0, "a finite number > 0")


class VehicleEmulatorNode:
    def __init__(self):
        url = get_param("link_url", "udp://:14557@127.0.0.1:14540", str)
        system_id = get_param("system_id", 1, int, lambda v: 1 <= v <= 255, "in 1..255")
        component_id = get_param("component_id", 1, int, lambda v: 1 <= v <= 255, "in 1..255")
        rate = get_param("rate", 50.0, float, lambda v: 1.0 <= v <= 1000.0, "in 1..1000 Hz")
        config = VehicleConfig(
            max_speed_xy=_positive("max_speed_xy", 5.0), max_speed_up=_positive("max_speed_up", 3.0),
            max_speed_down=_positive("max_speed_down", 1.5), max_accel_xy=_positive("max_accel_xy", 3.0),
            max_accel_z=_positive("max_accel_z", 3.0), position_gain=_positive("position_gain", 1.0),
            max_yaw_rate=math.radians(_positive("max_yaw_rate_deg", 45.0)),
            land_speed=_positive("land_speed", 0.7), takeoff_altitude=_positive("takeoff_altitude", 2.5),
            stream_timeout=_positive("stream_timeout", 0.5),
            stream_min_duration=_positive("stream_min_duration", 1.0),
            land_detect_time=_positive("land_detect_time", 1.0), disarm_delay=_positive("disarm_delay", 2.0),
            tilt=get_param("tilt", True, bool))
        key = signing_key(get_param("signing_key", "", str))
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
