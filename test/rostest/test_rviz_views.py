#!/usr/bin/env python3
"""rviz_check on every config of config/rviz/ against the running simulator and pipeline."""
import json
import os
import subprocess
import sys
import unittest
from pathlib import Path

import rospkg
import rospy
import rostest
from nav_msgs.msg import OccupancyGrid

PACKAGE = Path(rospkg.RosPack().get_path("safety_pipeline"))
SCREENSHOTS = Path(rospkg.get_test_results_dir()) / "safety_pipeline" / "rviz_screenshots"


class TestRvizViews(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_rviz_views")
        # The pipeline is up once the landing commander answers a projected map.
        rospy.wait_for_message("/occupancy_output", OccupancyGrid, timeout=120.0)

    def check(self, config):
        env = dict(os.environ)
        env.pop("DISPLAY", None)  # rviz_check starts its own Xvfb
        result = subprocess.run([sys.executable, "-m", "safety_pipeline.tools.rviz_check", "--json", "--timeout", "30",
                                 "--screenshots", str(SCREENSHOTS), str(config)],
                                capture_output=True, text=True, timeout=150, env=env)
        report = result.stdout.strip().splitlines()
        self.assertTrue(report, f"rviz_check printed nothing: {result.stderr[-2000:]}")
        self.assertEqual(result.returncode, 0, "\n".join(report[:-1]) + result.stderr[-1000:])
        outcome = json.loads(report[-1])
        self.assertTrue(outcome["displays"])
        self.assertTrue(all(d["level"] == "Ok" for d in outcome["displays"]), outcome["displays"])
        self.assertGreater(Path(outcome["screenshot"]).stat().st_size, 10000)

    def test_every_config_shows_its_displays_ok(self):
        configs = sorted((PACKAGE / "config" / "rviz").glob("*.rviz"))
        self.assertGreaterEqual(len(configs), 2)
        for config in configs:
            with self.subTest(config=config.name):
                self.check(config)


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "rviz_views", TestRvizViews)
