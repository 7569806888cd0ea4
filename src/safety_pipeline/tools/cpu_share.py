"""cpu_share: where the CPU goes while missions run, per program (the share of one core).

Reads every process's user + system time from /proc twice, ``--seconds`` apart, and prints the
programs (a node's script name, else the process name) that used the most, summed over their
processes: with two missions on two cores, which nodes take the cores from the detector.
"""
import argparse
import collections
import os
import time
from pathlib import Path

LAUNCHERS = {"python", "python3", "bash", "sh", "env"}  # a command's first words that name no program


def program(pid):
    """The program a process runs: the first word of its command line that is no interpreter."""
    words = (Path("/proc", pid, "cmdline").read_bytes().split(b"\0")[:3])
    for word in words:
        name = os.path.basename(word.decode(errors="replace"))
        if name and name not in LAUNCHERS:
            return name
    stat = Path("/proc", pid, "stat").read_text()
    return stat[stat.index("(") + 1:stat.rindex(")")]


def cpu_seconds():
    """``{pid: (program, user + system seconds)}`` of every process that can still be read."""
    ticks = os.sysconf("SC_CLK_TCK")
    out = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            fields = stat[stat.rindex(")") + 2:].split()
            out[entry.name] = (program(entry.name), (int(fields[11]) + int(fields[12])) / ticks)
        except (OSError, ValueError, IndexError):  # the process ended meanwhile
            continue
    return out


def shares(before, after, seconds):
    """Per program, the % of one core its processes used between the two readings."""
    used = collections.Counter()
    for pid, (name, total) in after.items():
        used[name] += 100.0 * (total - before.get(pid, (name, 0.0))[1]) / seconds
    return used


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="length of the reading")
    parser.add_argument("--top", type=int, default=12, help="programs printed")
    args = parser.parse_args(argv)
    before = cpu_seconds()
    time.sleep(args.seconds)
    used = shares(before, cpu_seconds(), args.seconds)
    for name, share in used.most_common(args.top):
        print(f"{name:28s} {share:6.1f} %")
    print(f"all programs {sum(used.values()):.1f} % of one core over {args.seconds:g} s, {os.cpu_count()} cores")
