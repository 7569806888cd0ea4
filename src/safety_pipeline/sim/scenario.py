"""Scenarios of the embedded simulator: who stands and walks where, the ground, the camera, the mission.

A scenario comes from a YAML file (``config/scenarios/*.yaml``, format below) or directly from a
Gazebo SDF world (``.world`` / ``.sdf``, see :mod:`safety_pipeline.sim.sdf`). Any malformed input
raises :class:`ScenarioError` naming the file, the element and what is wrong.

YAML format (every section optional; unknown keys are errors, so typos do not pass silently)::

    sdf: ../worlds/crowd.world   # import the people of a Gazebo world (path relative to this file)
    ground: {seed: 7}            # procedural ground texture seed (int)
    people:                      # standing people
      - {name: p0, position: [x, y], yaw: 0.0, radius: 0.3}
    walkers:                     # social-force pedestrians (the keys of libPedestrianSFMPlugin)
      - name: w0
        position: [x, y]         # start
        waypoints: [[x, y], ...] # visited in order
        cyclic: true             # back to the first after the last (else stop at the last)
        velocity: 0.9            # desired speed, m/s
        radius: 0.4              # m
        people_distance: 6.0     # m, others farther away exert no force
        group: friends           # walkers with the same label walk as a group
        weights: {goal: 2.0, obstacle: 80.0, social: 15.0,
                  group_gaze: 3.0, group_coh: 2.0, group_rep: 1.0}
    camera: {...}                # overrides of sim_world's camera parameters (hfov, baseline, ...)
    mission: {...}               # read by the mission driver (format in the README)

Positions are metres in the ENU ``map`` frame on the ground plane z = 0.
"""
from pathlib import Path

import yaml

from safety_pipeline.sim.sdf import load_sdf
from safety_pipeline.sim.spec import (DEFAULT_WEIGHTS, PEOPLE_DISTANCE, STANDING_RADIUS, WALKER_RADIUS,
                                      WALKER_VELOCITY, PersonSpec, Scenario, ScenarioError, finite,
                                      non_negative, positive)

# The sim_world parameters a scenario's camera section may set (README: sim_world).
CAMERA_KEYS = ("width", "height", "hfov", "baseline", "camera_rate", "mount_xyz")


def load_scenario(path):
    """A :class:`Scenario` from a YAML scenario or a Gazebo SDF world, by the file's suffix."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"{path}: no such file")
    if path.suffix in (".world", ".sdf"):
        people, warnings = load_sdf(path)
        return Scenario(source=path, people=people, warnings=warnings)
    if path.suffix in (".yaml", ".yml"):
        return _load_yaml(path)
    raise ScenarioError(f"{path}: unknown kind of file (expected .yaml, .yml, .world or .sdf)")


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
_WALKER_KEYS = ("name", "position", "yaw", "radius", "waypoints", "cyclic", "velocity",
                "people_distance", "group", "weights")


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
    waypoints = _list(entry.get("waypoints"), where + ".waypoints")
    if not waypoints:
        raise ScenarioError(f"{where}.waypoints: a walker needs at least one waypoint")
    spec.waypoints = [_point(p, f"{where}.waypoints[{i}]") for i, p in enumerate(waypoints)]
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
    ground = _mapping(document.get("ground", {}), f"{path}: ground", ("seed",))
    seed = ground.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise ScenarioError(f"{path}: ground.seed: expected an integer >= 0, got {seed!r}")
    scenario.ground_seed = seed
    for key, walker in (("people", False), ("walkers", True)):
        entries = _list(document.get(key, []), f"{path}: {key}")
        scenario.people += [_person(e, f"{path}: {key}[{i}]", walker) for i, e in enumerate(entries)]
    scenario.camera = _mapping(document.get("camera", {}), f"{path}: camera", CAMERA_KEYS)
    scenario.mission = _mapping(document.get("mission", {}), f"{path}: mission")  # the mission driver checks it
    names = [p.name for p in scenario.people]
    duplicate = next((n for n in names if names.count(n) > 1), None)
    if duplicate is not None:
        raise ScenarioError(f"{path}: two people are named {duplicate!r}")
    return scenario


CAMERA_KEYS = ("width", "height", "hfov", "baseline", "camera_rate", "mount_xyz")