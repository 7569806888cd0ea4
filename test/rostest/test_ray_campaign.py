#!/usr/bin/env python3
"""run_scenarios --ray: the same rows on a Ray cluster as with --jobs, a mission per node on two
nodes, nothing lost when a worker dies, Ctrl-C leaves no roslaunch behind (on Ray and in a local
run, which then starts no more missions), an unreachable address fails before any mission. Every Ray process binds to the loopback (ray_runner.LOOPBACK_ONLY)."""
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest
from pathlib import Path

import rostest

from safety_pipeline.tools import ray_runner
from safety_pipeline.tools import run_scenarios as rs

os.environ[ray_runner.LOOPBACK_ONLY] = "0"  # before ray is imported
import ray  # noqa: E402
from ray.cluster_utils import Cluster  # noqa: E402

SCRIPT = str(Path(rs.__file__).resolve().parents[3] / "scripts" / "run_scenarios")
RAY_FIELDS = {"executor", "node", "attempts", "lost"}
SCRATCH = "ray_mission_"  # the prefix of a Ray task's mission folder, in its roslaunch's command line


def mission_processes(launch_only=False, marker=SCRATCH):
    """PIDs of the processes of the missions still running whose folder holds ``marker`` (Ray
    tasks' by default; roslaunch, the master and every node name their mission's folder in their
    command line), or of their roslaunch only."""
    found = []
    for pid in rs._processes_naming(marker.encode()):
        try:
            command = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if not launch_only or any(b"roslaunch" in part for part in command[:2]):
            found.append(pid)
    return found


def wait_until(condition, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.5)
    return False


def rows_of(path):
    return json.loads(Path(path).read_text())["runs"]


class RayCampaign(unittest.TestCase):
    def setUp(self):
        self.folder = Path(tempfile.mkdtemp(prefix="ray_campaign_"))

    def run_driver(self, *args, timeout=600):
        return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True, timeout=timeout,
                              env=dict(os.environ, **{ray_runner.LOOPBACK_ONLY: "0"}))

    def on_cluster(self, nodes):
        cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 2, "include_dashboard": False})
        for _ in range(nodes - 1):
            cluster.add_node(num_cpus=2)
        self.addCleanup(cluster.shutdown)
        self.addCleanup(ray.shutdown)
        return cluster

    def test_local_demo_suite_gives_the_rows_of_jobs(self):
        result = self.run_driver("--suite", "demo", "--ray", "local", "--json", str(self.folder / "r.json"),
                                 "--out", str(self.folder / "runs"))
        self.assertEqual(result.returncode, 0, result.stdout[-2000:] + result.stderr[-2000:])
        (row,) = rows_of(self.folder / "r.json")
        local = rs.make_row(rs.Run(rs.load_catalogue()[0]["short_survey"], 0), None, None, "", None, 0.0, "")
        self.assertEqual(set(row) - {"intrusion"}, set(local) | RAY_FIELDS)
        self.assertTrue(row["success"], row)
        self.assertEqual((row["executor"], row["attempts"], row["lost"]), ("ray", 1, []))
        self.assertTrue((Path(row["folder"]) / "evaluation.json").is_file(), "the run's folder came back")

    def test_two_nodes_fly_a_mission_each(self):
        cluster = self.on_cluster(2)
        status = rs.main(["--scenario", "no_people", "--seeds", "2", "--ray", cluster.address,
                          "--json", str(self.folder / "r.json")])
        rows = rows_of(self.folder / "r.json")
        self.assertEqual(status, 0, rows)
        self.assertTrue(all(r["success"] for r in rows), rows)
        self.assertEqual(len({r["node"]["node_id"] for r in rows}), 2, [r["node"] for r in rows])

    def test_a_killed_worker_s_mission_is_retried_and_lands(self):
        cluster = self.on_cluster(2)
        killed = []

        def kill_the_worker():
            if wait_until(lambda: mission_processes(launch_only=True), 120):
                time.sleep(15.0)   # the mission is flying
                launch = mission_processes(launch_only=True)[0]
                worker = int(Path(f"/proc/{launch}/stat").read_text().split()[3])  # roslaunch's parent
                os.kill(worker, signal.SIGKILL)
                killed.append(worker)
        threading.Thread(target=kill_the_worker, daemon=True).start()
        rs.main(["--scenario", "no_people", "--ray", cluster.address, "--json", str(self.folder / "r.json")])
        (row,) = rows_of(self.folder / "r.json")
        self.assertTrue(killed, "no mission's worker was found to kill")
        self.assertEqual(row["attempts"], 2, row)
        self.assertEqual(len(row["lost"]), 1, row)
        self.assertTrue(row["success"], row)
        self.assertTrue(wait_until(lambda: not mission_processes(), 30), f"mission processes left: {mission_processes()}")

    def test_ctrl_c_cancels_and_leaves_no_mission_process(self):
        driver = subprocess.Popen([sys.executable, SCRIPT, "--scenario", "no_people", "--seeds", "2", "--ray", "local"],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                  env=dict(os.environ, **{ray_runner.LOOPBACK_ONLY: "0"}))
        self.assertTrue(wait_until(mission_processes, 120), "no mission started")
        driver.send_signal(signal.SIGINT)
        driver.wait(60)
        self.assertTrue(wait_until(lambda: not mission_processes(), 40), f"mission processes left: {mission_processes()}")

    def test_ctrl_c_of_a_local_run_stops_its_missions_and_starts_no_more(self):
        out = self.folder / "local_runs"
        driver = subprocess.Popen([sys.executable, SCRIPT, "--scenario", "no_people", "--seeds", "3", "--jobs", "1",
                                   "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        missions = f"{out}/"   # in a mission's command line, not in the driver's --out
        self.assertTrue(wait_until(lambda: mission_processes(launch_only=True, marker=missions), 120),
                        "no mission started")
        driver.send_signal(signal.SIGINT)
        driver.wait(60)
        self.assertTrue(wait_until(lambda: not mission_processes(marker=missions), 10),
                        f"mission processes left: {mission_processes(marker=missions)}")
        self.assertEqual(sorted(p.name for p in out.iterdir()), ["000_no_people_0"])   # no second mission

    def test_unreachable_address_fails_before_any_mission(self):
        start = time.monotonic()
        result = self.run_driver("--scenario", "no_people", "--ray", "ray://127.0.0.1:9", timeout=60)
        self.assertEqual(result.returncode, 2, result.stdout + result.stderr)
        self.assertLess(time.monotonic() - start, 30.0)
        self.assertIn("cannot reach the Ray cluster at 'ray://127.0.0.1:9'", result.stderr)
        self.assertNotIn("missions on Ray", result.stdout)


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "ray_campaign", RayCampaign)
