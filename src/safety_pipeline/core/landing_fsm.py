"""The landing state machine, ROS-free: FCU status, pose and maps in, setpoints and mode requests out.

States
    IDLE      not engaged. With ``engage_on_offboard`` (the authors' way) a pilot's switch to
              OFFBOARD engages, so while armed and not in OFFBOARD it streams a hold setpoint at
              the vehicle (PX4 accepts the switch only with a stream); otherwise it is silent.
    HOLD      engaged, holding position: no fresh map or no candidate; keeps searching.
    APPROACH  flying to the target at ``approach_altitude``; OFFBOARD requested once the stream
              has run ``offboard_warmup`` s; an invalidated target is replaced by the best one of
              the latest map at once; a stale map -> HOLD.
    DESCEND   arrived within ``arrival_tolerance`` over a target seen afresh (no cell of its safety
              radius only remembered free: ``seen_afresh``; else the approach hovers there until the
              camera has seen it again): AUTO.LAND (``descent: auto_land``) or a
              controlled OFFBOARD descent at ``descent_rate``; the target is re-validated on every
              map; a target turned unsafe, a person predicted there before touchdown (below) or a
              stale map -> ABORT. In the last part of the descent, the one it covers within
              ``max_descent_map_age``, a map older than that pauses it (OFFBOARD, holding the
              altitude) until a fresher one comes: the touchdown is made on a map at most that
              old (see :func:`descent_map_age`).
    ABORT     OFFBOARD, climb back to ``approach_altitude`` over the current position, then
              APPROACH (which retargets).
    LANDED    ``landed_state == ON_GROUND`` during DESCEND; commands nothing until the pilot arms
              again (a new flight), which returns to IDLE.

Failsafes: FCU not connected -> command nothing; a pilot's mode change away from the mode the
machine asked for (once the FCU had confirmed it) -> IDLE; disarmed -> IDLE (LANDED from DESCEND).
The machine never arms and never takes off: it engages only when armed and not on the ground; with
the landed state unknown (no extended_state, e.g. the authors' bags) only the pilot's own switch to
OFFBOARD engages, not ``engage()`` nor ``auto_engage``.
Prediction (beyond the paper, optional): with ``on_tracks`` given the tracked people's paths, a
descent also aborts when a person's predicted path comes within the safety radius of the target
between now and the expected touchdown (altitude / descent speed, :meth:`touchdown_in`). The
descent's own re-check only sees what the sinking camera sees, and near the ground it sees less
than the safety radius: a walker arriving in the last seconds is caught only by prediction. (The
choice of targets and the approach leave those paths to the map: the commander marks them there.)
Reach: the machine never selects nor flies to a target farther than ``max_target_distance``
(horizontally) from the vehicle, whatever a map says.
Time comes from the injected ``clock`` (seconds), so every transition is testable; a map's
observation time is never taken as later than its arrival (the node refuses stamps from the future
or from another clock by ``core.stamps.stamp_problem``).
"""
import math
from dataclasses import dataclass
from typing import Optional, Tuple

from safety_pipeline.core.mavros import (AUTO_LAND, FAILSAFE_LOITER, LANDED_STATE_ON_GROUND, LANDED_STATE_UNDEFINED,
                                         OFFBOARD)

IDLE, HOLD, APPROACH, DESCEND, ABORT, LANDED = "IDLE", "HOLD", "APPROACH", "DESCEND", "ABORT", "LANDED"
FAILSAFE_WINDOW = 3.0  # s after the FCU link is back in which AUTO.LOITER counts as that failsafe
DESCENTS = ("auto_land", "offboard")
PREDICTED_INTRUSION = "person predicted at the target before touchdown"
WAITING_FOR_A_FRESH_VIEW = "over the target, only remembered free: waiting to see it afresh"


@dataclass(frozen=True)
class FsmConfig:
    approach_altitude: float = 10.0
    arrival_tolerance: float = 0.3
    map_timeout: float = 3.0
    descent: str = "auto_land"
    descent_rate: float = 1.0
    land_speed: float = 0.7          # AUTO.LAND's descent speed (PX4 MPC_LAND_SPEED), for the touchdown time
    touchdown_margin: float = 2.0    # s after the expected touchdown that a predicted path must stay clear
    offboard_warmup: float = 1.0
    request_interval: float = 1.0
    engage_on_offboard: bool = True
    auto_engage: bool = False
    max_target_distance: float = 100.0   # m, horizontal, vehicle to target
    max_descent_map_age: float = 2.0 / 1.5   # s, descent_map_age(safety_dist 2 m, walking_speed 1.5 m/s)


def descent_map_age(safety_dist, walking_speed):
    """The oldest map (s since its newest observation) on which a descent may go on: the time a
    person walking at ``walking_speed``, unseen since that observation, takes from the safety
    radius to the target. On an older map such a person may already stand on the target."""
    return safety_dist / walking_speed


@dataclass(frozen=True)
class FcuStatus:
    connected: bool = False
    armed: bool = False
    mode: str = ""
    landed_state: int = 0


@dataclass(frozen=True)
class Command:
    """What to send this tick: a position setpoint (x, y, z) and/or a mode request."""

    setpoint: Optional[Tuple[float, float, float]] = None
    mode: Optional[str] = None


class LandingStateMachine:
    def __init__(self, config, clock):
        if config.descent not in DESCENTS:
            raise ValueError(f"descent must be one of {', '.join(DESCENTS)}, got {config.descent!r}")
        self.config = config
        self.clock = clock
        self.state = IDLE
        self.reason = "start"
        self.target = None           # (x, y) of the active target
        self.targets = []            # (x, y) of the latest map, best first
        self.is_free = None          # is_free(x, y) on the latest map
        self.unobstructed = None     # unobstructed(x, y): no observed obstacle within the radius
        self.seen_afresh = None      # seen_afresh(x, y): no cell within the radius only remembered free
        self.paths_reach = None      # paths_reach((x, y), start, end): a person predicted within the radius
        self.last_map_time = None
        self.last_observation_time = None
        self.fcu = FcuStatus()
        self.previous_fcu = self.fcu
        self.pose = None
        self.hold_point = None
        self.stream_since = None
        self.expected_mode = None
        self.mode_confirmed = False
        self.last_request = -math.inf
        self.requested_at = {}       # mode -> clock time of the machine's latest request for it
        self.link_down = False       # the FCU link is lost while engaged
        self.link_back_at = None     # clock time the link came back after such a loss
        self.descent_z = None         # the offboard descent's altitude setpoint
        self.descent_tick = None      # clock time descent_z was last lowered
        self.pause_z = None           # altitude held while the descent is paused on an old map

    # ------------------------------------------------------------------ inputs
    def on_map(self, targets, is_free, unobstructed, observed_at=None, seen_afresh=None):
        """A processed map: its ranked targets (x, y), its safety test ``is_free(x, y)`` (observed
        free within the safety radius), ``unobstructed(x, y)`` (no observed obstacle within it),
        ``observed_at``, the clock time of its newest observation (None: the map is as new as its
        arrival), and ``seen_afresh(x, y)`` (None: every cell is fresh). A map that keeps arriving
        without new observations goes stale all the same."""
        self.last_map_time = self.clock()
        self.last_observation_time = self.last_map_time if observed_at is None else min(observed_at, self.last_map_time)
        self.targets = [tuple(map(float, t)) for t in targets]
        self.is_free, self.unobstructed, self.seen_afresh = is_free, unobstructed, seen_afresh

    def on_tracks(self, paths_reach):
        """The tracked people's predicted paths: ``paths_reach((x, y), start, end)`` tells whether one
        comes within the safety radius of (x, y) between clock times ``start`` and ``end``."""
        self.paths_reach = paths_reach

    def engage(self):
        """Start a landing (the ~engage service). Returns (success, message)."""
        if self.state != IDLE:
            return False, f"already engaged (state {self.state})"
        refusal = self._engage_refusal(by_pilot=False)
        if refusal:
            return False, refusal
        self._enter(HOLD, "engaged")
        return True, "engaged"

    def map_fresh(self):
        if self.last_map_time is None:
            return False
        now, timeout = self.clock(), self.config.map_timeout
        return now - self.last_map_time <= timeout and now - self.last_observation_time <= timeout

    # ------------------------------------------------------------------ the tick
    def step(self, fcu, pose):
        """One control tick: ``fcu`` status, vehicle ``pose`` (x, y, z) or None -> Command."""
        if self.state == LANDED and fcu.armed and not self.fcu.armed:
            self._enter(IDLE, "armed again after landing")
        self.previous_fcu, self.fcu, self.pose = self.fcu, fcu, pose
        command = self._decide(fcu, pose)
        if command.setpoint is None:
            self.stream_since = None
        elif self.stream_since is None:
            self.stream_since = self.clock()
        return command

    def _decide(self, fcu, pose):
        if not fcu.connected:
            self.link_down = self.link_down or self.state not in (IDLE, LANDED)
            return Command()
        if self.link_down:
            self.link_down, self.link_back_at = False, self.clock()
        if pose is None:
            return Command()
        self._watch_pilot_and_arming(fcu)
        if self.state == LANDED:
            return Command()
        if self.state == IDLE:
            if not self._should_auto_engage(fcu):
                # The pre-stream a pilot's switch to OFFBOARD needs; silent when that switch does
                # not engage, or while another controller flies in OFFBOARD.
                prestream = fcu.armed and self.config.engage_on_offboard and fcu.mode != OFFBOARD
                return Command(setpoint=tuple(pose)) if prestream else Command()
            self._enter(HOLD, "pilot switched to OFFBOARD" if fcu.mode == OFFBOARD else "auto engage")
        handler = {HOLD: self._hold, APPROACH: self._approach, DESCEND: self._descend, ABORT: self._abort}
        return handler[self.state](fcu, pose)

    # ------------------------------------------------------------------ states
    def _hold(self, fcu, pose):
        if self.map_fresh():
            target = self._valid_target()
            if target is not None:
                self.target = target
                self._enter(APPROACH, "target selected")
                return self._approach(fcu, pose)
        if self.hold_point is None:
            self.hold_point = tuple(pose)
        return self._offboard(self.hold_point)

    def _approach(self, fcu, pose):
        if not self.map_fresh():
            return self._to_hold(pose, "map stale")
        if not self._target_valid():
            replacement = self._valid_target()
            if replacement is None:
                return self._to_hold(pose, "target lost, no candidate")
            self.target = replacement
            self.reason = "retarget"
        setpoint = (self.target[0], self.target[1], self.config.approach_altitude)
        if fcu.mode == OFFBOARD and _distance(pose, setpoint) <= self.config.arrival_tolerance:
            if self.seen_afresh is None or self.seen_afresh(*self.target):
                self._enter(DESCEND, "arrived")
                return self._descend(fcu, pose)
            self.reason = WAITING_FOR_A_FRESH_VIEW
        return self._offboard(setpoint)

    def _descend(self, fcu, pose):
        if fcu.landed_state == LANDED_STATE_ON_GROUND:
            self._enter(LANDED, "on ground")
            return Command()
        if not self.map_fresh():
            return self._to_abort(pose, "map stale during descent")
        # The target was observed free within the safety radius when the descent began; from
        # then on only an observed obstacle within the radius aborts (the sinking camera sees
        # less and less around the target, and what it no longer sees expires to unknown).
        if not self.unobstructed(*self.target):
            return self._to_abort(pose, "target unsafe during descent")
        now = self.clock()
        if self.paths_reach is not None and self.paths_reach(self.target, now, now + self.touchdown_in(pose[2])):
            return self._to_abort(pose, PREDICTED_INTRUSION)
        elapsed, self.descent_tick = now - self.descent_tick, now
        age, limit = now - self.last_observation_time, self.config.max_descent_map_age
        # Higher up every new map re-checks the target before the ground is near (a map older
        # than map_timeout aborts); the touchdown itself must not be made on an older map.
        if age > limit and self.time_to_ground(pose[2]) <= limit:
            if self.pause_z is None:
                self.pause_z = pose[2]
                self.reason = f"descent paused: map {age:.2f} s old (max_descent_map_age " \
                              f"{self.config.max_descent_map_age:.2f} s)"
            return self._offboard((self.target[0], self.target[1], self.pause_z))
        if self.pause_z is not None:
            self.pause_z, self.reason = None, "descent resumed"
        if self.config.descent == "offboard":
            self.descent_z = max(0.0, self.descent_z - self.config.descent_rate * elapsed)
            return self._offboard((self.target[0], self.target[1], self.descent_z))
        # The stream goes on during AUTO.LAND so that an abort can switch back to OFFBOARD at once.
        return self._request((self.target[0], self.target[1], pose[2]), AUTO_LAND, wait_for_stream=False)

    def _abort(self, fcu, pose):
        setpoint = self.hold_point
        if fcu.mode == OFFBOARD and abs(pose[2] - setpoint[2]) <= self.config.arrival_tolerance:
            self._enter(APPROACH, "climbed back")
            return self._approach(fcu, pose)
        return self._offboard(setpoint)

    # ------------------------------------------------------------------ helpers
    def _to_hold(self, pose, reason):
        self._enter(HOLD, reason)
        self.hold_point = tuple(pose)
        return self._offboard(self.hold_point)

    def _to_abort(self, pose, reason):
        self._enter(ABORT, reason)
        self.hold_point = (pose[0], pose[1], self.config.approach_altitude)
        return self._offboard(self.hold_point)

    def _enter(self, state, reason):
        if state != self.state:
            self.state = state
            self.reason = reason
            if state == HOLD:
                self.hold_point = None
            if state == DESCEND:
                self.descent_z, self.descent_tick, self.pause_z = self.config.approach_altitude, self.clock(), None
            if state in (IDLE, LANDED):
                self._expect(None)

    def _offboard(self, setpoint):
        return self._request(setpoint, OFFBOARD, wait_for_stream=True)

    def _request(self, setpoint, mode, wait_for_stream):
        """Stream ``setpoint`` and ask for ``mode`` when the FCU is not in it (rate-limited)."""
        self._expect(mode)
        now = self.clock()
        if self.fcu.mode == mode:
            self.mode_confirmed = True
            return Command(setpoint=setpoint)
        streamed = self.stream_since is not None and now - self.stream_since >= self.config.offboard_warmup
        if (streamed or not wait_for_stream) and now - self.last_request >= self.config.request_interval:
            self.last_request = self.requested_at[mode] = now
            return Command(setpoint=setpoint, mode=mode)
        return Command(setpoint=setpoint)

    def _expect(self, mode):
        if mode != self.expected_mode:
            self.expected_mode = mode
            self.mode_confirmed = False
            self.last_request = -math.inf

    def _watch_pilot_and_arming(self, fcu):
        if self.state in (IDLE, LANDED):
            return
        if not fcu.armed:
            self._enter(LANDED if self.state == DESCEND else IDLE, "disarmed")
        elif self.mode_confirmed and fcu.mode != self.expected_mode:
            if self.clock() - self.requested_at.get(fcu.mode, -math.inf) <= self.config.request_interval:
                # The machine's own request for that mode, already on its way when the machine
                # changed its mind (a descent aborted in the tick after it began), took effect late:
                # not the pilot. Ask for the expected mode again at once.
                self.mode_confirmed, self.last_request = False, -math.inf
            elif fcu.mode == FAILSAFE_LOITER and self.link_back_at is not None \
                    and self.clock() - self.link_back_at <= FAILSAFE_WINDOW:
                # PX4's own failsafe for the setpoint stream lost with the link, not the pilot:
                # hold where the vehicle is and resume (OFFBOARD again after a second of stream).
                self.link_back_at, self.mode_confirmed, self.last_request = None, False, -math.inf
                self._to_hold(self.pose, f"FCU link back, vehicle in failsafe {fcu.mode}: resuming")
            else:
                self._enter(IDLE, f"pilot switched to {fcu.mode}")

    def _engage_refusal(self, by_pilot):
        if not self.fcu.connected:
            return "FCU not connected"
        if not self.fcu.armed:
            return "vehicle not armed (the landing commander never arms)"
        if self.fcu.landed_state == LANDED_STATE_ON_GROUND:
            return "vehicle on the ground (the landing commander never takes off)"
        if self.fcu.landed_state == LANDED_STATE_UNDEFINED and not by_pilot:
            return "landed state unknown (no extended_state): only the pilot's switch to OFFBOARD engages"
        return ""

    def _should_auto_engage(self, fcu):
        # The pilot's *switch* into OFFBOARD engages, seen from a connected non-OFFBOARD mode; a
        # vehicle already flown in OFFBOARD by another controller (a mission's take-off) does not.
        switched = self.previous_fcu.connected and self.previous_fcu.mode != OFFBOARD and fcu.mode == OFFBOARD
        by_pilot = self.config.engage_on_offboard and switched
        return (self.config.auto_engage or by_pilot) and not self._engage_refusal(by_pilot)

    def within_reach(self, target, pose):
        """Whether ``target`` (x, y) lies within ``max_target_distance`` of ``pose`` (x, y, ...)."""
        return math.hypot(target[0] - pose[0], target[1] - pose[1]) <= self.config.max_target_distance

    def _usable(self, target):
        return self.is_free is not None and self.is_free(*target) and self.within_reach(target, self.pose)

    def _target_valid(self):
        return self.target is not None and self._usable(self.target)

    def _valid_target(self):
        return next((target for target in self.targets if self._usable(target)), None)

    def time_to_ground(self, altitude):
        """s until a descent from ``altitude`` touches down (AUTO.LAND at ``land_speed``, an offboard
        descent at ``descent_rate``)."""
        speed = self.config.descent_rate if self.config.descent == "offboard" else self.config.land_speed
        return max(altitude, 0.0) / speed

    def touchdown_in(self, altitude):
        """:meth:`time_to_ground` plus ``touchdown_margin``."""
        return self.time_to_ground(altitude) + self.config.touchdown_margin


def _distance(a, b):
    return math.sqrt(sum((p - q) ** 2 for p, q in zip(a, b)))
