"""The MAVROS subset the pipeline needs, spoken to a PX4 (or the emulator) over MAVLink; ROS-free.

``Bridge`` runs a receive thread and a GCS-heartbeat thread over a ``MavlinkEndpoint``. It keeps
the autopilot state (connected, armed, mode, landed state), hands the local position to
``on_pose`` in ROS conventions (ENU position, FLU body attitude), sends position setpoints, and
sends mode and arming commands answered from the COMMAND_ACK. MAVLink is NED/FRD; ``ned_to_enu``
and ``enu_to_ned`` are the only place where frames are converted.

What comes from the link is checked: a local position, velocity or attitude that is not finite
or beyond ``MAX_POSITION`` / ``MAX_SPEED`` / a unit quaternion's ``QUATERNION_TOLERANCE`` is
dropped and counted, never handed on. A setpoint that is not finite, or farther than
``max_setpoint_distance`` from the last reported position (or sent before any position came),
is refused with ``SetpointError``.
"""
import math
import threading
import time
from dataclasses import dataclass

import numpy as np
from pymavlink.dialects.v20 import common as mavlink
from scipy.spatial.transform import Rotation

from safety_pipeline.sim.vehicle import px4_custom_mode, px4_mode_name

# Both are their own inverse, so one formula converts either way.
_NED_ENU = Rotation.from_matrix([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # world axes
_FRD_FLU = Rotation.from_matrix(np.diag([1.0, -1.0, -1.0]))                           # body axes


def ned_to_enu(position, attitude=None):
    """Local NED position (and FRD->NED attitude, a scipy Rotation) -> ENU (and FLU->ENU)."""
    x, y, z = position
    return np.array([y, x, -z]), None if attitude is None else _NED_ENU * attitude * _FRD_FLU


def enu_to_ned(position, attitude=None):
    """ENU position (and FLU->ENU attitude) -> local NED (and FRD->NED); inverse of ned_to_enu."""
    return ned_to_enu(position, attitude)


MAX_POSITION = 1.0e5          # m from the local origin: farther is no local position of a vehicle
MAX_SPEED = 200.0             # m/s
QUATERNION_TOLERANCE = 0.01   # |norm - 1| of an attitude quaternion from the FCU


def _xyz(values):
    return "(%s)" % ", ".join(f"{v + 0.0:.6g}" for v in values)  # + 0.0: no "-0"


class SetpointError(ValueError):
    """A setpoint the bridge does not send, with the reason."""


def attitude_from_quaternion(x, y, z, w):
    """The Rotation of a ROS quaternion (any scale), None for an unset (all-zero) one; raises
    SetpointError for a non-finite one."""
    if not all(map(math.isfinite, (x, y, z, w))):
        raise SetpointError(f"the orientation ({x}, {y}, {z}, {w}) is not finite")
    norm = math.hypot(x, y, z, w)  # no overflow, whatever the scale
    if norm <= 1e-6:
        return None
    return Rotation.from_quat((x / norm, y / norm, z / norm, w / norm))


# SET_POSITION_TARGET_LOCAL_NED: position (and yaw) only, as MAVROS's setpoint_position sends it.
_POSITION_ONLY = (mavlink.POSITION_TARGET_TYPEMASK_VX_IGNORE | mavlink.POSITION_TARGET_TYPEMASK_VY_IGNORE
                  | mavlink.POSITION_TARGET_TYPEMASK_VZ_IGNORE | mavlink.POSITION_TARGET_TYPEMASK_AX_IGNORE
                  | mavlink.POSITION_TARGET_TYPEMASK_AY_IGNORE | mavlink.POSITION_TARGET_TYPEMASK_AZ_IGNORE
                  | mavlink.POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE)


@dataclass
class AutopilotState:
    connected: bool = False
    armed: bool = False
    guided: bool = False
    manual_input: bool = False
    mode: str = ""
    system_status: int = 0


class Bridge:
    """MAVROS-like client. Callbacks run on the receive thread:

    ``on_state(AutopilotState)`` at every autopilot heartbeat and connection change,
    ``on_extended_state(vtol_state, landed_state)``, ``on_pose(position_enu, attitude_enu,
    velocity_enu)`` at every valid LOCAL_POSITION_NED, ``on_home(position_enu, (latitude, longitude,
    altitude))`` at every valid HOME_POSITION, ``on_text(severity, text)`` for STATUSTEXT,
    ``on_error(what, text)`` for a message dropped as invalid (``rejected_telemetry``), one whose
    handling failed (``malformed``) and a failed read (``receive_errors``). No exception ends the
    receive thread.
    """

    def __init__(self, endpoint, target_system=1, target_component=1, conn_timeout=1.5,
                 command_timeout=2.0, heartbeat_period=1.0, max_setpoint_distance=1000.0, on_state=None,
                 on_extended_state=None, on_pose=None, on_home=None, on_text=None, on_error=None):
        self.endpoint = endpoint
        self.target = (target_system, target_component)
        self.conn_timeout = conn_timeout
        self.command_timeout = command_timeout
        self.heartbeat_period = heartbeat_period
        self.max_setpoint_distance = max_setpoint_distance
        self.on_state = on_state or (lambda state: None)
        self.on_extended_state = on_extended_state or (lambda vtol, landed: None)
        self.on_pose = on_pose or (lambda position, attitude, velocity: None)
        self.on_home = on_home or (lambda position, geo: None)
        self.on_text = on_text or (lambda severity, text: None)
        self.on_error = on_error or (lambda what, text: None)
        self.state = AutopilotState()
        self.attitude = Rotation.identity()  # FRD -> NED, from ATTITUDE_QUATERNION
        self.position = None                 # ENU, the last valid LOCAL_POSITION_NED
        self.last_heard = None
        self.malformed = self.rejected_telemetry = self.receive_errors = 0
        self.start_time = time.monotonic()
        self._stop = threading.Event()
        self._command_lock = threading.Lock()
        self._ack_event = threading.Event()
        self._ack_wanted = None
        self._ack_result = None
        self._threads = [threading.Thread(target=self._receive_loop, daemon=True),
                         threading.Thread(target=self._heartbeat_loop, daemon=True)]

    def start(self):
        for thread in self._threads:
            thread.start()
        return self

    def close(self):
        self._stop.set()
        for thread in self._threads:
            if thread.is_alive():
                thread.join(timeout=2.0)
        self.endpoint.close()

    # ---- to the autopilot ---------------------------------------------------------------------
    def send_setpoint(self, position_enu, attitude_enu=None):
        """A local position setpoint (ENU metres; yaw from the FLU attitude when it is given).

        Raises SetpointError (nothing sent) for a non-finite position, before the first local
        position and farther than ``max_setpoint_distance`` from the last one."""
        if not all(map(math.isfinite, position_enu)):
            raise SetpointError(f"the position {_xyz(position_enu)} is not finite")
        if self.position is None:
            raise SetpointError("no local position from the FCU yet: setpoints are sent once the "
                                "vehicle's position is known")
        distance = math.dist(position_enu, self.position)
        if not distance <= self.max_setpoint_distance:  # also an overflow to inf
            raise SetpointError(f"the position {_xyz(position_enu)} is {distance:.4g} m from the vehicle (at "
                                f"{_xyz(self.position)}), farther than max_setpoint_distance = "
                                f"{self.max_setpoint_distance:g} m")
        position, attitude = enu_to_ned(position_enu, attitude_enu)
        mask = _POSITION_ONLY
        yaw = 0.0
        if attitude is None:
            mask |= mavlink.POSITION_TARGET_TYPEMASK_YAW_IGNORE
        else:
            yaw = attitude.as_euler("ZYX")[0]
        self.endpoint.send(self.endpoint.mav.set_position_target_local_ned_encode(
            self._boot_ms(), *self.target, mavlink.MAV_FRAME_LOCAL_NED, mask,
            *position, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, yaw, 0.0))

    def set_mode(self, mode):
        """Request a PX4 mode string; returns the COMMAND_ACK result, None without an answer.

        Raises ValueError for a string that is not a PX4 mode."""
        custom = px4_custom_mode(mode)
        return self._command(mavlink.MAV_CMD_DO_SET_MODE, mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                             (custom >> 16) & 0xFF, (custom >> 24) & 0xFF)

    def arm(self, value):
        """Arm (True) or disarm (False); returns the COMMAND_ACK result, None without an answer."""
        return self._command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1.0 if value else 0.0)

    def _command(self, command, *params):
        if not self.state.connected:
            return None
        with self._command_lock:  # one command in flight at a time, answered by its own ack
            self._ack_event.clear()
            self._ack_wanted, self._ack_result = command, None
            params = (list(params) + [0.0] * 7)[:7]
            self.endpoint.send(self.endpoint.mav.command_long_encode(*self.target, command, 0, *params))
            self._ack_event.wait(self.command_timeout)
            self._ack_wanted = None
            return self._ack_result

    def _boot_ms(self):
        return int((time.monotonic() - self.start_time) * 1000.0) & 0xFFFFFFFF

    # ---- threads ------------------------------------------------------------------------------
    def _heartbeat_loop(self):
        while not self._stop.is_set():
            self.endpoint.send(self.endpoint.mav.heartbeat_encode(
                mavlink.MAV_TYPE_ONBOARD_CONTROLLER, mavlink.MAV_AUTOPILOT_INVALID, 0, 0,
                mavlink.MAV_STATE_ACTIVE))
            self._stop.wait(self.heartbeat_period)

    def _receive_loop(self):
        while not self._stop.is_set():
            try:
                messages = self.endpoint.receive(timeout=0.05)
            except Exception as error:  # noqa: BLE001 - the thread must outlive any bad read
                if self._stop.is_set():
                    return
                self.receive_errors += 1
                self.on_error("receive", f"reading the link failed: {error!r}")
                self._stop.wait(0.05)  # a lasting fault must not spin
                messages = []
            now = time.monotonic()
            if messages:
                self.last_heard = now
            for message in messages:
                try:
                    self._handle(message)
                except Exception as error:  # noqa: BLE001 - one bad message is dropped, not fatal
                    self.malformed += 1
                    self.on_error(message.get_type(), f"{message.get_type()} dropped: {error!r}")
            # Connected from the vehicle's heartbeat on, until nothing came for conn_timeout s.
            if self.state.connected and now - self.last_heard > self.conn_timeout:
                self.state.connected = False
                self.on_state(self.state)

    def _handle(self, message):
        kind = message.get_type()
        if kind == "HEARTBEAT":
            if (message.get_srcSystem(), message.get_srcComponent()) == self.target and \
                    message.type != mavlink.MAV_TYPE_GCS:
                base = message.base_mode
                self.state.armed = bool(base & mavlink.MAV_MODE_FLAG_SAFETY_ARMED)
                self.state.guided = bool(base & mavlink.MAV_MODE_FLAG_GUIDED_ENABLED)
                self.state.manual_input = bool(base & mavlink.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED)
                self.state.mode = px4_mode_name(message.custom_mode)
                self.state.system_status = message.system_status
                self.state.connected = True
                self.on_state(self.state)
        elif kind == "ATTITUDE_QUATERNION":
            q = (message.q1, message.q2, message.q3, message.q4)
            if self._plausible(kind, q, abs(math.hypot(*q) - 1.0) <= QUATERNION_TOLERANCE):
                self.attitude = Rotation.from_quat(q, scalar_first=True)
        elif kind == "LOCAL_POSITION_NED":
            p, v = (message.x, message.y, message.z), (message.vx, message.vy, message.vz)
            if self._plausible(kind, p + v, math.hypot(*p) <= MAX_POSITION and math.hypot(*v) <= MAX_SPEED):
                position, attitude = ned_to_enu(p, self.attitude)
                velocity, _ = ned_to_enu(v)
                self.position = position
                self.on_pose(position, attitude, velocity)
        elif kind == "HOME_POSITION":
            p, geo = (message.x, message.y, message.z), (message.latitude * 1e-7, message.longitude * 1e-7,
                                                         message.altitude * 1e-3)
            if self._plausible(kind, p + geo, math.hypot(*p) <= MAX_POSITION and abs(geo[0]) <= 90.0
                               and abs(geo[1]) <= 180.0):
                self.on_home(ned_to_enu(p)[0], geo)
        elif kind == "EXTENDED_SYS_STATE":
            self.on_extended_state(message.vtol_state, message.landed_state)
        elif kind == "COMMAND_ACK":  # ours: addressed to us (or to all, as older firmware does)
            if message.command == self._ack_wanted and message.result != mavlink.MAV_RESULT_IN_PROGRESS \
                    and message.target_system in (0, self.endpoint.mav.srcSystem):
                self._ack_result = message.result
                self._ack_event.set()
        elif kind == "STATUSTEXT":
            self.on_text(message.severity, message.text)

    def _plausible(self, kind, values, ok):
        """``ok``, else the message is counted and reported (NaN compares false: not ok)."""
        if not ok:
            self.rejected_telemetry += 1
            self.on_error(kind, f"{kind} with a non-finite or absurd value dropped: {_xyz(values)} (bounds: "
                                f"|position| <= {MAX_POSITION:g} m, |velocity| <= {MAX_SPEED:g} m/s, "
                                f"|quaternion| = 1 +- {QUATERNION_TOLERANCE:g})")
        return ok
