"""The mission monitor's core (intrusion and reaction, mission end, timings) and run_scenarios' pure parts."""
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from safety_pipeline.conversions import GridMeta
from safety_pipeline.sim.camera import StereoCamera, optical_pose, vehicle_pose
from safety_pipeline.tools import run_scenarios as rs
from safety_pipeline.tools.monitor import (ON_GROUND, Intrusion, MissionEnd, ModuleTimings, PeopleInView, in_view,
                                           near_cells)


def test_timings_median_p95_count():
    timings = ModuleTimings()
    for ms in range(1, 101):
        timings.add("detector", float(ms))
    timings.add("detector", math.nan)   # ignored
    figures = timings.summary()["detector"]
    assert figures["count"] == 100
    assert figures["median_ms"] == pytest.approx(50.5)
    assert figures["p95_ms"] == pytest.approx(95.05)


def test_intrusion_waits_for_trigger_state_and_follows_the_target():
    intrusion = Intrusion("intruder", "DESCEND", 2.0)
    assert intrusion.on_commander(1.0, "APPROACH", (5.0, 5.0)) is None      # not yet
    assert intrusion.on_commander(2.0, "DESCEND", (5.0, 5.0)) == (5.0, 5.0)  # triggered
    assert intrusion.trigger_time == 2.0
    assert intrusion.on_commander(2.5, "DESCEND", (5.2, 5.0)) is None       # same target
    assert intrusion.on_commander(3.0, "APPROACH", (9.0, 5.0)) == (9.0, 5.0)  # moved: re-sent
    intrusion.on_walker(3.5, (0.0, 0.0))
    assert intrusion.intrusion_time is None


def test_reaction_after_intrusion_by_retarget():
    intrusion = Intrusion("intruder", "APPROACH", 2.0)
    intrusion.on_walker(9.0, (12.0, 5.0))                     # where it stands before
    intrusion.on_commander(10.0, "APPROACH", (5.0, 5.0))
    intrusion.on_walker(11.0, (8.0, 5.0))
    assert intrusion.intrusion_time is None
    intrusion.on_walker(12.0, (6.5, 5.0))                     # 1.5 m from the target
    assert intrusion.intrusion_time == 12.0 and intrusion.intrusion_state == "APPROACH"
    intrusion.on_commander(12.2, "APPROACH", (5.0, 5.0))      # still the same target
    assert intrusion.reaction_time is None and intrusion.reaction_s is None
    intrusion.on_commander(12.6, "APPROACH", (7.0, 5.0))      # new target, 0.5 m from the walker: no
    assert intrusion.reaction_time is None
    assert intrusion.on_commander(12.8, "APPROACH", (1.0, 5.0)) == (12.0, 5.0)   # reaction: sent back
    assert intrusion.reaction == "retarget"
    assert intrusion.reaction_s == pytest.approx(0.8)
    assert intrusion.on_commander(13.0, "ABORT", None) is None   # latched, sent back once
    assert intrusion.reaction_s == pytest.approx(0.8)
    assert json.dumps(intrusion.summary())


@pytest.mark.parametrize("state, active, expected", [("ABORT", (5.0, 5.0), "ABORT"), ("HOLD", None, "HOLD"),
                                                     ("APPROACH", None, "no target")])
def test_reaction_by_abort_hold_or_no_target(state, active, expected):
    intrusion = Intrusion("intruder", "DESCEND", 2.0)
    intrusion.on_commander(1.0, "DESCEND", (0.0, 0.0))
    intrusion.on_walker(2.0, (1.0, 0.0))
    intrusion.on_commander(2.4, state, active)
    assert intrusion.reaction == expected and intrusion.reaction_s == pytest.approx(0.4)


def test_no_intrusion_counted_while_the_commander_holds():
    intrusion = Intrusion("intruder", "DESCEND", 2.0)
    intrusion.on_commander(1.0, "DESCEND", (0.0, 0.0))
    intrusion.on_commander(1.5, "ABORT", (0.0, 0.0))
    intrusion.on_walker(2.0, (0.5, 0.0))
    assert intrusion.intrusion_time is None


def test_target_given_up_to_predicted_cells_is_a_preemption_measured_before_its_arrival():
    intrusion = Intrusion("intruder", "APPROACH", 2.0)
    never = lambda point: False
    intrusion.on_walker(9.0, (20.0, 5.0))
    assert intrusion.on_commander(10.0, "APPROACH", (5.0, 5.0), never) == (5.0, 5.0)
    intrusion.on_walker(10.5, (14.0, 5.0))
    # given up for another reason (no predicted cell near the old target): re-sent
    assert intrusion.on_commander(11.0, "APPROACH", (5.0, 9.0), never) == (5.0, 9.0)
    intrusion.on_walker(12.0, (11.0, 8.0))
    assert intrusion.on_commander(12.5, "APPROACH", (-3.0, 9.0), lambda point: True) is None   # pre-empted
    assert intrusion.preempted and intrusion.reaction == "retarget" and intrusion.reaction_time == 12.5
    assert intrusion.reaction_s is None                       # the walker has not arrived yet
    intrusion.on_walker(13.0, (8.0, 9.0))
    assert intrusion.intrusion_time is None
    intrusion.on_walker(14.0, (6.8, 9.0))                     # within 2 m of the abandoned target
    assert intrusion.intrusion_time == 14.0
    assert intrusion.reaction_s == pytest.approx(-1.5)
    assert intrusion.on_commander(14.2, "DESCEND", (-3.0, 9.0)) == (20.0, 5.0)  # sent back
    assert intrusion.summary()["preempted"] is True


def test_abort_as_the_seen_walker_nears_is_a_preemption_and_the_walker_walks_on():
    # The commander's map holds the walker a cell and a detection error off: it aborts with the
    # ground truth 2.7 m from the target; the walker is not re-sent to the next target (no chase).
    intrusion = Intrusion("intruder", "DESCEND", 2.0)
    intrusion.on_walker(9.0, (10.0, 0.0))
    assert intrusion.on_commander(10.0, "DESCEND", (0.0, 0.0)) == (0.0, 0.0)
    intrusion.on_walker(12.0, (2.7, 0.0))
    assert intrusion.on_commander(12.1, "ABORT", (0.0, 0.0)) is None
    assert intrusion.preempted and intrusion.reaction == "ABORT" and intrusion.reaction_time == 12.1
    assert intrusion.on_commander(14.0, "APPROACH", (-6.0, 0.0)) is None      # not re-sent
    intrusion.on_walker(14.5, (1.9, 0.0))                      # arrives at the abandoned target
    assert intrusion.reaction_s == pytest.approx(12.1 - 14.5)
    assert intrusion.on_commander(14.6, "APPROACH", (-6.0, 0.0)) == (10.0, 0.0)  # sent back


def test_a_target_left_with_the_walker_far_re_sends_it_even_if_it_nears_during_the_abort():
    intrusion = Intrusion("intruder", "DESCEND", 2.0)
    intrusion.on_walker(9.0, (10.0, 0.0))
    intrusion.on_commander(10.0, "DESCEND", (0.0, 0.0))
    intrusion.on_walker(11.0, (6.0, 0.0))
    assert intrusion.on_commander(11.1, "ABORT", (0.0, 0.0)) is None          # another cause
    intrusion.on_walker(13.0, (2.5, 0.0))                      # nears while the vehicle climbs
    assert intrusion.on_commander(13.1, "ABORT", (0.0, 0.0)) is None
    assert not intrusion.preempted and intrusion.reaction_time is None
    assert intrusion.on_commander(14.0, "APPROACH", (-6.0, 0.0)) == (-6.0, 0.0)  # re-sent


def test_near_cells_is_a_marked_cell_centre_within_the_radius():
    meta = GridMeta(resolution=1.0, origin_x=-5.0, origin_y=0.0)
    mask = np.zeros((10, 20), np.int8)
    assert not near_cells(mask, meta, (0.0, 0.0), 100.0)
    mask[3, 8] = 100                       # centre (3.5, 3.5)
    assert near_cells(mask, meta, (1.5, 3.5), 2.0)
    assert not near_cells(mask, meta, (1.4, 3.5), 2.0)


def test_intrusion_rejects_other_states():
    with pytest.raises(ValueError, match="APPROACH or DESCEND"):
        Intrusion("w", "HOLD", 2.0)


def test_mission_end_touchdown_linger_and_timeout():
    end = MissionEnd(max_duration=100.0, linger=2.0)
    end.on_landed_state(0.5, ON_GROUND)          # on the ground before take-off: no touchdown
    assert end.touchdown_time is None and end.reason(50.0) is None
    end.on_landed_state(5.0, 2)                  # IN_AIR
    end.on_landed_state(40.0, ON_GROUND)
    assert end.touchdown_time == 40.0
    assert end.reason(41.0) is None and end.reason(42.0) == "touchdown"
    assert MissionEnd(100.0, 1.0).reason(100.0) == "timeout"


# ----------------------------------------------------------------------------- run_scenarios

def test_catalogue_suites_and_files_exist():
    scenarios, suites = rs.load_catalogue()
    assert set(suites["paper"]) == {"sp0", "sp1_dense", "sp2"}
    assert set(suites["paper"]) < set(suites["all"])
    for name in ("dense_walkers", "short_survey", "intruder_approach", "intruder_descent", "no_people",
                 "no_safe_spot"):
        assert name in suites["all"]
    assert scenarios["no_safe_spot"].expect == "hold"
    assert scenarios["intruder_descent"].args == {"intruder": "intruder", "intrude_on": "DESCEND"}
    from safety_pipeline.sim.scenario import load_scenario
    for scenario in scenarios.values():
        load_scenario(scenario.file)   # every scenario file loads (people, walkers, mission)


def test_no_safe_spot_has_no_safe_ground():
    from safety_pipeline.sim.scenario import load_scenario
    import numpy as np
    people = np.array([p.position for p in load_scenario(rs.load_catalogue()[0]["no_safe_spot"].file).people])
    xs = np.linspace(-14, 14, 57)
    ground = np.stack(np.meshgrid(xs, xs), -1).reshape(-1, 2)
    nearest = np.min(np.linalg.norm(ground[:, None] - people[None], axis=2), axis=1)
    assert nearest.max() < 2.0


def test_bad_catalogue(tmp_path):
    path = tmp_path / "suites.yaml"
    path.write_text(yaml.safe_dump({"scenarios": {"a": {"file": "a.yaml", "expect": "fly"}}, "suites": {}}))
    with pytest.raises(ValueError, match="expect"):
        rs.load_catalogue(path)
    path.write_text(yaml.safe_dump({"scenarios": {"a": {"file": "a.yaml"}}, "suites": {"s": ["b"]}}))
    with pytest.raises(ValueError, match="unknown scenario 'b'"):
        rs.load_catalogue(path)


def test_seeded_scenario(tmp_path):
    scenario = rs.load_catalogue()[0]["sp2"]
    assert rs.seeded_scenario(scenario, 0, tmp_path) == scenario.file
    copy = yaml.safe_load(rs.seeded_scenario(scenario, 3, tmp_path).read_text())
    original = yaml.safe_load(scenario.file.read_text())
    assert copy["ground"]["seed"] == original["ground"]["seed"] + 3
    assert copy["mission"]["engage_time"] == original["mission"]["engage_time"] + 3
    from safety_pipeline.sim.scenario import load_scenario
    assert len(load_scenario(tmp_path / "sp2_seed3.yaml").people) == len(load_scenario(scenario.file).people)
    plaza = rs.load_catalogue()[0]["busy_plaza"]
    walkers = yaml.safe_load(rs.seeded_scenario(plaza, 2, tmp_path).read_text())["walkers"]
    original = yaml.safe_load(plaza.file.read_text())["walkers"]
    assert [w["wander"]["seed"] for w in walkers] == [w["wander"]["seed"] + 2 for w in original]
    assert load_scenario(tmp_path / "busy_plaza_seed2.yaml").people[0].waypoints != \
        load_scenario(plaza.file).people[0].waypoints


def _summaries(landed=True, success=True, distance=3.0, end="touchdown", intrusion=None, people=None, seen=None):
    evaluation = {"landed": landed, "success": success, "min_distance_m": distance, "iou_final": 0.7,
                  "iou_observed_final": 0.8, "valid_percentage": 99.0, "land_points": 40}
    monitor = {"end": end, "end_time": 55.0, "intrusion": intrusion,
               "timings": {m: {"median_ms": 1.0, "p95_ms": 2.0, "count": 3} for m in rs.MODULES}}
    if people is not None:
        monitor.update(people=people, people_seen=seen)
    return evaluation, monitor


def test_rows_success_failure_and_reasons():
    land = rs.Run(rs.Scenario("s", rs.SUITES), 0)
    row = rs.make_row(land, *_summaries(), None, 0, 10.0, "/tmp")
    assert row["success"] and row["reason"] is None and row["duration_s"] == 55.0
    assert row["landing_commander_ms"] == 1.0 and row["point_cloud_generator_p95_ms"] == 2.0
    row = rs.make_row(land, *_summaries(success=False, distance=1.5), None, 0, 10.0, "/tmp")
    assert not row["success"] and "1.50 m from a person" in row["reason"]
    row = rs.make_row(land, None, None, None, 1, 3.0, "/tmp")     # a crash: still a row
    assert not row["success"] and "status 1" in row["reason"]
    row = rs.make_row(land, *_summaries(), "wall-clock limit of 10 s exceeded", -2, 10.0, "/tmp")
    assert row["reason"].startswith("wall-clock")
    hold = rs.Run(rs.Scenario("h", rs.SUITES, expect="hold"), 1)
    assert rs.make_row(hold, *_summaries(landed=False, success=False, end="timeout"), None, 0, 1.0, "/")["success"]
    row = rs.make_row(hold, *_summaries(end="touchdown"), None, 0, 1.0, "/")
    assert not row["success"] and "expects a hold" in row["reason"]
    row = rs.make_row(hold, *_summaries(landed=False, success=False, end="timeout"), "wall-clock limit", 0, 1.0, "/")
    assert not row["success"] and row["reason"] == "wall-clock limit"
    intruder = rs.Run(rs.Scenario("i", rs.SUITES, args={"intruder": "w"}), 0)
    row = rs.make_row(intruder, *_summaries(intrusion={"reaction_s": None}), None, 0, 1.0, "/")
    assert not row["success"] and "intruder" in row["reason"]
    row = rs.make_row(intruder, *_summaries(intrusion={"reaction_s": 0.4}), None, 0, 1.0, "/")
    assert row["success"] and row["reaction_s"] == 0.4


def test_every_row_has_the_same_timing_fields():
    run = rs.Run(rs.Scenario("s", rs.SUITES), 0)
    evaluation, monitor = _summaries()
    monitor["timings"]["detector_network"] = {"median_ms": 20.0, "p95_ms": 30.0, "count": 3}
    monitor["timings"]["unknown_module"] = {"median_ms": 1.0, "p95_ms": 1.0, "count": 1}
    row = rs.make_row(run, evaluation, monitor, None, 0, 1.0, "/")
    crashed = rs.make_row(run, None, None, None, 1, 1.0, "/")
    assert set(row) == set(crashed)
    assert (row["detector_network_ms"], row["detector_network_p95_ms"]) == (20.0, 30.0)
    assert row["detector_pair_age_ms"] is None and "unknown_module_ms" not in row


def test_summary_and_table():
    run = rs.Run(rs.Scenario("s", rs.SUITES), 0)
    rows = [rs.make_row(run, *_summaries(distance=d), None, 0, 1.0, "/") for d in (3.0, 2.5)]
    rows.append(rs.make_row(run, None, None, None, 1, 1.0, "/"))
    summary = rs.summarise(rows)
    assert set(summary) == {"runs", "not_exercised", "success_rate", "min_distance_m_min", "iou_mean", "iou_observed_mean",
                            "valid_percentage_mean", "reaction_s_median", "detector_ms_median", "detector_ms_max",
                            "detector_p95_ms_median"}
    assert summary["detector_ms_median"] == 1.0 and summary["detector_p95_ms_median"] == 2.0
    assert summary["runs"] == 3 and summary["success_rate"] == pytest.approx(2 / 3)
    assert summary["iou_mean"] == pytest.approx(0.7) and summary["iou_observed_mean"] == pytest.approx(0.8)
    assert summary["min_distance_m_min"] == 2.5 and summary["reaction_s_median"] is None
    text = rs.table(rows, summary)
    assert len(text.splitlines()) == 2 + 3 + 3 and "success 66.7 %" in text
    assert "detector per mission (ms per stereo pair): median 1.0 (largest 1.0), p95 2.0" in text
    assert rs.check_targets(summary)["detector_ms_max"]["met"] is True
    targets = rs.check_targets(summary)
    assert targets["success_rate"]["met"] is False and targets["success_rate"]["missed_by"] == pytest.approx(0.98 - 2 / 3)
    assert targets["min_distance_m_min"]["met"] is True and targets["min_distance_m_min"]["missed_by"] is None
    assert targets["runs"]["met"] is False and targets["runs"]["missed_by"] == 47
    assert targets["reaction_s_median"] == {"target": "<= 0.5", "value": None, "met": None, "missed_by": None}
    assert "why" not in targets["success_rate"]
    assert "lifetime" in rs.check_targets({"iou_mean": 0.4})["iou_mean"]["why"]
    assert "why" not in rs.check_targets({"iou_mean": 0.8})["iou_mean"]


def test_arguments():
    with pytest.raises(SystemExit):
        rs.parse_args(["--seeds", "0"])
    with pytest.raises(SystemExit):
        rs.parse_args(["--arg", "novalue"])
    with pytest.raises(SystemExit, match="unknown suite"):
        rs.resolve([], "nope", rs.load_catalogue())
    with pytest.raises(SystemExit, match="neither"):
        rs.resolve(["no_such_scenario"], None, rs.load_catalogue())
    assert [s.name for s in rs.resolve(["sp2"], "paper", rs.load_catalogue())] == ["sp0", "sp1_dense", "sp2", "sp2"]


def test_a_success_whose_camera_saw_nobody_in_a_world_with_people_is_not_exercised():
    run = rs.Run(rs.Scenario("s", rs.SUITES), 0)
    blind = rs.make_row(run, *_summaries(people=12, seen=0), None, 0, 1.0, "/")
    assert blind["success"] is None and blind["not_exercised"] and "saw none of the 12 people" in blind["reason"]
    seen = rs.make_row(run, *_summaries(people=12, seen=3), None, 0, 1.0, "/")
    assert seen["success"] and not seen["not_exercised"] and (seen["people"], seen["people_seen"]) == (12, 3)
    empty = rs.make_row(run, *_summaries(people=0, seen=0), None, 0, 1.0, "/")      # nobody to see: a success
    assert empty["success"] and not empty["not_exercised"]
    unsafe = rs.make_row(run, *_summaries(success=False, distance=1.0, people=12, seen=0), None, 0, 1.0, "/")
    assert unsafe["success"] is False and not unsafe["not_exercised"]             # a failure stays one
    rows = [blind, seen, unsafe]
    summary = rs.summarise(rows)
    assert summary["runs"] == 3 and summary["not_exercised"] == 1
    assert summary["success_rate"] == pytest.approx(1 / 2)                         # over the exercised runs
    text = rs.table(rows, summary)
    assert "runs 3, not exercised 1, success 50.0 %" in text
    assert " n/e " in text.splitlines()[2]


def test_people_in_view_of_a_downward_camera():
    camera = StereoCamera()
    T = optical_pose(vehicle_pose(5.0, 5.0, 10.0, 0.0), (0.0, 0.0, 0.0))
    half_x = 9.1 * np.tan(camera.hfov / 2) * 480 / 640   # image up = the vehicle's forward (x at yaw 0)
    half_y = 9.1 * np.tan(camera.hfov / 2)
    points = [(5, 5, 0.9), (5 + half_x - 0.2, 5, 0.9), (5 + half_x + 0.2, 5, 0.9), (5, 5 - half_y + 0.2, 0.9),
              (5, 5 + half_y + 0.2, 0.9), (5, 5, 12.0)]
    assert in_view(points, T, camera.K, camera.width, camera.height).tolist() == \
        [True, True, False, True, False, False]     # the last one above the camera
    view = PeopleInView()
    view.update(["a", "b"], [(5, 5), (40, 5)], T, camera.K, camera.width, camera.height)
    view.update(["a", "b", "c"], [(5, 5), (30, 5), (6, 4)], T, camera.K, camera.width, camera.height)
    view.update([], [], T, camera.K, camera.width, camera.height)
    assert view.summary() == {"people": 3, "people_seen": 2}
    turned = optical_pose(vehicle_pose(5.0, 5.0, 10.0, np.pi / 2), (0.0, 0.0, 0.0))   # heading north
    assert in_view([(5 + half_x + 0.2, 5, 0.9)], turned, camera.K, camera.width, camera.height).tolist() == [True]


# ----------------------------------------------------------------------------- the intruder's walk, figures

def test_crowd_redirect_walks_a_waiting_walker_to_the_goal_and_stops():
    import numpy as np
    from safety_pipeline.sim.social_force import Crowd
    from safety_pipeline.sim.spec import PersonSpec
    crowd = Crowd([PersonSpec("intruder", (0.0, 0.0), radius=0.4, waypoints=[(0.0, 0.0)], cyclic=False,
                              velocity=1.5),
                   PersonSpec("standing", (20.0, 20.0))])
    for _ in range(20):
        crowd.step(0.05)
    assert np.linalg.norm(crowd.position[0]) < 0.1           # waits where it stands
    crowd.redirect("intruder", (6.0, 0.0))
    for _ in range(200):                                      # 10 s
        crowd.step(0.05)
    assert np.linalg.norm(crowd.position[0] - (6.0, 0.0)) < crowd.goal_tolerance
    assert np.linalg.norm(crowd.velocity[0]) < 0.2            # stopped there
    with pytest.raises(ValueError, match="standing"):
        crowd.redirect("standing", (0.0, 0.0))
    with pytest.raises(KeyError):
        crowd.redirect("nobody", (0.0, 0.0))


def test_touchdown_speed_brings_the_walker_there_at_touchdown_within_walking_speeds():
    from safety_pipeline.tools.monitor import time_to_touchdown, touchdown_speed
    assert time_to_touchdown((0.0, 0.0, 10.0), (6.0, 8.0), True, 2.5, 0.5) == pytest.approx(4.0 + 20.0)
    assert time_to_touchdown((0.0, 0.0, 7.0), (6.0, 8.0), False, 2.5, 0.7) == pytest.approx(10.0)
    assert time_to_touchdown((0.0, 0.0, -0.1), (0.0, 0.0), False, 2.5, 0.7) == 0.0
    assert touchdown_speed((0.0, 0.0), (7.0, 0.0), 14.0) == pytest.approx(0.5)
    assert touchdown_speed((0.0, 0.0), (1.0, 0.0), 14.0) == 0.3                        # no slower
    assert touchdown_speed((0.0, 0.0), (30.0, 0.0), 1.0) == 2.0                        # no faster
    assert touchdown_speed((0.0, 0.0), (3.0, 0.0), 0.0) == 2.0                         # on the ground


def test_crowd_redirect_at_a_given_speed():
    import numpy as np
    from safety_pipeline.sim.social_force import Crowd
    from safety_pipeline.sim.spec import PersonSpec
    crowd = Crowd([PersonSpec("intruder", (0.0, 0.0), radius=0.4, waypoints=[(0.0, 0.0)], cyclic=False,
                              velocity=1.5)])
    crowd.redirect("intruder", (20.0, 0.0), speed=0.6)
    for _ in range(200):                                      # 10 s
        crowd.step(0.05)
    assert 5.0 < crowd.position[0][0] < 6.5                   # 0.6 m/s, not its own 1.5 m/s
    with pytest.raises(ValueError, match="speed"):
        crowd.redirect("intruder", (0.0, 0.0), speed=0.0)


def test_figures(tmp_path):
    import numpy as np
    from safety_pipeline.tools import scenario_plots
    folder = tmp_path / "run"
    folder.mkdir()
    (folder / "evaluation.json").write_text(json.dumps({
        "touchdown_position": [1.0, 2.0, 0.0],
        "series": {"t": [1.0, 2.0, 3.0], "iou": [0.5, None, 0.7], "valid_percentage": [100.0, 98.0, None]},
        "trajectory": {"t": [0.0, 1.0], "x": [0.0, 1.0], "y": [0.0, 2.0]}}))
    grid = np.zeros((20, 30), np.int8)
    grid[5:9, 5:9] = 100
    grid[12, 12] = -120
    grid[13, 13] = 106
    np.savez_compressed(folder / "monitor.npz", grid=grid, people=np.array([[3.5, 3.5]]), resolution=0.5,
                        origin=(0.0, 0.0))
    run = rs.Run(rs.Scenario("s", rs.SUITES), 0)
    row = rs.make_row(run, *_summaries(), None, 0, 1.0, folder)
    assert scenario_plots.mission_figure(row, tmp_path / "mission.png")
    scenario_plots.fig5([row], tmp_path / "fig5.png")
    scenario_plots.fig3(tmp_path / "fig3.png", sides=(50, 100))
    for name in ("mission.png", "fig5.png", "fig3.png"):
        assert (tmp_path / name).stat().st_size > 5000
    crashed = rs.make_row(run, None, None, None, 1, 1.0, tmp_path / "missing")
    assert not scenario_plots.mission_figure(crashed, tmp_path / "none.png")


def test_stop_also_ends_what_the_launch_left_running_in_sessions_of_their_own(tmp_path):
    # roslaunch starts the master and the nodes with setsid; one interrupted as it starts up exits
    # before them. Each names its log folder, under the mission's folder, in its command line.
    node = f"import time; time.sleep(60)  # __log:={tmp_path}/log/master.log"
    launch = subprocess.Popen(["setsid", "--fork", sys.executable, "-c", node], start_new_session=True)
    launch.wait(5)
    marker = f"{tmp_path}/".encode()
    deadline = time.monotonic() + 5
    while not rs._processes_naming(marker) and time.monotonic() < deadline:
        time.sleep(0.1)
    (orphan,) = rs._processes_naming(marker)
    assert int(Path(f"/proc/{orphan}/stat").read_text().rsplit(")", 1)[1].split()[3]) != launch.pid  # another session
    rs._stop(launch, tmp_path)
    assert rs._processes_naming(marker) == [], "the launch's master is still running"
