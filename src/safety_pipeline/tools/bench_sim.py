"""bench_sim: the simulator's speed figures against their targets (docs/simulator.md).

Runs pinned to one CPU core with OpenCV single-threaded and prints one line per figure: wall
median and 95th percentile (and the CPU-time median, which a busy machine inflates less) of the
stereo render (640x480 pair over the authors' SP0 crowd when the shared data is there, else the
small_crowd scenario, from 10 m and 25 m) and of one social-force step of 100 walking people.
"""
import argparse
import os
import time
from pathlib import Path

import cv2
import numpy as np

from safety_pipeline.sim.camera import StereoCamera, vehicle_pose
from safety_pipeline.sim.scenario import load_scenario
from safety_pipeline.sim.social_force import Crowd
from safety_pipeline.sim.spec import PersonSpec
from safety_pipeline.sim.world import World

REPO = Path(__file__).resolve().parents[3]
SP0 = REPO.parent / "shared" / "data" / "worlds" / "baylands_bench_SP0.world"
SMALL = REPO / "config" / "scenarios" / "small_crowd.yaml"


def timings(function, repeat):
    """``(median, p95, CPU median)`` in ms of ``repeat`` calls: wall time, and the calling thread's CPU time
    (what the call costs when the machine is shared)."""
    wall, cpu = [], []
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), time.thread_time()
        function()
        wall.append((time.perf_counter() - start) * 1000.0)
        cpu.append((time.thread_time() - start_cpu) * 1000.0)
    return np.median(wall), np.percentile(wall, 95), np.median(cpu)


def report(name, median, p95, target, cpu=None):
    verdict = "ok" if median <= target else "MISSED"
    extra = "" if cpu is None else f"  (CPU median {cpu:.3f} ms)"
    print(f"{name:<52} median {median:7.3f} ms  p95 {p95:7.3f} ms  target <= {target:g} ms  {verdict}{extra}")


def render(repeat):
    source = SP0 if SP0.is_file() else SMALL
    world = World(load_scenario(source), StereoCamera(), mount_xyz=(0.01, 0.025, -0.035))
    centre = world.crowd.position.mean(axis=0)
    for altitude in (10.0, 25.0):
        pose = vehicle_pose(centre[0], centre[1], altitude, 0.3)
        world.render(pose)
        median, p95, cpu = timings(lambda: world.render(pose), repeat)
        report(f"stereo render 640x480 pair, {source.stem}, {altitude:.0f} m", median, p95, 10.0, cpu)


def social_force(repeat):
    rng = np.random.default_rng(1)
    specs = [PersonSpec(f"w{i}", tuple(rng.uniform(0, 40, 2)), radius=0.4,
                        waypoints=[tuple(rng.uniform(0, 40, 2)) for _ in range(3)],
                        group=f"g{i // 3}" if i < 30 else "") for i in range(100)]
    crowd = Crowd(specs)
    for _ in range(100):
        crowd.step(0.05)
    median, p95, cpu = timings(lambda: crowd.step(0.05), repeat)
    report("social-force step, 100 walking people (30 in groups)", median, p95, 1.0, cpu)


# == MAVLink round trip (vehicle emulator) ==
def _emulator_process(port, stop, rate):
    """The vehicle emulator in a process of its own (as the node is), on the wall clock."""
    from safety_pipeline.sim.mavlink_link import MavlinkEndpoint, UdpTransport
    from safety_pipeline.sim.vehicle import Vehicle
    from safety_pipeline.sim.vehicle_mavlink import VehicleEmulator

    endpoint = MavlinkEndpoint(UdpTransport(("127.0.0.1", 0)), 1, 1)
    port.put(endpoint.transport.socket.getsockname()[1])
    emulator = VehicleEmulator(Vehicle(), endpoint, log=lambda text: None)
    tick = 1.0 / rate
    next_tick = time.monotonic()
    while not stop.is_set():
        emulator.step(time.monotonic())
        next_tick += tick
        time.sleep(max(0.0, next_tick - time.monotonic()))
    endpoint.close()


def mavlink_round_trip(repeat):
    """Setpoint -> emulator -> pose back through the bridge, over MAVLink 2 on loopback UDP.

    The emulator runs in its own process at 50 Hz, the bridge in this one. The vehicle hovers;
    each setpoint lies 50 m on the other side of it, so the first pose computed after the
    emulator took the setpoint is the first whose velocity change points the new way (the
    acceleration limit flips at once). Setpoints go out at a random phase of the emulator's
    tick, as an offboard controller's would, so the figure includes the wait for the next tick
    (0..20 ms, 10 ms on average) on top of the transport.
    """
    import multiprocessing
    import threading

    from safety_pipeline.sim.mavlink_bridge import Bridge
    from safety_pipeline.sim.mavlink_link import MavlinkEndpoint, UdpTransport

    rate = 50.0
    context = multiprocessing.get_context("fork")
    port, stop = context.Queue(), context.Event()
    child = context.Process(target=_emulator_process, args=(port, stop, rate), daemon=True)
    child.start()
    poses = []  # (arrival time, ENU position z, ENU velocity x)
    arrived = threading.Condition()

    def on_pose(position, attitude, velocity):
        with arrived:
            poses.append((time.perf_counter(), position[2], velocity[0]))
            arrived.notify_all()

    bridge = Bridge(MavlinkEndpoint(UdpTransport(("127.0.0.1", 0), ("127.0.0.1", port.get(timeout=10.0))),
                                    1, 240, peer_system=1), on_pose=on_pose).start()
    try:
        deadline = time.monotonic() + 5.0
        while not bridge.state.connected and time.monotonic() < deadline:
            time.sleep(0.05)
        for _ in range(30):  # 1.5 s of stream, then OFFBOARD, arm and climb to 2 m
            bridge.send_setpoint((0.0, 0.0, 2.0))
            time.sleep(0.05)
        if bridge.set_mode("OFFBOARD") != 0 or bridge.arm(True) != 0:
            print("MAVLink round trip: the emulator refused OFFBOARD or arming; no figure")
            return
        while abs(poses[-1][1] - 2.0) > 0.1:
            bridge.send_setpoint((0.0, 0.0, 2.0))
            time.sleep(0.05)
        rng = np.random.default_rng(5)
        samples, side = [], 1.0
        for _ in range(repeat):
            with arrived:
                arrived.wait(0.5)  # just after a pose: then a random phase of the tick
                count = len(poses)
            time.sleep(rng.uniform(0.0, 1.0 / rate))
            side = -side
            sent = time.perf_counter()
            bridge.send_setpoint((50.0 * side, 0.0, 2.0))
            with arrived:
                while True:
                    reflected = [t for (t, _, v), (_, _, before) in zip(poses[count:], poses[count - 1:])
                                 if t > sent and (v - before) * side > 0]
                    if reflected or not arrived.wait(0.5):
                        break
            if reflected:
                samples.append((reflected[0] - sent) * 1000.0)
        median, p95 = np.median(samples), np.percentile(samples, 95)
        report(f"MAVLink setpoint -> emulator -> pose ({len(samples)} of {repeat})", median, p95, 20.0)
        acks = []
        for _ in range(min(repeat, 50)):  # a command at a random phase of the tick, for reference
            time.sleep(rng.uniform(0.0, 1.0 / rate))
            sent = time.perf_counter()
            bridge.set_mode("OFFBOARD")
            acks.append((time.perf_counter() - sent) * 1000.0)
        report("MAVLink set_mode -> COMMAND_ACK", np.median(acks), np.percentile(acks, 95), 20.0)
    finally:
        stop.set()
        bridge.close()
        child.join(timeout=5.0)


BENCHMARKS = [render, social_force, mavlink_round_trip]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=200, help="timed runs per figure (default 200)")
    args = parser.parse_args(argv)
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    cv2.setNumThreads(1)
    print(f"bench_sim: one core (cpu {min(os.sched_getaffinity(0))}), OpenCV {cv2.__version__}, "
          f"{args.repeat} runs per figure")
    for benchmark in BENCHMARKS:
        benchmark(args.repeat)
