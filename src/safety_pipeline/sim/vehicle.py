"""A PX4-like multirotor for the embedded simulator, free of ROS and of MAVLink framing.

``Vehicle`` holds the flight-mode logic (PX4 custom modes, the OFFBOARD stream check and its
failsafe), a position controller with velocity and acceleration limits, AUTO.TAKEOFF, AUTO.LAND,
the land detector and auto-disarm. Time is given by the caller in seconds (the ROS clock in the
node, a controlled clock in the tests); positions are local NED metres with the ground at z = 0.
It is an emulator, not PX4: no attitude dynamics, wind, battery, estimator, RC or geofence.

The PX4 custom-mode encoding (``px4_custom_mode`` / ``px4_mode_name``) is shared with the bridge.
"""
import math
from dataclasses import dataclass, field

import numpy as np
from pymavlink import mavutil
from pymavlink.dialects.v20 import common as mavlink

# PX4 main modes and AUTO sub modes, with the mode strings MAVROS uses for them.
_MAIN_MODES = {
    "MANUAL": mavutil.PX4_CUSTOM_MAIN_MODE_MANUAL,
    "ALTCTL": mavutil.PX4_CUSTOM_MAIN_MODE_ALTCTL,
    "POSCTL": mavutil.PX4_CUSTOM_MAIN_MODE_POSCTL,
    "ACRO": mavutil.PX4_CUSTOM_MAIN_MODE_ACRO,
    "OFFBOARD": mavutil.PX4_CUSTOM_MAIN_MODE_OFFBOARD,
    "STABILIZED": mavutil.PX4_CUSTOM_MAIN_MODE_STABILIZED,
    "RATTITUDE": mavutil.PX4_CUSTOM_MAIN_MODE_RATTITUDE,
}
_AUTO = mavutil.PX4_CUSTOM_MAIN_MODE_AUTO
_AUTO_SUB_MODES = {
    "READY": mavutil.PX4_CUSTOM_SUB_MODE_AUTO_READY,
    "TAKEOFF": mavutil.PX4_CUSTOM_SUB_MODE_AUTO_TAKEOFF,
    "LOITER": mavutil.PX4_CUSTOM_SUB_MODE_AUTO_LOITER,
    "MISSION": mavutil.PX4_CUSTOM_SUB_MODE_AUTO_MISSION,
    "RTL": mavutil.PX4_CUSTOM_SUB_MODE_AUTO_RTL,
    "LAND": mavutil.PX4_CUSTOM_SUB_MODE_AUTO_LAND,
    "RTGS": mavutil.PX4_CUSTOM_SUB_MODE_AUTO_RTGS,
    "FOLLOW_TARGET": mavutil.PX4_CUSTOM_SUB_MODE_AUTO_FOLLOW_TARGET,
    "PRECLAND": 9,  # not in pymavlink's table; PX4's SUB_MODE_AUTO_PRECLAND
}
PX4_MODES = tuple(_MAIN_MODES) + tuple("AUTO." + sub for sub in _AUTO_SUB_MODES)


def px4_custom_mode(name):
    """HEARTBEAT ``custom_mode`` of a PX4 mode string ("OFFBOARD", "AUTO.LAND", ...)."""
    main, _, sub = name.partition(".")
    if main == "AUTO" and sub in _AUTO_SUB_MODES:
        return (_AUTO << 16) | (_AUTO_SUB_MODES[sub] << 24)
    if name in _MAIN_MODES:
        return _MAIN_MODES[name] << 16
    raise ValueError(f"unknown PX4 mode {name!r}: expected one of {', '.join(PX4_MODES)}")


def px4_mode_name(custom_mode):
    """PX4 mode string of a HEARTBEAT ``custom_mode``; ``CMODE(n)`` for an unknown one, as MAVROS."""
    main, sub = (custom_mode >> 16) & 0xFF, (custom_mode >> 24) & 0xFF
    names = {value: key for key, value in _AUTO_SUB_MODES.items()} if main == _AUTO else {}
    if main == _AUTO and sub in names and custom_mode & 0xFFFF == 0:
        return "AUTO." + names[sub]
    main_names = {value: key for key, value in _MAIN_MODES.items()}
    if main in main_names and sub == 0 and custom_mode & 0xFFFF == 0:
        return main_names[main]
    return f"CMODE({custom_mode})"


# The modes this emulator flies; every other PX4 mode is answered MAV_RESULT_UNSUPPORTED.
FLOWN_MODES = ("POSCTL", "OFFBOARD", "AUTO.LOITER", "AUTO.LAND", "AUTO.TAKEOFF")
_ARMABLE_MODES = ("POSCTL", "OFFBOARD", "AUTO.LOITER", "AUTO.TAKEOFF")

ACCEPTED = mavlink.MAV_RESULT_ACCEPTED
TEMPORARILY_REJECTED = mavlink.MAV_RESULT_TEMPORARILY_REJECTED
DENIED = mavlink.MAV_RESULT_DENIED
UNSUPPORTED = mavlink.MAV_RESULT_UNSUPPORTED

ON_GROUND = mavlink.MAV_LANDED_STATE_ON_GROUND
IN_AIR = mavlink.MAV_LANDED_STATE_IN_AIR
TAKEOFF = mavlink.MAV_LANDED_STATE_TAKEOFF
LANDING = mavlink.MAV_LANDED_STATE_LANDING


@dataclass
class VehicleConfig:
    """Limits and timings, named after the PX4 parameters they stand for (defaults near PX4's)."""
    max_speed_xy: float = 5.0        # MPC_XY_CRUISE, m/s
    max_speed_up: float = 3.0        # MPC_Z_VEL_MAX_UP, m/s
    max_speed_down: float = 1.5      # MPC_Z_VEL_MAX_DN, m/s
    max_accel_xy: float = 3.0        # MPC_ACC_HOR, m/s^2
    max_accel_z: float = 3.0         # MPC_ACC_UP_MAX / MPC_ACC_DOWN_MAX, m/s^2
    position_gain: float = 1.0       # MPC_XY_P / MPC_Z_P, 1/s
    max_yaw_rate: float = math.radians(45.0)  # MPC_YAWRAUTO_MAX, rad/s
    land_speed: float = 0.7          # MPC_LAND_SPEED, m/s
    takeoff_altitude: float = 2.5    # MIS_TAKEOFF_ALT, m above the take-off point
    stream_timeout: float = 0.5      # a gap longer than this breaks the OFFBOARD stream (< 2 Hz), s
    stream_min_duration: float = 1.0  # the stream must have lasted this long before OFFBOARD, s
    land_detect_time: float = 1.0    # on the ground and still this long -> landed, s
    disarm_delay: float = 2.0        # COM_DISARM_LAND: landed this long -> disarm, s
    tilt: bool = True                # roll/pitch follow the horizontal acceleration
    attitude_time_constant: float = 0.15  # s, first-order lag of roll/pitch behind the acceleration
                                          #   (about 1 / MC_ROLL_P = 1 / 6.5); 0: none


_GRAVITY = 9.81
_GROUND_TOLERANCE = 0.05   # m above the ground that counts as on the ground
_STILL_SPEED = 0.1         # m/s below which the vehicle counts as still
_CLIMB_MARGIN = 0.2        # a target this far above the vehicle on the ground makes it take off


@dataclass
class Vehicle:
    """The vehicle's state and the rules PX4 applies to it; call ``step(now)`` regularly."""
    config: VehicleConfig = field(default_factory=VehicleConfig)
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))  # NED, m
    yaw: float = 0.0  # rad, NED (0 = north, clockwise)

    def __post_init__(self):
        self.position = np.asarray(self.position, dtype=float).copy()
        self.velocity = np.zeros(3)
        self.acceleration = np.zeros(3)
        self.roll = self.pitch = self.yaw_rate = 0.0
        self.mode = "POSCTL"
        self.armed = False
        self.landed = True
        self.target = self.position.copy()
        self.target_yaw = self.yaw
        self.setpoint = None        # last OFFBOARD position setpoint (NED)
        self.setpoint_yaw = None
        self.stream_start = None    # first setpoint of the current unbroken stream
        self.last_setpoint = None
        self.last_step = None
        self.maybe_landed_since = None
        self.landed_since = None    # time of the last touchdown detected in flight
        self.events = []            # human-readable notices (failsafes, auto-disarm) to forward

    # ---- inputs -------------------------------------------------------------------------------
    def stream_ok(self, now):
        """True when position setpoints have been streamed without a gap for long enough."""
        return (self.last_setpoint is not None and now - self.last_setpoint <= self.config.stream_timeout
                and now - self.stream_start >= self.config.stream_min_duration)

    def set_position_target(self, now, position, yaw=None):
        """An OFFBOARD position setpoint (NED); ``yaw`` None keeps the current heading target."""
        if self.last_setpoint is None or now - self.last_setpoint > self.config.stream_timeout:
            self.stream_start = now
        self.last_setpoint = now
        self.setpoint = np.asarray(position, dtype=float).copy()
        self.setpoint_yaw = yaw

    def request_mode(self, now, name):
        """Switch to a PX4 mode; returns ``(MAV_RESULT, reason)``."""
        if name not in FLOWN_MODES:
            known = name in PX4_MODES
            return UNSUPPORTED, (f"mode {name} is not modelled by the emulator" if known
                                 else f"unknown mode {name!r}")
        if name == "OFFBOARD" and not self.stream_ok(now):
            return TEMPORARILY_REJECTED, (  # STATUSTEXT carries 50 characters
                f"OFFBOARD refused: no {1 / self.config.stream_timeout:g} Hz setpoint stream "
                f"for {self.config.stream_min_duration:g} s")
        if name != self.mode:
            self._enter(name)
        return ACCEPTED, f"mode {name}"

    def request_arming(self, now, arm):
        """Arm or disarm; returns ``(MAV_RESULT, reason)``. Disarming in the air is refused."""
        if arm == self.armed:
            return ACCEPTED, "armed" if arm else "disarmed"
        if not arm:
            if not self.landed:
                return DENIED, "disarm refused: not landed"
            self._disarm()
            return ACCEPTED, "disarmed"
        if self.mode not in _ARMABLE_MODES:
            return DENIED, f"arming refused in {self.mode}"
        if self.mode == "OFFBOARD" and not self.stream_ok(now):
            return DENIED, "arming refused: no OFFBOARD setpoint stream"
        self.armed = True
        self.landed_since = None
        self._enter(self.mode)
        return ACCEPTED, "armed"

    # ---- stepping -----------------------------------------------------------------------------
    def step(self, now):
        """Advance to ``now`` (seconds): failsafes, mode targets, kinematics, land detector."""
        dt = 0.0 if self.last_step is None else now - self.last_step
        self.last_step = now
        if dt <= 0.0:
            return
        if self.mode == "OFFBOARD":
            if now - self.last_setpoint > self.config.stream_timeout:
                self.events.append("Failsafe: offboard stream lost, AUTO.LOITER")
                self._enter("AUTO.LOITER")
            else:
                self.target = self.setpoint
                if self.setpoint_yaw is not None:
                    self.target_yaw = self.setpoint_yaw
        if self.armed:
            self._fly(dt)
        else:
            self.velocity[:] = 0.0
            self.acceleration[:] = 0.0
        self._detect_landing(now)
        if self.armed and self.landed_since is not None and \
                now - self.landed_since >= self.config.disarm_delay:
            self.events.append("Auto-disarmed after landing")
            self._disarm()
        if self.mode == "AUTO.TAKEOFF" and self.armed and not self.landed and \
                np.linalg.norm(self.target - self.position) < 0.1:
            self.events.append("Takeoff complete, switching to AUTO.LOITER")
            self._enter("AUTO.LOITER")

    @property
    def landed_state(self):
        if self.landed:
            return ON_GROUND
        return {"AUTO.TAKEOFF": TAKEOFF, "AUTO.LAND": LANDING}.get(self.mode, IN_AIR)

    # ---- internals ----------------------------------------------------------------------------
    def _enter(self, name):
        self.mode = name
        if name == "AUTO.TAKEOFF":
            self.target = self.position - np.array([0.0, 0.0, self.config.takeoff_altitude])
        elif name != "OFFBOARD":  # hold modes (and AUTO.LAND's horizontal hold): the braking point
            self.target = self._stopping_point()

    def _stopping_point(self):
        point = self.position.copy()
        speed_xy = np.linalg.norm(self.velocity[:2])
        point[:2] += self.velocity[:2] * speed_xy / (2.0 * self.config.max_accel_xy)
        point[2] += self.velocity[2] * abs(self.velocity[2]) / (2.0 * self.config.max_accel_z)
        point[2] = min(point[2], 0.0)
        return point

    def _desired_velocity(self):
        cfg = self.config
        error = self.target - self.position
        desired = np.zeros(3)
        distance = np.linalg.norm(error[:2])
        if distance > 1e-9:
            speed = min(cfg.max_speed_xy, cfg.position_gain * distance,
                        math.sqrt(2.0 * cfg.max_accel_xy * distance))
            desired[:2] = error[:2] / distance * speed
        if self.mode == "AUTO.LAND":
            desired[2] = cfg.land_speed
        else:
            limit = cfg.max_speed_down if error[2] > 0 else cfg.max_speed_up
            desired[2] = math.copysign(min(limit, cfg.position_gain * abs(error[2]),
                                           math.sqrt(2.0 * cfg.max_accel_z * abs(error[2]))), error[2])
        return desired

    def _fly(self, dt):
        cfg = self.config
        change = self._desired_velocity() - self.velocity
        change_xy = np.linalg.norm(change[:2])
        if change_xy > cfg.max_accel_xy * dt:
            change[:2] *= cfg.max_accel_xy * dt / change_xy
        change[2] = np.clip(change[2], -cfg.max_accel_z * dt, cfg.max_accel_z * dt)
        self.acceleration = change / dt
        self.velocity += change
        self.position += self.velocity * dt
        if self.position[2] >= 0.0:  # the ground
            self.position[2] = 0.0
            self.velocity[2] = min(self.velocity[2], 0.0)
        self._turn(dt)

    def _turn(self, dt):
        error = math.remainder(self.target_yaw - self.yaw, 2.0 * math.pi)
        turn = float(np.clip(error, -self.config.max_yaw_rate * dt, self.config.max_yaw_rate * dt))
        self.yaw = math.remainder(self.yaw + turn, 2.0 * math.pi)
        self.yaw_rate = turn / dt
        if self.config.tilt and not self.landed:
            # Thrust along (a - g); expressed in the heading frame it gives pitch and roll.
            cos_yaw, sin_yaw = math.cos(self.yaw), math.sin(self.yaw)
            forward = cos_yaw * self.acceleration[0] + sin_yaw * self.acceleration[1]
            right = -sin_yaw * self.acceleration[0] + cos_yaw * self.acceleration[1]
            vertical = _GRAVITY - self.acceleration[2]
            # The attitude loop lags the acceleration: the kinematics change it in bursts of the
            # acceleration limit, step after step, which no airframe's attitude follows.
            follow = 1.0 - math.exp(-dt / self.config.attitude_time_constant) \
                if self.config.attitude_time_constant > 0.0 else 1.0
            self.pitch += follow * (math.atan2(-forward, vertical) - self.pitch)
            self.roll += follow * (math.atan2(right, math.hypot(forward, vertical)) - self.roll)
        else:
            self.roll = self.pitch = 0.0

    def _detect_landing(self, now):
        height = -self.position[2]
        climbing = self.armed and self.mode != "AUTO.LAND" and -self.target[2] > height + _CLIMB_MARGIN
        if self.landed:
            if climbing:
                self.landed = False
                self.maybe_landed_since = None
            return
        still = np.linalg.norm(self.velocity) < _STILL_SPEED
        if height <= _GROUND_TOLERANCE and still and not climbing:
            if self.maybe_landed_since is None:
                self.maybe_landed_since = now
            if now - self.maybe_landed_since >= self.config.land_detect_time:
                self.landed = True
                self.landed_since = now
                self.velocity[:] = 0.0
                self.roll = self.pitch = 0.0
                self.events.append("Landing detected")
        else:
            self.maybe_landed_since = None

    def _disarm(self):
        self.armed = False
        self.landed_since = None
        self.velocity[:] = 0.0
        self.target = self.position.copy()
