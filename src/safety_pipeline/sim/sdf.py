"""People of a Gazebo SDF world, read with the standard library's XML parser.

- static ``<model>`` (or ``<include>``) elements whose name starts with ``Nurse`` become standing
  people; their pose is the one of the world's saved ``<state>`` when it has one (what Gazebo
  loads), else the model's own ``<pose>``;
- ``<actor>`` elements with a ``libPedestrianSFMPlugin.so`` plugin become walkers with the
  plugin's ``velocity``, ``radius``, ``people_distance``, ``*_weight`` values, ``<group>`` members
  and cyclic ``<trajectory>`` of ``<waypoint>``s; values it leaves out take the scenario defaults.

Heights are dropped: people stand on the simulator's ground plane z = 0 (the authors' worlds put
them on a terrain mesh at about z = -1.3). Other models and actors are not people and are skipped;
actors without the plugin are reported as warnings.
"""
import xml.etree.ElementTree as ElementTree

from safety_pipeline.sim.spec import (DEFAULT_WEIGHTS, PEOPLE_DISTANCE, STANDING_RADIUS, WALKER_RADIUS,
                                      WALKER_VELOCITY, PersonSpec, ScenarioError, finite, non_negative,
                                      positive)

PLUGIN = "libPedestrianSFMPlugin.so"
PERSON_PREFIX = "Nurse"
_WEIGHT_ELEMENTS = {f"{key}_weight": key for key in DEFAULT_WEIGHTS}


def load_sdf(path):
    """``(people, warnings)``: the list of PersonSpec of the world in ``path`` and notes on what was skipped."""
    try:
        root = ElementTree.parse(path).getroot()
    except ElementTree.ParseError as error:
        raise ScenarioError(f"{path}: not well-formed XML: {error}") from None
    world = root if root.tag == "world" else root.find("world")
    if root.tag not in ("sdf", "world") or world is None:
        raise ScenarioError(f"{path}: <{root.tag}>: expected an <sdf> with a <world>")
    saved = {m.get("name"): m.find("pose") for m in world.findall("state/model")}
    people, warnings, links = [], [], {}
    for element in world:
        name = element.get("name") or (element.findtext("name") or "").strip()
        where = f"{path}: <{element.tag} name='{name}'>"
        if element.tag in ("model", "include") and name.startswith(PERSON_PREFIX):
            pose = saved.get(name) if saved.get(name) is not None else element.find("pose")
            x, y, yaw = _pose(pose, where)
            people.append(PersonSpec(name=name, position=(x, y), yaw=yaw, radius=STANDING_RADIUS))
        elif element.tag == "actor":
            plugin = next((p for p in element.findall("plugin") if p.get("filename") == PLUGIN), None)
            if plugin is None:
                warnings.append(f"{where}: no {PLUGIN} plugin, not simulated")
                continue
            people.append(_walker(element, plugin, name, where))
            links[name] = {(m.text or "").strip() for m in plugin.findall("group/model")}
    if len({p.name for p in people}) != len(people):
        raise ScenarioError(f"{path}: two people have the same name")
    _label_groups(people, links)
    return people, warnings


def ground_extent(path):
    """``((x0, y0), (x1, y1))``: the box of the world's ``<plane>`` geometries (their ``<size>``
    about their model's pose, axis-aligned), or None when it has none (an included terrain mesh)."""
    world = ElementTree.parse(path).getroot()
    world = world if world.tag == "world" else world.find("world")
    boxes = []
    for model in world.findall("model"):
        for size in model.findall("link/collision/geometry/plane/size") + model.findall("link/visual/geometry/plane/size"):
            x, y, _ = _pose(model.find("pose"), f"{path}: <model name='{model.get('name')}'>")
            w, h = _numbers(size, 2, f"{path}: <model name='{model.get('name')}'>/<plane>/<size>")[:2]
            boxes.append(((x - w / 2, y - h / 2), (x + w / 2, y + h / 2)))
    if not boxes:
        return None
    return (min(b[0][0] for b in boxes), min(b[0][1] for b in boxes)), \
        (max(b[1][0] for b in boxes), max(b[1][1] for b in boxes))


def _label_groups(people, links):
    """Walkers joined by <group> members (in either direction) share a group label."""
    label = {p.name: p.name for p in people if p.walking}

    def root(name):
        while label[name] != name:
            name = label[name]
        return name

    for name, members in links.items():
        for member in members & label.keys():
            label[root(member)] = root(name)
    sizes = {}
    for name in label:
        sizes[root(name)] = sizes.get(root(name), 0) + 1
    for person in people:
        if person.walking and sizes[root(person.name)] > 1:
            person.group = root(person.name)


def _numbers(element, count, where):
    text = (element.text or "").split()
    if len(text) < count:
        raise ScenarioError(f"{where}: expected {count} numbers, got {element.text!r}")
    return [finite(v, where) for v in text]


def _pose(element, where):
    if element is None:
        return 0.0, 0.0, 0.0
    values = _numbers(element, 6, where + "/<pose>")
    return values[0], values[1], values[5]


def _value(plugin, tag, default, check, where):
    element = plugin.find(tag)
    if element is None:
        return default
    return check((element.text or "").strip(), f"{where}/<plugin>/<{tag}>")


def _walker(actor, plugin, name, where):
    x, y, yaw = _pose(actor.find("pose"), where)
    trajectory = plugin.find("trajectory")
    if trajectory is None:
        raise ScenarioError(f"{where}/<plugin>: no <trajectory>")
    waypoints = [tuple(_numbers(w, 2, f"{where}/<plugin>/<trajectory>/<waypoint>[{i}]")[:2])
                 for i, w in enumerate(trajectory.findall("waypoint"))]
    if not waypoints:
        raise ScenarioError(f"{where}/<plugin>/<trajectory>: no <waypoint>")
    cyclic = (trajectory.findtext("cyclic") or "true").strip().lower()
    if cyclic not in ("true", "1", "false", "0"):
        raise ScenarioError(f"{where}/<plugin>/<trajectory>/<cyclic>: expected true or false, got {cyclic!r}")
    weights = {key: _value(plugin, tag, DEFAULT_WEIGHTS[key], non_negative, where)
               for tag, key in _WEIGHT_ELEMENTS.items()}
    return PersonSpec(
        name=name, position=(x, y), yaw=yaw, waypoints=waypoints, cyclic=cyclic in ("true", "1"),
        radius=_value(plugin, "radius", WALKER_RADIUS, positive, where),
        velocity=_value(plugin, "velocity", WALKER_VELOCITY, positive, where),
        people_distance=_value(plugin, "people_distance", PEOPLE_DISTANCE, positive, where),
        weights=weights)
