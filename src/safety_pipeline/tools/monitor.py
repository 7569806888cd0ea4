"""Bookkeeping of one simulated mission (ROS-free; docs/nodes/mission_monitor.md).

- :class:`ModuleTimings`: per-module processing times (the nodes' ``~debug`` total_ms), summarised
  as median and 95th percentile.
- :class:`Intrusion`: a walker sent onto the landing commander's active target once the commander
  enters a given state (APPROACH or DESCEND), and again whenever that target moves for a reason
  other than the walker; measures the intrusion (the walker closer than the safety radius to the
  active target) and the commander's reaction (the first update after it with an active target
  at least the safety radius from the walker, no active target, or the commander holding or
  aborting), after which the walker goes back to where it stood. A commander that gives the
  target up before the intrusion because of the walker has *pre-empted*: where it predicts people
  go (its predicted cells within the safety radius of the abandoned target), or what it already
  sees of the walker (then within ``ANTICIPATION_SLACK`` of the radius: the commander's safety
  element may be a square, whose corners reach 1.41 radii, and its map holds a person a detection
  error off, so it may abort just before the ground truth intrudes). The walker then walks on to
  the abandoned target, its arrival within the radius is the intrusion, and the reaction came
  before it. ``reaction_s`` = reaction time - intrusion time, in the times given (sim time);
  negative when pre-empted.
- :func:`touchdown_speed`, :func:`time_to_touchdown`: the walking speed that brings the walker
  onto its goal as the vehicle touches down (``intrude_timing: touchdown``: a passer-by arriving
  in the last seconds of a descent, when the sinking camera no longer sees the safety radius).
- :class:`PeopleInView`: which people (ground truth) came into the camera's image while the
  vehicle flew (:func:`in_view`: a point at the height of a person's middle projected through the
  camera's intrinsics from its pose). A mission in a world with people whose camera saw none of
  them has not exercised the pipeline (run_scenarios: ``not_exercised``).
- :class:`MissionEnd`: the end of a mission: touchdown (landed state ON_GROUND after the vehicle
  was airborne) plus a linger time, or a time limit.
"""
import math

import numpy as np

from safety_pipeline.core.mavros import LANDED_STATE_ON_GROUND as ON_GROUND

# Commander states in which it has given up its target (docs/nodes/landing_commander.md: State machine).
GIVE_UP_STATES = ("HOLD", "ABORT")
# m beyond the safety radius within which a walker heading for the target counts as the cause of
# the commander giving the target up: the kernel (square) element's corners reach 2.83 m for a 2 m
# radius, plus the detector's horizontal error.
ANTICIPATION_SLACK = 1.0


class ModuleTimings:
    """Processing times in ms per module name."""

    def __init__(self):
        self.samples = {}

    def add(self, module, ms):
        if math.isfinite(ms):
            self.samples.setdefault(module, []).append(float(ms))

    def summary(self):
        """``{module: {"median_ms", "p95_ms", "count"}}``."""
        return {module: {"median_ms": float(np.median(v)), "p95_ms": float(np.percentile(v, 95)),
                         "count": len(v)}
                for module, v in sorted(self.samples.items())}


class Intrusion:
    """A walker sent onto the active target from the moment the commander enters ``trigger_state``.

    Until the intrusion the walker is re-sent whenever the active target moves for another reason
    than the walker, so it walks into the radius of the target the commander is flying to,
    whichever that is by then. A target given up to predicted cells, or with the walker already
    within the safety radius + ``ANTICIPATION_SLACK`` of it, is a pre-emption. Once the
    commander has reacted and the walker has intruded, it walks back to where it stood (a
    passer-by), so the mission can end.
    """

    def __init__(self, walker, trigger_state, safety_radius):
        if trigger_state not in ("APPROACH", "DESCEND"):
            raise ValueError(f"trigger state must be APPROACH or DESCEND, got {trigger_state!r}")
        self.walker = walker
        self.trigger_state = trigger_state
        self.safety_radius = safety_radius
        self.goal = None             # the target the walker was last sent to
        self.trigger_time = None
        self.intrusion_time = None
        self.intrusion_state = None  # the commander's state at the intrusion
        self.reaction_time = None
        self.reaction = None         # "retarget", "no target", "HOLD" or "ABORT"
        self.preempted = False       # the reaction came before the intrusion
        self.position = None         # the walker's latest position
        self.start = None            # where the walker stood before it was sent (it goes back there)
        self.sent_back = False
        self.left_goal = False        # the commander had left the goal at its previous update
        self.state = None
        self.active = None           # the commander's active target (x, y) or None

    def on_commander(self, t, state, active, predicted_near=None):
        """A commander update at ``t``: its state, active target ``(x, y)`` or None, and
        ``predicted_near(p)``: whether the commander's latest predicted cells come within the
        safety radius of point p (None: the commander does not predict).

        Returns the goal ``(x, y)`` to send the walker to when it must (re)start walking, else None.
        """
        self.state, self.active = state, None if active is None else tuple(active)
        if self.intrusion_time is None and self.goal is not None and self.reaction_time is None:
            given_up = self._given_up()
            just_left = given_up is not None and not self.left_goal
            self.left_goal = given_up is not None
            # judged at the moment of giving up, not as the walker walks on during a climb back
            seen_near = just_left and self.position is not None \
                and math.dist(self.position, self.goal) < self.safety_radius + ANTICIPATION_SLACK
            if given_up is not None and (seen_near or (predicted_near is not None and predicted_near(self.goal))):
                self.reaction_time, self.reaction, self.preempted = t, given_up, True
        if self.intrusion_time is not None or self.preempted:
            reaction = self._reaction()
            if self.reaction_time is None and reaction is not None:
                self.reaction_time, self.reaction = t, reaction
            if self.reaction_time is not None and self.intrusion_time is not None and not self.sent_back \
                    and self.start is not None:
                self.sent_back = True
                return self.start   # a passer-by: it walks back once the commander has reacted
            return None
        if self.trigger_time is None and state != self.trigger_state:
            return None
        if self.active is None or (self.goal is not None and math.dist(self.active, self.goal) < 0.5):
            return None
        if self.trigger_time is None:
            self.trigger_time = t
        self.goal, self.left_goal = self.active, False
        return self.goal

    def on_walker(self, t, position):
        """The walker's ground-truth position at ``t``."""
        self.position = tuple(position)
        if self.trigger_time is None:
            self.start = self.position
        if self.trigger_time is None or self.intrusion_time is not None:
            return
        # Pre-empted: the intrusion is the walker's arrival at the target the commander gave up.
        target = self.goal if self.preempted else self.active
        if target is not None and (self.preempted or self.state not in GIVE_UP_STATES) \
                and math.dist(self.position, target) < self.safety_radius:
            self.intrusion_time, self.intrusion_state = t, self.state

    def _given_up(self):
        """How the commander has left the goal (the target the walker was sent to), or None."""
        if self.state in GIVE_UP_STATES:
            return self.state
        if self.active is None:
            return "no target" if self.state != "LANDED" else None
        return "retarget" if math.dist(self.active, self.goal) >= 0.5 else None

    def _reaction(self):
        """How the commander has given up the intruded target, or None while it keeps it."""
        if self.state in GIVE_UP_STATES:
            return self.state
        if self.active is None:
            return "no target" if self.state != "LANDED" else None
        if math.dist(self.active, self.position) >= self.safety_radius:
            return "retarget"
        return None

    @property
    def reaction_s(self):
        """Reaction time after the intrusion (s, negative when pre-empted); None before both happened."""
        if self.intrusion_time is None or self.reaction_time is None:
            return None
        return self.reaction_time - self.intrusion_time

    def summary(self):
        return {"walker": self.walker, "trigger_state": self.trigger_state, "goal": self.goal,
                "trigger_time": self.trigger_time, "intrusion_time": self.intrusion_time,
                "intrusion_state": self.intrusion_state, "reaction_time": self.reaction_time,
                "reaction": self.reaction, "preempted": self.preempted, "reaction_s": self.reaction_s}


def touchdown_speed(walker, goal, time_left, slowest=0.3, fastest=2.0):
    """m/s that brings a walker at ``walker`` (x, y) onto ``goal`` in ``time_left`` s (until the
    vehicle's touchdown), within a person's walking speeds [``slowest``, ``fastest``]."""
    return min(max(math.dist(walker, goal) / max(time_left, 1e-3), slowest), fastest)


def time_to_touchdown(vehicle, target, approaching, approach_speed, land_speed):
    """s until a vehicle at ``vehicle`` (x, y, z) touches down on ``target`` (x, y): the rest of
    the approach flight at ``approach_speed`` (when ``approaching``), then the descent at
    ``land_speed``."""
    flight = math.dist(vehicle[:2], target) / approach_speed if approaching else 0.0
    return flight + max(vehicle[2], 0.0) / land_speed


def near_cells(mask, meta, point, radius):
    """Whether a True cell of ``mask`` (a grid with ``meta``'s geometry) has its centre within
    ``radius`` of map point ``point``."""
    rows, cols = np.nonzero(np.asarray(mask, bool))
    if not len(rows):
        return False
    x, y = meta.cell_centers(rows, cols)
    return bool(np.min(np.hypot(x - point[0], y - point[1])) <= radius)


BODY_CENTRE = 0.9   # m above the ground: the point of a person that counts as seen


def in_view(points, T_map_optical, K, width, height):
    """Mask of the map points ``points`` (n, 3) that a pinhole camera at ``T_map_optical`` (4x4,
    z along the view) with intrinsics ``K`` (3x3) images inside its ``width`` x ``height`` pixels."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    T = np.asarray(T_map_optical, dtype=float)
    local = (points - T[:3, 3]) @ T[:3, :3]   # R^T (p - t), row-wise
    z = local[:, 2]
    ahead = z > 1e-6
    with np.errstate(divide="ignore", invalid="ignore"):
        pixels = local @ np.asarray(K, dtype=float).T
        u, v = pixels[:, 0] / z, pixels[:, 1] / z
    return ahead & (u >= 0.0) & (u < width) & (v >= 0.0) & (v < height)


class PeopleInView:
    """The people of a world (the most seen in one ground-truth message) and those that came into
    the camera's image at least once."""

    def __init__(self):
        self.people = 0
        self.seen = set()

    def update(self, names, positions, T_map_optical, K, width, height):
        """Ground-truth ``names`` at ``positions`` (n, 2), the camera at ``T_map_optical`` then."""
        self.people = max(self.people, len(names))
        if not len(names):
            return
        positions = np.asarray(positions, dtype=float).reshape(-1, 2)
        points = np.column_stack([positions, np.full(len(positions), BODY_CENTRE)])
        mask = in_view(points, T_map_optical, K, width, height)
        self.seen.update(name for name, visible in zip(names, mask) if visible)

    def summary(self):
        return {"people": self.people, "people_seen": len(self.seen)}


class MissionEnd:
    """Decides when a mission is over: ``linger`` s after touchdown, or at ``max_duration``."""

    def __init__(self, max_duration, linger):
        self.max_duration = max_duration
        self.linger = linger
        self.airborne = False
        self.touchdown_time = None

    def on_landed_state(self, t, landed_state):
        if landed_state != ON_GROUND and landed_state != 0:
            self.airborne = True
        elif landed_state == ON_GROUND and self.airborne and self.touchdown_time is None:
            self.touchdown_time = t

    def reason(self, t):
        """``"touchdown"``, ``"timeout"`` or None while the mission goes on."""
        if self.touchdown_time is not None and t >= self.touchdown_time + self.linger:
            return "touchdown"
        if t >= self.max_duration:
            return "timeout"
        return None
