"""The mission driver's plan: the scenario files' mission sections, malformed ones, the survey
paths, and whole missions flown by the plan against the real vehicle core on a fake clock."""
import numpy as np
import pytest

from conftest import REPO
from safety_pipeline.sim.mavlink_bridge import enu_to_ned, ned_to_enu
from safety_pipeline.sim.mission import (DONE, ENGAGE, HANDED_OVER, MissionError, MissionPlan, Path, Vehicle,
                                         lawnmower, parse_mission)
from safety_pipeline.sim.scenario import load_scenario
from safety_pipeline.sim.vehicle import ON_GROUND, Vehicle as Multirotor

SCENARIOS = sorted(p for p in (REPO / "config" / "scenarios").glob("*.yaml") if p.name != "suites.yaml")


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_every_scenario_mission_parses(path):
    mission = parse_mission(load_scenario(path).mission, f"{path}: mission")
    # No survey waypoints is a hover over home (no_safe_spot).
    assert mission.altitude > 0 and mission.engage_time >= mission.survey_duration


def test_scenario_fields_are_read():
    mission = parse_mission({"home": [1, 2], "takeoff_altitude": 8, "survey_speed": 3,
                             "survey": {"lawnmower": {"origin": [-8, -8], "size": [16, 16], "spacing": 8}},
                             "survey_duration": 40, "engage_time": 45, "engage": "offboard"})
    assert (mission.home, mission.altitude, mission.speed) == ((1.0, 2.0), 8.0, 3.0)
    assert (mission.survey_duration, mission.engage_time, mission.engage) == (40.0, 45.0, "offboard")
    assert mission.waypoints == [(-8, -8), (8, -8), (8, 0), (-8, 0), (-8, 8), (8, 8)]


@pytest.mark.parametrize("section, message", [
    ({"altitude": 10}, r"mission: unknown key\(s\) altitude \(known: home,"),
    ({"takeoff_altitude": -1}, "mission.takeoff_altitude must be a number >= 0.5"),
    ({"survey_speed": 0}, "mission.survey_speed must be a number > 0"),
    ({"engage": "radio"}, "mission.engage must be one of service, offboard, land"),
    ({"survey_duration": 40, "engage_time": 30}, "mission.engage_time must be a number >= 40"),
    ({"survey": {"waypoints": []}}, "mission.survey.waypoints must be a non-empty list"),
    ({"survey": {"waypoints": [[1, 2], [3]]}}, r"mission.survey.waypoints\[1\] must be a pair"),
    ({"survey": {"waypoints": [[1, 2]], "lawnmower": {}}}, "exactly one of waypoints, lawnmower"),
    ({"survey": {"lawnmower": {"origin": [0, 0], "size": [4, 4]}}}, "lawnmower: missing spacing"),
    ({"survey": {"lawnmower": {"origin": [0, 0], "size": [4, 4], "spacing": 0}}}, "spacing must be a number > 0"),
    ("fly", "mission must be a mapping"),
])
def test_malformed_mission_named(section, message):
    with pytest.raises(MissionError, match=message):
        parse_mission(section)


def test_lawnmower_and_back_and_forth_path():
    assert lawnmower((0, 0), (10, 5), 2.0) == [(0, 0), (10, 0), (10, 2), (0, 2), (0, 4), (10, 4)]
    path = Path([(0, 0), (10, 0), (10, 5)])
    assert path.length == 15.0
    np.testing.assert_allclose(path.point(12.0), (10, 2))
    np.testing.assert_allclose(path.point(22.0), (8, 0))    # walking back
    np.testing.assert_allclose(path.point(30.0), (0, 0))    # a full round trip


class Flight:
    """The plan flying the vehicle core directly (setpoints ENU -> NED), on a 20 Hz fake clock."""

    def __init__(self, section):
        self.vehicle = Multirotor()
        self.plan = MissionPlan(parse_mission(section), log=self.log)
        self.now = 0.0
        self.requests = []
        self.phases = []
        self.track = []
        self.answer = lambda request: True  # the landing commander's engage service

    def tick(self):
        self.now += 0.05
        position, _ = ned_to_enu(self.vehicle.position)
        state = Vehicle(True, self.vehicle.armed, self.vehicle.mode, self.vehicle.landed_state == ON_GROUND,
                        tuple(position))
        setpoint, request = self.plan.update(self.now, state)
        if setpoint is not None:
            self.vehicle.set_position_target(self.now, enu_to_ned(setpoint)[0])
        if request is not None:
            self.requests.append(request)
            if request[0] == "mode":
                ok = self.vehicle.request_mode(self.now, request[1])[0] == 0
            elif request[0] == "arm":
                ok = self.vehicle.request_arming(self.now, True)[0] == 0
            else:
                ok = self.answer(request)
            self.plan.done(request, ok)
        self.vehicle.step(self.now)
        self.track.append(position)

    def log(self, text):
        if " -> " in text:  # "mission: A -> B (reason)"
            self.phases.append(text.split(" -> ")[1].split()[0])

    def until(self, condition, seconds):
        for _ in range(int(seconds / 0.05)):
            if condition():
                return
            self.tick()
        raise AssertionError(f"not reached in {seconds} s: phase {self.plan.phase}, at {self.track[-1]}")


def test_mission_takes_off_surveys_and_lands():
    flight = Flight({"takeoff_altitude": 6.0, "survey_speed": 2.0, "engage": "land",
                     "survey": {"waypoints": [[6.0, 0.0], [6.0, 4.0]]}, "survey_duration": 8.0,
                     "engage_time": 10.0})
    flight.until(lambda: flight.plan.phase == DONE, 80.0)
    assert flight.phases == ["TAKEOFF", "TRANSIT", "SURVEY", "HOVER", "ENGAGE", "LANDING", "DONE"]
    assert ("mode", "OFFBOARD") in flight.requests and ("arm", True) in flight.requests
    assert flight.requests.index(("mode", "OFFBOARD")) < flight.requests.index(("arm", True))
    track = np.array(flight.track)
    assert track[:, 2].max() == pytest.approx(6.0, abs=0.3)
    assert track[:, 0].max() == pytest.approx(6.0, abs=0.5) and track[:, 1].max() > 2.5  # the survey
    assert not flight.vehicle.armed and flight.vehicle.landed_state == ON_GROUND


def test_engage_by_service_retries_until_the_commander_accepts_then_stops_streaming():
    flight = Flight({"takeoff_altitude": 3.0, "survey_duration": 0.0, "engage_time": 1.0})
    flight.answer = lambda request: flight.plan.phase == ENGAGE and flight.now > flight.plan.phase_since + 2.5
    flight.until(lambda: flight.plan.phase == HANDED_OVER, 30.0)
    assert flight.requests.count(("engage",)) == 4  # at 0, 1 and 2 s refused, at 3 s accepted
    assert flight.vehicle.mode == "OFFBOARD" and flight.vehicle.armed
    setpoint, request = flight.plan.update(flight.now + 0.05, Vehicle(True, True, "OFFBOARD", False, (0, 0, 3)))
    assert setpoint is None and request is None  # the commander streams now


def test_engage_by_offboard_switch_loiters_first_and_hands_over_in_offboard():
    flight = Flight({"takeoff_altitude": 3.0, "survey_duration": 0.0, "engage": "offboard"})
    flight.until(lambda: flight.plan.phase == HANDED_OVER, 40.0)
    modes = [r[1] for r in flight.requests if r[0] == "mode"]
    assert modes[-2:] == ["AUTO.LOITER", "OFFBOARD"]
    assert flight.vehicle.mode == "OFFBOARD" and flight.vehicle.armed


@pytest.mark.parametrize("yaw", [0.0, np.pi / 2], ids=["heading east", "heading north"])
def test_the_automatic_survey_of_a_world_sees_all_its_people_then_engages(yaw):
    from conftest import SHARED_DATA
    from safety_pipeline.sim.camera import StereoCamera, optical_pose, vehicle_pose
    from safety_pipeline.tools.monitor import in_view

    scenario = load_scenario(SHARED_DATA / "worlds" / "baylands_bench_SP2.world")   # no mission of its own
    flight = Flight(scenario.mission)
    points = np.array([p.position for p in scenario.people] + [w for p in scenario.people for w in p.waypoints])
    points = np.column_stack([points, np.full(len(points), 0.9)])
    camera, seen = StereoCamera(), np.zeros(len(points), bool)
    for tick in range(int(200.0 / 0.05)):
        flight.tick()
        x, y, z = flight.track[-1]
        if tick % 5 == 0 and flight.plan.phase == "SURVEY":
            seen |= in_view(points, optical_pose(vehicle_pose(x, y, z, yaw), (0.0, 0.0, 0.0)), camera.K,
                            camera.width, camera.height)
        if flight.plan.phase in (ENGAGE, HANDED_OVER):
            break
    assert flight.phases[:4] == ["TAKEOFF", "TRANSIT", "SURVEY", "HOVER"]   # one pass, then the engage
    assert seen.all(), points[~seen]
