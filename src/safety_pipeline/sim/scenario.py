"""Scenarios of the embedded simulator: who stands and walks where, the ground, the camera, the mission.

A scenario comes from a YAML file (``config/scenarios/*.yaml``, format below) or directly from a
Gazebo SDF world (``.world`` / ``.sdf``, see :mod:`safety_pipeline.sim.sdf`). Any malformed input
raises :class:`ScenarioError` naming the file, the element and what is wrong.

YAML format (every section optional; unknown keys are errors, so typos do not pass silently)::

    sdf: ../worlds/crowd.world   # import the people of a Gazebo world (path relative to this file)
    ground: {seed: 7}            # procedural ground texture seed (int); extent: [[x0, y0], [x1, y1]]
                                 # the world's ground where it ends (the automatic survey stays on it)
    people:                      # standing people
      - {name: p0, position: [x, y], yaw: 0.0, radius: 0.3}
    walkers:                     # social-force pedestrians (the keys of libPedestrianSFMPlugin)
      - name: w0
        position: [x, y]         # start
        waypoints: [[x, y], ...] # visited in order, or instead:
        wander: {area: [[x0, y0], [x1, y1]], points: 8, seed: 0}  # random waypoints in the area
        start_time: 0.0          # s of sim time it stands still before it walks
        cyclic: true             # back to the first after the last (else stop at the last)
        velocity: 0.9            # desired speed, m/s
        radius: 0.4              # m
        people_distance: 6.0     # m, others farther away exert no force
        group: friends           # walkers with the same label walk as a group
        weights: {goal: 2.0, obstacle: 80.0, social: 15.0,
                  group_gaze: 3.0, group_coh: 2.0, group_rep: 1.0}
    camera: {...}                # overrides of sim_world's camera parameters (hfov, baseline, ...)
    mission: {...}               # read by the mission driver (format in docs/nodes/mission_driver.md); without it a
                                 # world with people gets an automatic survey (mission.auto_survey)

Positions are metres in the ENU ``map`` frame on the ground plane z = 0.
"""
from pathlib import Path

import numpy as np
import yaml

from safety_pipeline.sim.camera import StereoCamera
from safety_pipeline.sim.mission import auto_survey
from safety_pipeline.sim.sdf import ground_extent, load_sdf
from safety_pipeline.sim.spec import (DEFAULT_WEIGHTS, PEOPLE_DISTANCE, STANDING_RADIUS, WALKER_RADIUS,
                                      WALKER_VELOCITY, PersonSpec, Scenario, ScenarioError, finite,
                                      non_negative, positive)

# The sim_world parameters a scenario's camera section may set (docs/nodes/sim_world.md).
CAMERA_KEYS = ("width", "height", "hfov", "baseline", "camera_rate", "mount_xyz")


def load_scenario(path):
    """A :class:`Scenario` from a YAML scenario or a Gazebo SDF world, by the file's suffix."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"{path}: no such file")
    if path.suffix in (".world", ".sdf"):
        people, warnings = load_sdf(path)
        scenario = Scenario(source=path, people=people, warnings=warnings, bounds=ground_extent(path))
    elif path.suffix in (".yaml", ".yml"):
        scenario = _load_yaml(path)
    else:
        raise ScenarioError(f"{path}: unknown kind of file (expected .yaml, .yml, .world or .sdf)")
    if scenario.mission is None and scenario.people:
        scenario.mission = automatic_mission(scenario)
    return scenario


def automatic_mission(scenario):
    """The mission of a scenario without one: :func:`~safety_pipeline.sim.mission.auto_survey` over
    every position and waypoint of its people, with the scenario's camera, on its ground."""
    points = [p.position for p in scenario.people] + [w for p in scenario.people for w in p.waypoints]
    default, where = StereoCamera(), f"{scenario.source}: camera"
    width, height = (_count(scenario.camera.get(k, getattr(default, k)), f"{where}.{k}", 1) for k in ("width", "height"))
    camera = StereoCamera(width, height, positive(scenario.camera.get("hfov", default.hfov), where + ".hfov"))
    return auto_survey(points, camera, scenario.bounds)


def _mapping(value, where, known=None):
    """``value`` as a dict whose keys are all in ``known`` (any keys when ``known`` is None)."""
    if not isinstance(value, dict):
        raise ScenarioError(f"{where}: expected a mapping, got {type(value).__name__}")
    unknown = sorted(set(map(str, value)) - set(known)) if known is not None else []
    if unknown:
        raise ScenarioError(f"{where}: unknown key {unknown[0]!r} (known: {', '.join(known)})")
    return value


def _point(value, where):
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ScenarioError(f"{where}: expected [x, y], got {value!r}")
    return (finite(value[0], where + "[0]"), finite(value[1], where + "[1]"))


def _list(value, where):
    if not isinstance(value, list):
        raise ScenarioError(f"{where}: expected a list, got {type(value).__name__}")
    return value


_PERSON_KEYS = ("name", "position", "yaw", "radius")
_WALKER_KEYS = ("name", "position", "yaw", "radius", "waypoints", "wander", "cyclic", "velocity",
                "people_distance", "group", "weights", "start_time")
_WANDER_KEYS = ("area", "points", "seed")


def _count(value, where, low):
    """``value`` as an int >= ``low``, or ScenarioError at ``where``."""
    if not isinstance(value, int) or isinstance(value, bool) or value < low:
        raise ScenarioError(f"{where}: expected an integer >= {low}, got {value!r}")
    return value


def _box(value, where):
    """``((x0, y0), (x1, y1))`` from ``[[x0, y0], [x1, y1]]`` with x0 < x1 and y0 < y1."""
    corners = _list(value, where)
    if len(corners) != 2:
        raise ScenarioError(f"{where}: expected [[x0, y0], [x1, y1]], got {value!r}")
    low, high = (_point(corner, f"{where}[{i}]") for i, corner in enumerate(corners))
    if not (low[0] < high[0] and low[1] < high[1]):
        raise ScenarioError(f"{where}: expected x0 < x1 and y0 < y1, got {value!r}")
    return low, high


def _wander(entry, where):
    """``points`` random waypoints (numpy default_rng(``seed``)) uniform in the box ``area``."""
    _mapping(entry, where, _WANDER_KEYS)
    if "area" not in entry:
        raise ScenarioError(f"{where}: missing key 'area'")
    low, high = _box(entry["area"], where + ".area")
    rng = np.random.default_rng(_count(entry.get("seed", 0), where + ".seed", 0))
    points = rng.uniform(low, high, (_count(entry.get("points", 8), where + ".points", 1), 2))
    return [(round(float(x), 3), round(float(y), 3)) for x, y in points]


def _person(entry, where, walker):
    _mapping(entry, where, _WALKER_KEYS if walker else _PERSON_KEYS)
    if "position" not in entry:
        raise ScenarioError(f"{where}: missing key 'position'")
    spec = PersonSpec(name=str(entry.get("name", where)),
                      position=_point(entry["position"], where + ".position"),
                      yaw=finite(entry.get("yaw", 0.0), where + ".yaw"),
                      radius=positive(entry.get("radius", WALKER_RADIUS if walker else STANDING_RADIUS),
                                      where + ".radius"))
    if not walker:
        return spec
    if ("waypoints" in entry) == ("wander" in entry):
        raise ScenarioError(f"{where}: a walker needs exactly one of 'waypoints', 'wander'")
    if "wander" in entry:
        spec.waypoints = _wander(entry["wander"], where + ".wander")
    else:
        waypoints = _list(entry["waypoints"], where + ".waypoints")
        if not waypoints:
            raise ScenarioError(f"{where}.waypoints: a walker needs at least one waypoint")
        spec.waypoints = [_point(p, f"{where}.waypoints[{i}]") for i, p in enumerate(waypoints)]
    spec.start_time = non_negative(entry.get("start_time", 0.0), where + ".start_time")
    cyclic = entry.get("cyclic", True)
    if not isinstance(cyclic, bool):
        raise ScenarioError(f"{where}.cyclic: expected true or false, got {cyclic!r}")
    spec.cyclic = cyclic
    spec.velocity = positive(entry.get("velocity", WALKER_VELOCITY), where + ".velocity")
    spec.people_distance = positive(entry.get("people_distance", PEOPLE_DISTANCE), where + ".people_distance")
    spec.group = str(entry.get("group", ""))
    weights = _mapping(entry.get("weights", {}), where + ".weights", tuple(DEFAULT_WEIGHTS))
    for key, value in weights.items():
        spec.weights[key] = non_negative(value, f"{where}.weights.{key}")
    return spec


def _load_yaml(path):
    try:
        document = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise ScenarioError(f"{path}: not valid YAML: {error}") from None
    document = {} if document is None else document
    _mapping(document, f"{path}: top level", ("sdf", "ground", "people", "walkers", "camera", "mission"))
    scenario = Scenario(source=path, people=[])
    if "sdf" in document:
        world = Path(str(document["sdf"]))
        world = world if world.is_absolute() else path.resolve().parent / world
        if not world.is_file():
            raise ScenarioError(f"{path}: sdf: no such file {world}")
        scenario.people, scenario.warnings = load_sdf(world)
        scenario.bounds = ground_extent(world)
    ground = _mapping(document.get("ground", {}), f"{path}: ground", ("seed", "extent"))
    scenario.ground_seed = _count(ground.get("seed", 0), f"{path}: ground.seed", 0)
    if "extent" in ground:
        scenario.bounds = _box(ground["extent"], f"{path}: ground.extent")
    for key, walker in (("people", False), ("walkers", True)):
        entries = _list(document.get(key, []), f"{path}: {key}")
        scenario.people += [_person(e, f"{path}: {key}[{i}]", walker) for i, e in enumerate(entries)]
    scenario.camera = _mapping(document.get("camera", {}), f"{path}: camera", CAMERA_KEYS)
    if "mission" in document:   # the mission driver checks it
        scenario.mission = _mapping(document["mission"], f"{path}: mission")
    names = [p.name for p in scenario.people]
    duplicate = next((n for n in names if names.count(n) > 1), None)
    if duplicate is not None:
        raise ScenarioError(f"{path}: two people are named {duplicate!r}")
    return scenario


