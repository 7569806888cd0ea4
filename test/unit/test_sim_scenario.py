"""Scenario loading: the authors' SDF worlds as they are, the YAML format, and every malformed file."""
import shutil
import textwrap

import numpy as np
import pytest
from conftest import REPO, SHARED_DATA

from safety_pipeline.sim.camera import StereoCamera
from safety_pipeline.sim.mission import AUTO_ALTITUDE, AUTO_MARGIN, parse_mission, survey_box
from safety_pipeline.sim.scenario import load_scenario
from safety_pipeline.sim.spec import ScenarioError

WORLDS = SHARED_DATA / "worlds"
SCENARIOS = REPO / "config" / "scenarios"


@pytest.fixture
def worlds():
    if not WORLDS.is_dir():
        pytest.fail(f"shared data not found at {WORLDS}: the tests read the authors' worlds from there")
    return WORLDS


def test_sp0_has_56_standing_people_at_their_saved_poses(worlds):
    scenario = load_scenario(worlds / "baylands_bench_SP0.world")
    assert len(scenario.people) == 56
    assert not any(p.walking for p in scenario.people)
    assert all(p.name.startswith("Nurse") for p in scenario.people)
    nurse = next(p for p in scenario.people if p.name == "Nurse_clone")
    assert nurse.position == pytest.approx((9.7144, 30.0748))  # from <state>, not the model's <pose>
    assert scenario.warnings == []


def test_sp2_has_15_standing_people_and_5_walkers_with_their_waypoints(worlds):
    scenario = load_scenario(worlds / "baylands_bench_SP2.world")
    standing = [p for p in scenario.people if not p.walking]
    walkers = {p.name: p for p in scenario.people if p.walking}
    assert len(standing) == 15
    assert sorted(walkers) == ["actor_0", "actor_1", "actor_5", "actor_6", "actor_7"]
    actor = walkers["actor_7"]
    assert actor.position == (56.0, 70.0)
    assert actor.waypoints == [(55.0, 65.0), (60.0, 70.0), (60.0, 65.0)]
    assert walkers["actor_1"].waypoints == [(50.0, 50.0), (30.0, 45.0), (45.0, 70.0)]
    assert all(p.cyclic and p.velocity == 0.9 and p.radius == 0.4 and p.people_distance == 6.0
               for p in walkers.values())
    assert actor.weights == {"goal": 2.0, "obstacle": 80.0, "social": 15.0,
                             "group_gaze": 3.0, "group_coh": 2.0, "group_rep": 1.0}


def test_the_shipped_scenarios_load(worlds):
    small = load_scenario(SCENARIOS / "small_crowd.yaml")
    assert (len(small.people), sum(p.walking for p in small.people)) == (12, 4)
    assert {p.name for p in small.people if p.group == "pair"} == {"pair_0", "pair_1"}
    assert small.ground_seed == 11 and small.mission["takeoff_altitude"] == 10.0
    assert len(load_scenario(SCENARIOS / "sp0.yaml").people) == 56  # people of the referenced world
    assert sum(p.walking for p in load_scenario(SCENARIOS / "sp2.yaml").people) == 5


SDF = """<?xml version="1.0"?>
<sdf version="1.7"><world name="default">{}</world></sdf>
"""
ACTOR = """<actor name="a"><pose>1 2 0 0 0 0</pose>
  <plugin name="p" filename="libPedestrianSFMPlugin.so">{}</plugin></actor>"""
TRAJECTORY = "<trajectory><cyclic>false</cyclic><waypoint>3 4 0</waypoint></trajectory>"


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_sdf_groups_defaults_and_actors_without_the_plugin(tmp_path):
    body = (ACTOR.format(TRAJECTORY + "<group><model>b</model></group>")
            + ACTOR.replace('"a"', '"b"').format(TRAJECTORY + "<velocity>1.2</velocity>")
            + ACTOR.replace('"a"', '"c"').format(TRAJECTORY)
            + '<actor name="scripted"><script/></actor>'
            + '<model name="Nurse_7"><pose>5 6 0 0 0 1.5</pose></model><model name="tree"/>')
    scenario = load_scenario(write(tmp_path, "w.world", SDF.format(body)))
    people = {p.name: p for p in scenario.people}
    assert sorted(people) == ["Nurse_7", "a", "b", "c"]
    assert people["a"].group == people["b"].group != "" and people["c"].group == ""
    assert people["b"].velocity == 1.2 and people["a"].velocity == 0.9 and not people["a"].cyclic
    assert people["Nurse_7"].position == (5.0, 6.0) and people["Nurse_7"].yaw == 1.5
    assert len(scenario.warnings) == 1 and "scripted" in scenario.warnings[0]


@pytest.mark.parametrize("body, expected", [
    (ACTOR.format("<trajectory><waypoint>3 x 0</waypoint></trajectory>"),
     "<actor name='a'>/<plugin>/<trajectory>/<waypoint>[0]: expected a number, got 'x'"),
    (ACTOR.format("<trajectory><waypoint>3</waypoint></trajectory>"),
     "<actor name='a'>/<plugin>/<trajectory>/<waypoint>[0]: expected 2 numbers, got '3'"),
    (ACTOR.format("<trajectory></trajectory>"), "<actor name='a'>/<plugin>/<trajectory>: no <waypoint>"),
    (ACTOR.format(""), "<actor name='a'>/<plugin>: no <trajectory>"),
    (ACTOR.format(TRAJECTORY + "<radius>-1</radius>"),
     "<actor name='a'>/<plugin>/<radius>: expected a positive number, got '-1'"),
    (ACTOR.format(TRAJECTORY + "<social_weight>nan</social_weight>"),
     "<actor name='a'>/<plugin>/<social_weight>: expected a number >= 0, got 'nan'"),
    (ACTOR.format(TRAJECTORY.replace("false", "maybe")),
     "<actor name='a'>/<plugin>/<trajectory>/<cyclic>: expected true or false, got 'maybe'"),
    ('<model name="Nurse_1"><pose>1 2 3</pose></model>',
     "<model name='Nurse_1'>/<pose>: expected 6 numbers, got '1 2 3'"),
    ('<model name="Nurse_1"/><model name="Nurse_1"/>', "two people have the same name"),
])
def test_malformed_sdf_names_file_element_and_fault(tmp_path, body, expected):
    path = write(tmp_path, "bad.world", SDF.format(body))
    with pytest.raises(ScenarioError) as error:
        load_scenario(path)
    assert str(error.value) == f"{path}: {expected}"


def test_truncated_and_foreign_xml(tmp_path, worlds):
    text = (worlds / "baylands_bench_SP2.world").read_text()
    truncated = write(tmp_path, "cut.world", text[:len(text) // 2])
    with pytest.raises(ScenarioError, match=r"cut.world: not well-formed XML: .*line \d+, column \d+"):
        load_scenario(truncated)
    with pytest.raises(ScenarioError, match=r"robot.sdf: <robot>: expected an <sdf> with a <world>"):
        load_scenario(write(tmp_path, "robot.sdf", "<robot/>"))


@pytest.mark.parametrize("text, expected", [
    ("people: [{position: [1, 2]}", "not valid YAML"),
    ("peoples: []", "top level: unknown key 'peoples'"),
    ("people: {a: 1}", "people: expected a list, got dict"),
    ("people: [{name: p}]", "people[0]: missing key 'position'"),
    ("people: [{position: [1, .nan]}]", "people[0].position[1]: expected a number, got nan"),
    ("people: [{position: [1, 2, 3]}]", "people[0].position: expected [x, y], got [1, 2, 3]"),
    ("people: [{position: [1, 2], waypoints: [[1, 1]]}]", "people[0]: unknown key 'waypoints'"),
    ("walkers: [{position: [1, 2], waypoints: []}]", "walkers[0].waypoints: a walker needs at least one waypoint"),
    ("walkers: [{position: [1, 2], waypoints: [[1, 1], [2]]}]",
     "walkers[0].waypoints[1]: expected [x, y], got [2]"),
    ("walkers: [{position: [1, 2], waypoints: [[1, 1]], velocity: -1}]",
     "walkers[0].velocity: expected a positive number, got -1"),
    ("walkers: [{position: [1, 2], waypoints: [[1, 1]], cyclic: 'yes'}]",
     "walkers[0].cyclic: expected true or false, got 'yes'"),
    ("walkers: [{position: [1, 2], waypoints: [[1, 1]], weights: {gaol: 1}}]",
     "walkers[0].weights: unknown key 'gaol'"),
    ("people: [{name: x, position: [1, 2]}, {name: x, position: [3, 4]}]", "two people are named 'x'"),
    ("ground: {seed: -3}", "ground.seed: expected an integer >= 0, got -3"),
    ("ground: {extent: [[0, 0], [10]]}", "ground.extent[1]: expected [x, y], got [10]"),
    ("ground: {extent: [[0, 0], [-5, 5]]}", "ground.extent: expected x0 < x1 and y0 < y1"),
    ("walkers: [{position: [1, 2]}]", "walkers[0]: a walker needs exactly one of 'waypoints', 'wander'"),
    ("walkers: [{position: [1, 2], waypoints: [[1, 1]], wander: {area: [[0, 0], [5, 5]]}}]",
     "walkers[0]: a walker needs exactly one of 'waypoints', 'wander'"),
    ("walkers: [{position: [1, 2], wander: {points: 3}}]", "walkers[0].wander: missing key 'area'"),
    ("walkers: [{position: [1, 2], wander: {area: [[0, 0], [5, 5]], points: 0}}]",
     "walkers[0].wander.points: expected an integer >= 1, got 0"),
    ("walkers: [{position: [1, 2], wander: {area: [[0, 0], [5, 5]], seed: 1.5}}]",
     "walkers[0].wander.seed: expected an integer >= 0, got 1.5"),
    ("walkers: [{position: [1, 2], wander: {area: [[0, 0], [5, 5]], every: 2}}]",
     "walkers[0].wander: unknown key 'every'"),
    ("walkers: [{position: [1, 2], waypoints: [[1, 1]], start_time: -1}]",
     "walkers[0].start_time: expected a number >= 0, got -1"),
    ("camera: {fov: 1}", "camera: unknown key 'fov'"),
    ("people: [{position: [1, 2]}]\ncamera: {hfov: wide}", "camera.hfov: expected a positive number, got 'wide'"),
    ("people: [{position: [1, 2]}]\ncamera: {width: 0}", "camera.width: expected an integer >= 1, got 0"),
    ("mission: [1, 2]", "mission: expected a mapping, got list"),
    ("sdf: missing.world", "sdf: no such file"),
])
def test_malformed_yaml_names_file_element_and_fault(tmp_path, text, expected):
    path = write(tmp_path, "bad.yaml", textwrap.dedent(text))
    with pytest.raises(ScenarioError) as error:
        load_scenario(path)
    message = str(error.value)
    assert message.startswith(f"{path}: ") and expected in message, message


def test_unknown_suffix_and_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="unknown kind of file"):
        load_scenario(write(tmp_path, "world.txt", ""))
    with pytest.raises(ScenarioError, match="nope.yaml: no such file"):
        load_scenario(tmp_path / "nope.yaml")


def test_sdf_path_is_relative_to_the_scenario(tmp_path, worlds):
    shutil.copy(worlds / "baylands_bench_SP2.world", tmp_path / "sp2.world")
    scenario = load_scenario(write(tmp_path, "s.yaml", "sdf: sp2.world\npeople: [{name: extra, position: [0, 0]}]"))
    assert len(scenario.people) == 21


def test_wandering_walkers_get_seeded_random_waypoints_in_their_area(tmp_path):
    text = textwrap.dedent("""\
        walkers:
          - {name: a, position: [1, 1], wander: {area: [[0, 10], [20, 15]], points: 6, seed: 4}, start_time: 2.5}
          - {name: b, position: [1, 1], wander: {area: [[0, 10], [20, 15]], points: 6, seed: 4}}
          - {name: c, position: [1, 1], wander: {area: [[0, 10], [20, 15]], points: 6, seed: 5}, cyclic: false}
        """)
    a, b, c = load_scenario(write(tmp_path, "w.yaml", text)).people
    assert len(a.waypoints) == 6 and a.waypoints == b.waypoints != c.waypoints   # one seed, one walk
    assert all(0 <= x <= 20 and 10 <= y <= 15 for x, y in a.waypoints + c.waypoints)
    assert len({round(x) for x, _ in a.waypoints}) > 2                           # spread, not one point
    assert a.cyclic and not c.cyclic and a.walking
    assert (a.start_time, b.start_time) == (2.5, 0.0)


def _inside(point, box):
    (x0, y0), (x1, y1) = box
    return x0 <= point[0] <= x1 and y0 <= point[1] <= y1


def test_a_world_without_a_mission_gets_a_survey_over_its_people(worlds):
    scenario = load_scenario(worlds / "baylands_bench_SP2.world")
    mission = parse_mission(scenario.mission)
    camera = StereoCamera()
    assert mission.altitude == AUTO_ALTITUDE and mission.survey_duration == 0.0 and mission.engage_time == 0.0
    xs, lanes = sorted({x for x, _ in mission.waypoints}), sorted({y for _, y in mission.waypoints})
    points = [p.position for p in scenario.people] + [w for p in scenario.people for w in p.waypoints]
    half = AUTO_ALTITUDE * np.tan(camera.hfov / 2) * camera.height / camera.width   # the footprint's narrow half
    assert len(lanes) > 1 and np.diff(lanes).max() < 2 * half                        # no gap between lanes
    for x, y in points:   # every person within the lanes' span and a margin inside their footprints
        assert xs[0] + AUTO_MARGIN - 1e-6 <= x <= xs[-1] - AUTO_MARGIN + 1e-6
        assert lanes[0] - half <= y <= lanes[-1] + half


def test_the_automatic_survey_box_covers_everyone_and_stays_on_the_ground(tmp_path):
    text = textwrap.dedent("""\
        ground: {extent: [[-10, -10], [40, 22]]}
        people: [{name: p0, position: [-8, 20]}, {name: p1, position: [12, 3]}]
        walkers: [{name: w, position: [30, 0], waypoints: [[38, -9], [30, 0]]}]
        camera: {hfov: 1.2}
        """)
    scenario = load_scenario(write(tmp_path, "s.yaml", text))
    box = survey_box([p.position for p in scenario.people] + [(38, -9), (30, 0)], bounds=scenario.bounds)
    assert box == ((-10.0, -10.0), (40.0, 22.0))                 # cut to the ground on every side
    assert all(_inside(p.position, box) for p in scenario.people)
    mission = parse_mission(scenario.mission)
    assert all(_inside(w, box) for w in mission.waypoints)
    lanes = sorted({y for _, y in mission.waypoints})
    narrow = 2 * AUTO_ALTITUDE * np.tan(0.6) * 480 / 640           # the scenario's camera: hfov 1.2
    assert np.allclose(np.diff(lanes), scenario.mission["survey"]["lawnmower"]["spacing"])
    assert np.diff(lanes).max() < narrow
    # the lanes' footprints cover the box's whole height
    assert lanes[0] - narrow / 2 <= box[0][1] and lanes[-1] + narrow / 2 >= box[1][1]
    # without a ground extent the box is the people's plus the margin
    assert survey_box([(0, 0), (10, 4)]) == ((-AUTO_MARGIN, -AUTO_MARGIN), (10 + AUTO_MARGIN, 4 + AUTO_MARGIN))


def test_a_mission_section_wins_and_an_empty_world_hovers(tmp_path):
    own = load_scenario(write(tmp_path, "own.yaml", "people: [{position: [1, 2]}]\nmission: {engage_time: 5}"))
    assert own.mission == {"engage_time": 5}
    assert load_scenario(write(tmp_path, "empty.yaml", "ground: {seed: 2}")).mission is None
    assert parse_mission(None).waypoints == []


def test_an_sdf_world_survey_stays_on_its_ground_plane(tmp_path):
    plane = ("<model name='ground_plane'><pose>10 0 0 0 0 0</pose><link name='l'><collision name='c'><geometry>"
             "<plane><normal>0 0 1</normal><size>40 30</size></plane></geometry></collision></link></model>")
    nurses = "".join(f"<model name='Nurse_{i}'><pose>{x} {y} 0 0 0 0</pose></model>"
                     for i, (x, y) in enumerate([(-8, -13), (27, 12), (5, 0)]))
    scenario = load_scenario(write(tmp_path, "w.world", SDF.format(plane + nurses)))
    assert scenario.bounds == ((-10.0, -15.0), (30.0, 15.0))
    box = survey_box([p.position for p in scenario.people], bounds=scenario.bounds)
    assert box == ((-10.0, -15.0), (30.0, 15.0))   # the people's box + 5 m reaches past the plane on every side
    assert all(_inside(p.position, box) for p in scenario.people)
    assert all(_inside(w, box) for w in parse_mission(scenario.mission).waypoints)
    # a world without a plane (an included terrain mesh): no extent, the margin alone
    assert load_scenario(write(tmp_path, "m.world", SDF.format(nurses))).bounds is None
