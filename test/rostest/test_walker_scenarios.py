#!/usr/bin/env python3
"""One whole mission on each of the walker scenarios joggers, busy_plaza, converging and
stand_then_walk, each launched by run_scenarios' run_mission (mission.launch, its own ROS master
and UDP ports, sim time), with the commander that avoids the people's predicted paths
(``predict: true``, whatever mission.launch's default): the vehicle lands, touchdown at least the
safety radius from everyone, within the scenario's max_duration (<= 120 s of sim time), and the
camera saw the scenario's people (the mission exercised the pipeline).
"""
import tempfile
import unittest
from pathlib import Path

import rostest

from safety_pipeline.tools import run_scenarios as rs

SAFETY_RADIUS = 2.0


class WalkerScenarios(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.catalogue = rs.load_catalogue()[0]
        cls.folder = Path(tempfile.mkdtemp(prefix="walker_scenarios_test_"))

    def fly(self, name):
        scenario = self.catalogue[name]
        self.assertLessEqual(scenario.max_duration, 120.0)
        row = rs.run_mission(rs.Run(scenario, 0, "predict", {"predict": "true"}), self.folder / name, 1.0, {})
        print(f"{name}: {row}")
        self.assertIsNone(row["reason"], row)
        self.assertEqual(row["end"], "touchdown", row)
        self.assertTrue(row["landed"] and row["success"], row)
        self.assertGreaterEqual(row["min_distance_m"], SAFETY_RADIUS, row)
        self.assertGreater(row["people_seen"], 0, row)
        self.assertFalse(row["not_exercised"], row)
        return row

    def test_joggers(self):
        self.fly("joggers")

    def test_busy_plaza(self):
        self.assertEqual(self.fly("busy_plaza")["people"], 40)

    def test_converging(self):
        self.fly("converging")

    def test_stand_then_walk(self):
        self.fly("stand_then_walk")

if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "walker_scenarios", WalkerScenarios)
