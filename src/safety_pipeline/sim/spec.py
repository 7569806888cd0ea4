"""What a scenario is made of: people (standing or walking), their defaults, checked numbers.

Shared by the YAML loader (:mod:`.scenario`) and the SDF importer (:mod:`.sdf`).
"""
import math
from dataclasses import dataclass, field
from pathlib import Path


class ScenarioError(ValueError):
    """A scenario or world file that cannot be used; the message names file, element and fault."""


# The authors' SP2 walkers (libPedestrianSFMPlugin): used where a file leaves a value out.
DEFAULT_WEIGHTS = {"goal": 2.0, "obstacle": 80.0, "social": 15.0,
                   "group_gaze": 3.0, "group_coh": 2.0, "group_rep": 1.0}
WALKER_VELOCITY = 0.9
WALKER_RADIUS = 0.4
PEOPLE_DISTANCE = 6.0
STANDING_RADIUS = 0.3


@dataclass
class PersonSpec:
    """One person of a scenario: standing when ``waypoints`` is empty, else a walker."""
    name: str
    position: tuple
    radius: float = STANDING_RADIUS
    yaw: float = 0.0
    waypoints: list = field(default_factory=list)
    cyclic: bool = True
    velocity: float = WALKER_VELOCITY
    people_distance: float = PEOPLE_DISTANCE
    weights: dict = field(default_factory=lambda: dict(DEFAULT_WEIGHTS))
    group: str = ""
    start_time: float = 0.0   # s of sim time the walker stands before it walks

    @property
    def walking(self):
        return bool(self.waypoints)


@dataclass
class Scenario:
    source: Path
    people: list
    ground_seed: int = 0
    camera: dict = field(default_factory=dict)
    mission: dict = None      # the file's mission section; None: it has none
    warnings: list = field(default_factory=list)
    bounds: tuple = None      # ((x0, y0), (x1, y1)) of the ground where the world says, else None


def finite(value, where, what="a number"):
    """``value`` as a finite float, or ScenarioError at ``where``."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ScenarioError(f"{where}: expected {what}, got {value!r}") from None
    if isinstance(value, bool) or not math.isfinite(number):
        raise ScenarioError(f"{where}: expected {what}, got {value!r}")
    return number


def positive(value, where):
    number = finite(value, where, "a positive number")
    if number <= 0:
        raise ScenarioError(f"{where}: expected a positive number, got {value!r}")
    return number


def non_negative(value, where):
    number = finite(value, where, "a number >= 0")
    if number < 0:
        raise ScenarioError(f"{where}: expected a number >= 0, got {value!r}")
    return number
