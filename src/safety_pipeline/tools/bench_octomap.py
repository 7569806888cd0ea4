"""bench_octomap: the temporal octomap figures against their targets (docs/nodes/temporal_octomap.md).

Runs the C++ benchmark ``bench_temporal_octomap`` built with the package (the core class is
C++): survey median ms of footprint + insert + expire + project per frame, the 10-minute soak's
node growth ratio, and the ms for one cloud of 10^5 points. Its output is printed as is; with
--json its last line is one JSON object (``insert_project_ms_median``, ``node_growth_ratio_soak``,
``cloud_1e5_points_ms``, ...).
"""
import argparse
import subprocess
import sys

from catkin.find_in_workspaces import find_in_workspaces


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="end with one JSON line")
    args = parser.parse_args(argv)
    found = find_in_workspaces(["libexec"], project="safety_pipeline", path="bench_temporal_octomap",
                               first_match_only=True)
    if not found:
        print("bench_octomap: bench_temporal_octomap is not built; run make setup first", file=sys.stderr)
        return 2
    return subprocess.call([found[0]] + (["--json"] if args.json else []))
