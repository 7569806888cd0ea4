"""A scenario's mission, flown through the MAVROS interface: take-off, survey, engage (ROS-free).

The ``mission:`` section of a scenario YAML (every key optional, unknown keys are errors)::

    mission:
      home: [0.0, 0.0]          # map (ENU) x, y where the vehicle takes off (the local origin)
      takeoff_altitude: 10.0    # m above the ground: take-off and survey height
      survey:                   # the survey path (map metres), one of:
        waypoints: [[x, y], ...]                                  # flown in order, or
        lawnmower: {origin: [x, y], size: [w, h], spacing: 8.0}   # lanes along x, spacing in y
      survey_speed: 2.0         # m/s along the path
      survey_duration: 40.0     # s from the first survey point; the path is flown back and forth
                                # until it is over (0: one pass)
      engage_time: 45.0         # s from the first survey point: engage the landing (hold until then)
      engage: service           # service: call the landing commander's ~engage (std_srvs/Trigger)
                                # offboard: AUTO.LOITER, then the switch to OFFBOARD engages it
                                # land: AUTO.LAND at once (no landing commander)

Without a survey the vehicle holds over home. A scenario or world without a ``mission:`` section
whose people are known gets :func:`auto_survey`'s mission instead: a lawnmower over the box of its
people (their positions and waypoints) plus ``AUTO_MARGIN``, cut to the world's ground where
known, at ``AUTO_ALTITUDE``, lanes along x spaced for the camera's ground footprint there (its
narrower side, less ``AUTO_OVERLAP``, so any heading covers the box), engaged after one pass.
``MissionPlan`` turns the vehicle state into the
setpoint to stream and the one request (mode, arming, engage) to make.
"""
import math
from dataclasses import dataclass, field

import numpy as np

ENGAGES = ("service", "offboard", "land")
_KEYS = ("home", "takeoff_altitude", "survey", "survey_speed", "survey_duration", "engage_time", "engage")


class MissionError(ValueError):
    """A malformed mission section, naming where and what is wrong."""


@dataclass
class Mission:
    home: tuple = (0.0, 0.0)
    altitude: float = 10.0
    speed: float = 2.0
    waypoints: list = field(default_factory=list)  # [(x, y), ...]
    survey_duration: float = 30.0
    engage_time: float = 30.0
    engage: str = "service"


def _number(value, where, low, low_inclusive=True):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or value < low or (value == low and not low_inclusive):
        raise MissionError(f"{where} must be a number {'>=' if low_inclusive else '>'} {low:g}, got {value!r}")
    return float(value)


def _pair(value, where, low=-math.inf, low_inclusive=True):
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise MissionError(f"{where} must be a pair [a, b], got {value!r}")
    return tuple(_number(v, where, low, low_inclusive) for v in value)


def _keys(section, where, known):
    if not isinstance(section, dict):
        raise MissionError(f"{where} must be a mapping, got {type(section).__name__}")
    unknown = sorted(set(map(str, section)) - set(known))
    if unknown:
        raise MissionError(f"{where}: unknown key(s) {', '.join(unknown)} (known: {', '.join(known)})")


def lawnmower(origin, size, spacing):
    """Lanes along x from ``origin`` over ``size`` (w, h), ``spacing`` apart in y, joined at
    alternate ends (a boustrophedon); the last lane lies on the far edge when h is a multiple."""
    (x0, y0), (width, height) = origin, size
    lanes = int(math.floor(height / spacing + 1e-9)) + 1
    points = []
    for lane in range(lanes):
        ends = [(x0, y0 + lane * spacing), (x0 + width, y0 + lane * spacing)]
        points.extend(ends if lane % 2 == 0 else ends[::-1])
    return points


# The automatic survey of a scenario without a mission (auto_survey).
AUTO_ALTITUDE = 10.0   # m, the authors' survey height
AUTO_MARGIN = 5.0      # m around the people's box
AUTO_OVERLAP = 0.2     # share of the footprint that neighbouring lanes see twice
AUTO_SPEED = 3.0       # m/s, the survey speed of the shipped scenarios


def survey_box(points, margin=AUTO_MARGIN, bounds=None):
    """``((x0, y0), (x1, y1))``: the box of ``points`` (x, y) grown by ``margin``, cut to
    ``bounds`` (the same form) when given."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    low, high = points.min(axis=0) - margin, points.max(axis=0) + margin
    if bounds is not None:
        low, high = np.maximum(low, bounds[0]), np.minimum(high, bounds[1])
    return tuple(map(float, low)), tuple(map(float, high))


def auto_survey(points, camera, bounds=None, altitude=AUTO_ALTITUDE, margin=AUTO_MARGIN, overlap=AUTO_OVERLAP):
    """A ``mission:`` section (as a scenario file would hold it) surveying the people at ``points``:
    a lawnmower over :func:`survey_box`, lanes along x ``spacing`` apart and centred in the box,
    ``spacing`` the narrower side of ``camera``'s (a StereoCamera) ground footprint at ``altitude``
    less ``overlap``; one pass, then the landing is engaged."""
    (x0, y0), (x1, y1) = survey_box(points, margin, bounds)
    half_tan = math.tan(camera.hfov / 2.0) * min(camera.width, camera.height) / camera.width
    spacing = 2.0 * altitude * half_tan * (1.0 - overlap)
    lanes = max(1, math.ceil((y1 - y0) / spacing - 1e-9))
    first = (y0 + y1) / 2.0 - (lanes - 1) * spacing / 2.0
    return {"takeoff_altitude": altitude,
            "survey": {"lawnmower": {"origin": [x0, first], "size": [x1 - x0, (lanes - 1) * spacing],
                                     "spacing": spacing}},
            "survey_speed": AUTO_SPEED, "survey_duration": 0.0, "engage_time": 0.0, "engage": "service"}


def parse_mission(section, where="mission"):
    """A ``Mission`` from a scenario's ``mission:`` mapping; raises MissionError naming the key."""
    section = {} if section is None else section
    _keys(section, where, _KEYS)
    mission = Mission()
    if "home" in section:
        mission.home = _pair(section["home"], f"{where}.home")
    if "takeoff_altitude" in section:
        mission.altitude = _number(section["takeoff_altitude"], f"{where}.takeoff_altitude", 0.5)
    if "survey_speed" in section:
        mission.speed = _number(section["survey_speed"], f"{where}.survey_speed", 0.0, low_inclusive=False)
    if "survey_duration" in section:
        mission.survey_duration = _number(section["survey_duration"], f"{where}.survey_duration", 0.0)
    mission.engage_time = mission.survey_duration
    if "engage_time" in section:
        mission.engage_time = _number(section["engage_time"], f"{where}.engage_time", mission.survey_duration)
    if "engage" in section:
        if section["engage"] not in ENGAGES:
            raise MissionError(f"{where}.engage must be one of {', '.join(ENGAGES)}, got {section['engage']!r}")
        mission.engage = section["engage"]
    if "survey" in section:
        survey = section["survey"]
        _keys(survey, f"{where}.survey", ("waypoints", "lawnmower"))
        if len(survey) != 1:
            raise MissionError(f"{where}.survey must hold exactly one of waypoints, lawnmower")
        if "waypoints" in survey:
            points = survey["waypoints"]
            if not isinstance(points, list) or not points:
                raise MissionError(f"{where}.survey.waypoints must be a non-empty list of [x, y]")
            mission.waypoints = [_pair(p, f"{where}.survey.waypoints[{i}]") for i, p in enumerate(points)]
        else:
            pattern, at = survey["lawnmower"], f"{where}.survey.lawnmower"
            _keys(pattern, at, ("origin", "size", "spacing"))
            missing = {"origin", "size", "spacing"} - set(pattern)
            if missing:
                raise MissionError(f"{at}: missing {', '.join(sorted(missing))}")
            mission.waypoints = lawnmower(_pair(pattern["origin"], f"{at}.origin"),
                                          _pair(pattern["size"], f"{at}.size", 0.0),
                                          _number(pattern["spacing"], f"{at}.spacing", 0.0, low_inclusive=False))
    return mission


class Path:
    """A polyline (x, y) walked back and forth at constant speed: ``point(s)`` for arc length s."""

    def __init__(self, points):
        self.points = np.asarray(points, dtype=float).reshape(-1, 2)
        steps = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        self.cumulative = np.concatenate([[0.0], np.cumsum(steps)])
        self.length = float(self.cumulative[-1])

    def point(self, s):
        if self.length == 0.0:
            return self.points[0]
        s = s % (2.0 * self.length)
        if s > self.length:  # on the way back
            s = 2.0 * self.length - s
        return np.array([np.interp(s, self.cumulative, self.points[:, i]) for i in (0, 1)])


# Phases of the mission, published on ~status.
WAIT, TAKEOFF, TRANSIT, SURVEY, HOVER, ENGAGE, HANDED_OVER, LANDING, DONE = (
    "WAIT_FOR_FCU", "TAKEOFF", "TRANSIT", "SURVEY", "HOVER", "ENGAGE", "HANDED_OVER", "LANDING", "DONE")


@dataclass
class Vehicle:
    """What the plan needs from /mavros: state, landed state and position (ENU)."""
    connected: bool
    armed: bool
    mode: str
    on_ground: bool
    position: tuple


class MissionPlan:
    """``update(now, vehicle) -> (setpoint or None, request or None)``; report request outcomes
    with ``done(request, ok)``. Requests: ("mode", NAME), ("arm", True), ("engage",). A request is
    repeated at most every ``retry`` s until it succeeds."""

    def __init__(self, mission, warmup=1.5, tolerance=0.5, retry=1.0, log=print):
        self.mission = mission
        self.warmup = warmup        # s of stream before OFFBOARD is requested (PX4 wants >= 1)
        self.tolerance = tolerance  # m: arrival at the take-off height and at the survey start
        self.retry = retry
        self.log = log
        self.phase = WAIT
        self.phase_since = 0.0
        self.home = None
        self.path = None
        self.survey_start = None
        self.hold = None
        self.stream_since = None
        self.flown = False
        self.loitered = False
        self.now = None
        self.pending = None
        self.last_request = {}

    def done(self, request, ok):
        if self.pending == request:
            self.pending = None
        if ok and request == ("engage",):
            self._enter(HANDED_OVER, "landing commander engaged")
        elif ok and request == ("mode", "AUTO.LAND") and self.phase == ENGAGE:
            self._enter(LANDING, "AUTO.LAND")

    def update(self, now, vehicle):
        self.now = now
        setpoint, request = self._decide(now, vehicle)
        if setpoint is None:
            self.stream_since = None
        elif self.stream_since is None:
            self.stream_since = now
        if request is not None:
            if self.pending is not None or now - self.last_request.get(request, -math.inf) < self.retry:
                request = None
            else:
                self.pending = request
                self.last_request[request] = now
        return setpoint, request

    def _enter(self, phase, reason):
        self.log(f"mission: {self.phase} -> {phase} ({reason})")
        self.phase = phase
        self.phase_since = self.now

    def _offboard(self, now, vehicle, setpoint):
        """Stream ``setpoint``; ask for OFFBOARD after the warm-up, then for arming."""
        streamed = self.stream_since is not None and now - self.stream_since >= self.warmup
        if vehicle.mode != "OFFBOARD":
            return setpoint, ("mode", "OFFBOARD") if streamed else None
        return setpoint, None if vehicle.armed else ("arm", True)

    def _decide(self, now, vehicle):
        if not vehicle.connected:
            return (self.hold, None) if self.phase in (TAKEOFF, TRANSIT, SURVEY, HOVER, ENGAGE) else (None, None)
        x, y, z = vehicle.position
        m = self.mission
        if self.phase == WAIT:
            self.home = (x, y)
            if math.dist(self.home, m.home) > 1.0:
                self.log(f"mission: the vehicle is at ({x:.1f}, {y:.1f}), not at the scenario's home "
                         f"({m.home[0]:g}, {m.home[1]:g}): taking off where it is")
            self.hold = (x, y, m.altitude)
            self._enter(TAKEOFF, f"FCU connected, taking off to {m.altitude:g} m")
            return self.hold, None
        if self.phase == TAKEOFF:
            if vehicle.armed and vehicle.mode == "OFFBOARD" and abs(z - m.altitude) <= self.tolerance:
                self.flown = True
                start = m.waypoints[0] if m.waypoints else self.home
                self.path = Path([self.home, start])
                self._enter(TRANSIT, "at altitude")
            else:
                return self._offboard(now, vehicle, self.hold)
        if self.phase == TRANSIT:
            done, setpoint = self._follow(now, vehicle, once=True)
            if not done:
                return setpoint
            self.path = Path(m.waypoints or [self.home])
            self.survey_start = now
            self._enter(SURVEY, f"survey for {m.survey_duration:g} s")
        if self.phase == SURVEY:
            done, setpoint = self._follow(now, vehicle, once=m.survey_duration == 0.0,
                                          duration=m.survey_duration)
            if not done:
                return setpoint
            self._enter(HOVER, f"survey over, engaging at {m.engage_time:g} s")
        if self.phase == HOVER:
            if now - self.survey_start < self.mission.engage_time:
                return self._offboard(now, vehicle, self.hold)
            self._enter(ENGAGE, f"engaging by {m.engage}")
        if self.phase == ENGAGE:
            return self._engage(now, vehicle)
        if self.phase in (HANDED_OVER, LANDING) and self.flown and vehicle.on_ground and not vehicle.armed:
            self._enter(DONE, "landed and disarmed")
        return None, None

    def _follow(self, now, vehicle, once, duration=0.0):
        """Walk the path at the mission speed: (finished, (setpoint, request))."""
        elapsed = now - self.phase_since
        s = elapsed * self.mission.speed
        finished = s >= self.path.length if once else elapsed >= duration
        if once:
            s = min(s, self.path.length)
        x, y = self.path.point(s)
        self.hold = (float(x), float(y), self.mission.altitude)
        if finished and once:
            finished = math.dist(vehicle.position[:2], self.hold[:2]) <= self.tolerance
        return finished, self._offboard(now, vehicle, self.hold)

    def _engage(self, now, vehicle):
        engage = self.mission.engage
        if engage == "service":
            return self._offboard(now, vehicle, self.hold)[0], ("engage",)
        if engage == "land":
            return self.hold, ("mode", "AUTO.LAND")
        # offboard: the pilot's way: loiter, then switch to OFFBOARD, which engages the commander.
        # The stream goes on until OFFBOARD is confirmed so that PX4 accepts the switch.
        if vehicle.mode == "AUTO.LOITER":
            self.loitered = True
        if not self.loitered:
            return self.hold, ("mode", "AUTO.LOITER")
        if vehicle.mode == "OFFBOARD":
            self._enter(HANDED_OVER, "switched to OFFBOARD")
            return None, None
        return self.hold, ("mode", "OFFBOARD")
