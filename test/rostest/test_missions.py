#!/usr/bin/env python3
"""Whole missions on the embedded simulator with the whole pipeline, each launched by run_scenarios'
run_mission (mission.launch, its own ROS master and UDP ports, sim time), one after the other, each case
one mission of its own (its own folder):

- the demo (SP2, short survey): lands, succeeds, touchdown >= the safety radius from everyone,
  the map and candidates measured (IoU, valid points), every module's timing recorded;
- an intruder sent onto the active target during the descent: the commander gives the target up
  (retarget, hold or abort) within REACTION_LIMIT s of sim time after the intrusion, or before it
  (pre-empted: it saw the walker coming), and, once the intruder has walked back, still lands
  safely;
- the map stops during the descent (the map node killed): the commander aborts on the stale map
  (the vehicle climbs back) and never lands before the time limit;
- the detector killed when the commander engages: roslaunch respawns it, it publishes again, the
  commander never descends on the map that only expires meanwhile, and the mission lands safely;
- the MAVLink bridge stopped for 3 s during the approach: the commander sees the link lost, the
  vehicle's failsafe loiters, the commander resumes when the link is back and lands safely;
- the camera at 0.6 Hz: the map's newest observation gets older than the touchdown may be made on,
  the commander pauses the last part of the descent on such maps and still lands safely.
"""
import dataclasses
import tempfile
import unittest
from pathlib import Path

import rostest

from safety_pipeline.core.evaluation import IN_AIR, LANDING, ON_GROUND
from safety_pipeline.tools import run_scenarios as rs

SAFETY_RADIUS = 2.0
MAP_TIMEOUT = 3.0      # s, mission.launch's map_timeout
REACTION_LIMIT = 3.0   # s of sim time: a behaviour bound (detection, map, commander); the target is 0.5 s


class Missions(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.catalogue = rs.load_catalogue()[0]
        cls.folder = Path(tempfile.mkdtemp(prefix="missions_test_"))

    def fly(self, name, **changes):
        scenario = dataclasses.replace(self.catalogue[name], **changes)
        row = rs.run_mission(rs.Run(scenario, 0), self.folder / name, 1.0, {})
        print(f"{name}: {row}")
        return row

    def assert_safe_landing(self, row):
        self.assertIsNone(row["reason"], row)
        self.assertEqual(row["end"], "touchdown")
        self.assertTrue(row["landed"])
        self.assertTrue(row["success"])
        self.assertGreaterEqual(row["min_distance_m"], SAFETY_RADIUS)

    def test_demo_lands_safely(self):
        row = self.fly("short_survey")
        self.assert_safe_landing(row)
        self.assertGreater(row["land_points"], 0)
        self.assertGreaterEqual(row["valid_percentage"], 90.0)
        for module in rs.MODULES:
            self.assertGreater(row[f"{module}_ms"], 0.0, module)

    def test_intruder_during_descent(self):
        row = self.fly("intruder_descent")
        self.assert_safe_landing(row)
        intrusion = row["intrusion"]
        self.assertIsNotNone(intrusion["trigger_time"])
        self.assertIsNotNone(intrusion["intrusion_time"], intrusion)
        self.assertIn(intrusion["reaction"], ("retarget", "no target", "HOLD", "ABORT"))
        # before the intrusion only when it pre-empted (it saw the walker coming, as far ahead as its
        # predicted path shows), then the walker walked on to the abandoned target rather than
        # chasing the next one
        if not intrusion["preempted"]:
            self.assertGreaterEqual(row["reaction_s"], 0.0, intrusion)
        self.assertLessEqual(row["reaction_s"], REACTION_LIMIT, intrusion)

    def test_map_stops_during_descent(self):
        row = self.fly("fault_map_stops", max_duration=45.0)
        self.assertIsNone(row["reason"], row)
        self.assertTrue(row["success"])
        self.assertFalse(row["landed"])
        self.assertEqual(row["end"], "timeout")
        fault_time = rs._read_json(Path(row["folder"]) / "monitor.json")["fault"]["time"]
        self.assertIsNotNone(fault_time)
        # No map, no commander ~debug: the abort shows in the vehicle (evaluator's trajectory): it was
        # descending (LANDING) when the map stopped, then climbs back (IN_AIR) and stays in the air.
        trajectory = rs._read_json(Path(row["folder"]) / "evaluation.json")["trajectory"]
        after = [(z, state) for t, z, state in zip(trajectory["t"], trajectory["z"], trajectory["landed_state"])
                 if t >= fault_time]
        self.assertIn(LANDING, [state for _, state in after[:30]])
        self.assertEqual(after[-1][1], IN_AIR, after[-20:])
        self.assertNotIn(ON_GROUND, [state for _, state in after])
        lowest = min(z for z, _ in after)
        self.assertGreater(after[-1][0], lowest + 0.5)   # climbed back from the lowest point

    def test_detector_killed_respawns(self):
        row = self.fly("fault_detector_killed")
        self.assert_safe_landing(row)
        fault = rs._read_json(Path(row["folder"]) / "monitor.json")["fault"]
        self.assertIsNotNone(fault["time"], fault)
        self.assertIsNotNone(fault["end"], "the respawned detector never published")
        self.assertGreater(fault["end"], fault["time"])
        monitor = rs._read_json(Path(row["folder"]) / "monitor.json")
        self.assertGreater(monitor["touchdown_time"], fault["end"])   # not landed while it was down
        if fault["end"] - fault["time"] > MAP_TIMEOUT + 0.5:
            # the map kept coming without observations: the commander held or aborted on it
            stale = [s for s in monitor["commander_states"] if fault["time"] <= s["t"] <= fault["end"] + 0.5
                     and s["reason"].startswith("map stale")]
            self.assertTrue(stale, monitor["commander_states"])

    def test_link_cut_loiters_then_resumes(self):
        row = self.fly("fault_link_cut")
        self.assert_safe_landing(row)
        monitor = rs._read_json(Path(row["folder"]) / "monitor.json")
        fault = monitor["fault"]
        self.assertIsNotNone(fault["time"], fault)
        self.assertAlmostEqual(fault["end"] - fault["time"], 3.0, delta=1.0)
        # the commander carried on after the link came back: it descended after the cut
        after = [s["state"] for s in monitor["commander_states"] if s["t"] >= fault["time"]]
        self.assertIn("DESCEND", after, monitor["commander_states"])

    def test_slow_camera_pauses_the_descent(self):
        row = self.fly("fault_slow_camera")
        self.assert_safe_landing(row)
        # The commander logs every change of its state or reason (the monitor sees them per map only).
        logged = "".join(path.read_text(errors="replace") for path in (Path(row["folder"]) / "log").rglob("*.log"))
        self.assertIn("state DESCEND (descent paused: map", logged)
        self.assertIn("state DESCEND (descent resumed)", logged)


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "missions", Missions)
