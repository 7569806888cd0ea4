"""The vehicle emulator's MAVLink side: a ``Vehicle`` behind a MAVLink 2 endpoint (ROS-free).

``VehicleEmulator.step(now)`` is one tick on the caller's clock: it handles what arrived
(COMMAND_LONG DO_SET_MODE and COMPONENT_ARM_DISARM, SET_MODE, SET_POSITION_TARGET_LOCAL_NED),
steps the vehicle and sends LOCAL_POSITION_NED, ATTITUDE_QUATERNION (every tick on which the
clock advanced), HEARTBEAT, EXTENDED_SYS_STATE (on every change and once a second), SYS_STATUS
and HOME_POSITION (once a second), COMMAND_ACK and STATUSTEXT, the way PX4 talks to an onboard
computer. Home is where the vehicle stands when it arms (the start before that), as in PX4; its
latitude and longitude are PX4 SITL's default home shifted by the local offset (flat earth).
"""
import math

from pymavlink.dialects.v20 import common as mavlink
from scipy.spatial.transform import Rotation

from safety_pipeline.sim.vehicle import UNSUPPORTED, px4_custom_mode, px4_mode_name

_POSITION_IGNORED = (mavlink.POSITION_TARGET_TYPEMASK_X_IGNORE | mavlink.POSITION_TARGET_TYPEMASK_Y_IGNORE
                     | mavlink.POSITION_TARGET_TYPEMASK_Z_IGNORE)
_FORCE_DISARM = 21196  # param2 of COMPONENT_ARM_DISARM that PX4 takes as "force"
_SENSORS = (mavlink.MAV_SYS_STATUS_SENSOR_3D_GYRO | mavlink.MAV_SYS_STATUS_SENSOR_3D_ACCEL
            | mavlink.MAV_SYS_STATUS_SENSOR_3D_MAG | mavlink.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
            | mavlink.MAV_SYS_STATUS_SENSOR_GPS)
DATUM = (47.397742, 8.545594, 488.0)  # PX4 SITL's default home: latitude, longitude (deg), altitude (m)
EARTH_RADIUS = 6378137.0              # m, WGS 84 equatorial


class VehicleEmulator:
    def __init__(self, vehicle, endpoint, status_period=1.0, log=print):
        self.vehicle = vehicle
        self.endpoint = endpoint
        self.status_period = status_period
        self.log = log
        self.start = None
        self.last_status = None
        self.last_reported = None
        self.last_tick = None
        self.unsupported_setpoints = 0
        self.invalid_setpoints = 0
        self.home = tuple(vehicle.position)   # local NED
        self.was_armed = vehicle.armed

    def step(self, now):
        """One tick at ``now`` seconds: receive and answer, step the vehicle, send telemetry."""
        if self.start is None:
            self.start = now
        for message in self.endpoint.receive():
            self._handle(now, message)
        self.vehicle.step(now)
        for text in self.vehicle.events:
            self.log(text)
            self.endpoint.send(self.endpoint.mav.statustext_encode(
                mavlink.MAV_SEVERITY_WARNING if "Failsafe" in text else mavlink.MAV_SEVERITY_INFO,
                text.encode()[:50]))
        self.vehicle.events.clear()
        # A coarse clock (sim time ticks slower than the rate) repeats a time: nothing moved then.
        advanced = self.last_tick is None or now > self.last_tick
        self.last_tick = now
        self._send_telemetry(now, advanced)

    # ---- incoming -----------------------------------------------------------------------------
    def _for_me(self, message):
        return message.target_system in (0, self.endpoint.mav.srcSystem)

    def _handle(self, now, message):
        kind = message.get_type()
        if kind == "SET_POSITION_TARGET_LOCAL_NED" and self._for_me(message):
            if message.coordinate_frame != mavlink.MAV_FRAME_LOCAL_NED or message.type_mask & _POSITION_IGNORED:
                if not self.unsupported_setpoints:
                    self.log("setpoints other than LOCAL_NED positions are not modelled: ignored")
                self.unsupported_setpoints += 1
                return
            yaw = None if message.type_mask & mavlink.POSITION_TARGET_TYPEMASK_YAW_IGNORE else message.yaw
            position = (message.x, message.y, message.z)
            if not all(map(math.isfinite, position + (0.0 if yaw is None else yaw,))):
                if not self.invalid_setpoints:
                    self.log(f"position setpoint with a non-finite value ignored: {position}, yaw {yaw}")
                self.invalid_setpoints += 1
                return
            self.vehicle.set_position_target(now, position, yaw)
        elif kind == "COMMAND_LONG" and self._for_me(message):
            if message.command == mavlink.MAV_CMD_DO_SET_MODE:
                result = self._set_mode(now, int(message.param1), int(message.param2), int(message.param3))
            elif message.command == mavlink.MAV_CMD_COMPONENT_ARM_DISARM:
                result, reason = self.vehicle.request_arming(now, message.param1 >= 0.5)
                if result != 0 and message.param1 < 0.5 and int(message.param2) == _FORCE_DISARM:
                    reason += " (forced disarm in the air is not modelled)"
                self._report(result, reason)
            else:
                result = UNSUPPORTED
            self._ack(message, message.command, result)
        elif kind == "SET_MODE" and message.target_system == self.endpoint.mav.srcSystem:
            # What MAVROS's set_mode sends; PX4 answers it with a DO_SET_MODE COMMAND_ACK too.
            custom = message.custom_mode
            result = self._set_mode(now, message.base_mode, (custom >> 16) & 0xFF, (custom >> 24) & 0xFF)
            self._ack(message, mavlink.MAV_CMD_DO_SET_MODE, result)

    def _set_mode(self, now, base_mode, main_mode, sub_mode):
        if not base_mode & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
            self._report(UNSUPPORTED, "only PX4 custom modes are supported")
            return UNSUPPORTED
        result, reason = self.vehicle.request_mode(now, px4_mode_name((main_mode << 16) | (sub_mode << 24)))
        self._report(result, reason)
        return result

    def _report(self, result, reason):
        if result != 0:
            self.log(reason)
            self.endpoint.send(self.endpoint.mav.statustext_encode(
                mavlink.MAV_SEVERITY_WARNING, reason.encode()[:50]))

    def _ack(self, message, command, result):
        self.endpoint.send(self.endpoint.mav.command_ack_encode(
            command, result, target_system=message.get_srcSystem(),
            target_component=message.get_srcComponent()))

    # ---- outgoing -----------------------------------------------------------------------------
    def _send_telemetry(self, now, advanced):
        mav, vehicle = self.endpoint.mav, self.vehicle
        if advanced:
            boot_ms = int(round((now - self.start) * 1000.0)) & 0xFFFFFFFF
            x, y, z = vehicle.position
            vx, vy, vz = vehicle.velocity
            self.endpoint.send(mav.local_position_ned_encode(boot_ms, x, y, z, vx, vy, vz))
            w, qx, qy, qz = Rotation.from_euler("ZYX", (vehicle.yaw, vehicle.pitch, vehicle.roll)).as_quat(
                scalar_first=True)
            self.endpoint.send(mav.attitude_quaternion_encode(boot_ms, w, qx, qy, qz, 0.0, 0.0,
                                                              vehicle.yaw_rate))
        reported = (vehicle.mode, vehicle.armed, vehicle.landed_state)
        periodic = self.last_status is None or now - self.last_status >= self.status_period
        if reported != self.last_reported or periodic:
            self.last_reported = reported
            self._send_heartbeat()
            self.endpoint.send(mav.extended_sys_state_encode(mavlink.MAV_VTOL_STATE_MC, vehicle.landed_state))
        if vehicle.armed and not self.was_armed:
            self.home = tuple(vehicle.position)
        self.was_armed = vehicle.armed
        if periodic:
            self.last_status = now
            self.endpoint.send(mav.sys_status_encode(_SENSORS, _SENSORS, _SENSORS, 0, 0xFFFF, -1, -1,
                                                     0, 0, 0, 0, 0, 0))
            self._send_home()

    def _send_home(self):
        north, east, down = self.home
        latitude = DATUM[0] + math.degrees(north / EARTH_RADIUS)
        longitude = DATUM[1] + math.degrees(east / (EARTH_RADIUS * math.cos(math.radians(DATUM[0]))))
        self.endpoint.send(self.endpoint.mav.home_position_encode(
            int(round(latitude * 1e7)), int(round(longitude * 1e7)), int(round((DATUM[2] - down) * 1000.0)),
            north, east, down, [1.0, 0.0, 0.0, 0.0], 0.0, 0.0, 0.0))

    def _send_heartbeat(self):
        vehicle = self.vehicle
        base = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | mavlink.MAV_MODE_FLAG_STABILIZE_ENABLED
        if vehicle.mode == "POSCTL":
            base |= mavlink.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
        else:
            base |= mavlink.MAV_MODE_FLAG_GUIDED_ENABLED | mavlink.MAV_MODE_FLAG_AUTO_ENABLED
        if vehicle.armed:
            base |= mavlink.MAV_MODE_FLAG_SAFETY_ARMED
        self.endpoint.send(self.endpoint.mav.heartbeat_encode(
            mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_PX4, base, px4_custom_mode(vehicle.mode),
            mavlink.MAV_STATE_ACTIVE if vehicle.armed else mavlink.MAV_STATE_STANDBY))
