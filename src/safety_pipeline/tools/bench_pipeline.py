"""bench_pipeline: end-to-end latency of the flight pipeline on recorded stereo pairs (docs/architecture.md).

1. Renders ``--frames`` 640x480 stereo pairs once with the simulator's renderer: the busy_plaza
   crowd (40 walkers) stepped at ``--rate``, seen by the vehicle descending at 1.5 m/s from 30 m over
   the crowd's centre and hovering at 10 m; kept as an .npz in the temp folder while its key (frames,
   rate, the scenario and the simulator's sources) holds.
2. Starts a roscore on a free port and ``safety_pipeline.launch`` with its defaults (output to the
   log; launch args given after the options, ``detector_device:=cuda``, are passed on), every
   process on ``--cores`` cores.
3. Plays the pairs at ``--rate`` Hz on the wall clock as a vehicle gives them: per frame
   ``mavros/local_position/pose`` (pose_tf turns it into map -> base_link, the launch's static
   transforms give the camera mount), then both camera_infos and images, all stamped now;
   ``mavros/state`` and ``extended_state`` (connected, armed, POSCTL, in the air: the commander
   stays IDLE) once a second. A warm-up plays the first pair until the first output comes back.

An /occupancy_output is traced to its frame by its header stamp: the cloud keeps the images'
stamp, the map inserted from it the cloud's, the commander's grid the map's. The octomap's timer
maps are stamped now; they are traced through ``info.map_load_time`` (their newest cloud) and
counted apart. Prints, against the targets, the latency from the image stamp to the arrival of
its /occupancy_output (median, p95) and the frames per second that got one; the frames that reach
each stage (detector, octomap, commander), the latency of each stage and the nodes' ~debug
processing times. With --json the last line is one JSON object of every figure.
"""
import argparse
import hashlib
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import rosgraph
import rospy
from geometry_msgs.msg import PoseStamped
from mavros_msgs.msg import ExtendedState, State
from nav_msgs.msg import OccupancyGrid
from rospy.numpy_msg import numpy_msg
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import CameraInfo, Image, PointCloud2
from std_msgs.msg import Header

from safety_pipeline import conversions
from safety_pipeline.nodes.mission_monitor import MODULES
from safety_pipeline.nodes.sim_world import camera_info
from safety_pipeline.sim.camera import StereoCamera, vehicle_pose
from safety_pipeline.sim.scenario import load_scenario
from safety_pipeline.sim.world import World

REPO = Path(__file__).resolve().parents[3]
SCENARIO = REPO / "config" / "scenarios" / "busy_plaza.yaml"
RENDER_SOURCES = [SCENARIO] + [REPO / "src" / "safety_pipeline" / "sim" / name for name in
                               ("camera.py", "renderer.py", "social_force.py", "world.py")]
CACHE = Path(tempfile.gettempdir()) / "safety_pipeline_bench_pipeline"
CAMERA = StereoCamera()             # 640x480, the simulator's camera
MOUNT_XYZ = (0.01, 0.025, -0.035)   # safety_pipeline.launch's camera_xyz
TOP, BOTTOM, DESCENT_SPEED = 30.0, 10.0, 1.5   # m, m, m/s
OPTICAL_FRAME = "stereo_cam_optical"
TARGET_MEDIAN_MS, TARGET_SHARE = 150.0, 15.0 / 20.0   # ms; frames with an output, 15 of 20
REFERENCE = ("the authors' chain (1 Hz map timer, 2 Hz commander, ~100 ms GPU detection): "
             "up to about 1.5 s from image to grid")
READY_TIMEOUT = 120.0   # s for the nodes to come up (torch and the detector load first)
WARMUP_TIMEOUT = 60.0   # s of warm-up frames at most
DRAIN = 3.0             # s of listening after the last frame
STATE_PERIOD = 1.0      # s between mavros/state messages (MAVROS sends one per heartbeat)


# ---------------------------------------------------------------- recording
def recording(frames, rate):
    """``(images (frames, 2, H, W, 3) uint8 BGR left and right, poses (frames, 4, 4) T_map_base)``,
    rendered once and cached."""
    what = repr((frames, rate, CAMERA, MOUNT_XYZ, TOP, BOTTOM, DESCENT_SPEED)).encode()
    key = hashlib.sha1(what + b"".join(p.read_bytes() for p in RENDER_SOURCES)).hexdigest()[:12]
    path = CACHE / f"pairs_{frames}_{rate:g}hz_{key}.npz"
    if path.is_file():
        with np.load(path) as data:
            return data["images"], data["poses"]
    world = World(load_scenario(SCENARIO), CAMERA, MOUNT_XYZ, step=1.0 / rate)
    x, y = world.crowd.position.mean(axis=0)
    heights = np.maximum(BOTTOM, TOP - DESCENT_SPEED * np.arange(frames) / rate)
    poses = np.array([vehicle_pose(x, y, z, 0.0) for z in heights])
    images = np.empty((frames, 2, CAMERA.height, CAMERA.width, 3), np.uint8)
    for k, pose in enumerate(poses):
        images[k] = world.render(pose)
        world.step()
    CACHE.mkdir(exist_ok=True)
    for stale in CACHE.glob(f"pairs_{frames}_{rate:g}hz_*.npz"):   # of other sources
        stale.unlink()
    partial = CACHE / f"partial_{os.getpid()}.npz"
    np.savez(partial, images=images, poses=poses)
    os.replace(partial, path)
    return images, poses


# ---------------------------------------------------------------- the ROS side
class Stack:
    """roscore on a free port and safety_pipeline.launch, on ``cores`` cores; stopped by their process ids."""

    def __init__(self, log):
        self.log = log
        self.processes = []

    def start(self, cores, launch_args):
        with socket.socket() as probe:
            probe.bind(("localhost", 0))
            port = probe.getsockname()[1]
        os.environ["ROS_MASTER_URI"] = f"http://localhost:{port}"
        os.sched_setaffinity(0, sorted(os.sched_getaffinity(0))[:cores])   # inherited by every node
        with open(self.log, "w") as out:
            self.processes.append(subprocess.Popen(["roscore", "-p", str(port)], stdout=out, stderr=out,
                                                   start_new_session=True))
            deadline = time.monotonic() + 30.0
            while not rosgraph.is_master_online():
                if time.monotonic() > deadline or self.processes[0].poll() is not None:
                    raise RuntimeError(f"roscore did not start on port {port} (log {self.log})")
                time.sleep(0.2)
            self.processes.append(subprocess.Popen(
                ["roslaunch", "safety_pipeline", "safety_pipeline.launch", "output:=log", *launch_args],
                stdout=out, stderr=out, start_new_session=True))

    def alive(self):
        return all(process.poll() is None for process in self.processes)

    def stop(self):
        for process in reversed(self.processes):   # the launch first (it stops its nodes), then the core
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGINT)
            try:
                process.wait(timeout=15.0)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()


class Player:
    """The camera and the vehicle: stereo pairs with camera_info, the vehicle pose, its state."""

    def __init__(self, camera):
        self.camera = camera
        self.pose_pub = rospy.Publisher("/mavros/local_position/pose", PoseStamped, queue_size=10)
        self.state_pub = rospy.Publisher("/mavros/state", State, queue_size=2)
        self.extended_pub = rospy.Publisher("/mavros/extended_state", ExtendedState, queue_size=2)
        self.image_pubs = [rospy.Publisher(f"/stereo/{side}/image_raw", Image, queue_size=2)
                           for side in ("left", "right")]
        self.info_pubs = [rospy.Publisher(f"/stereo/{side}/camera_info", CameraInfo, queue_size=2)
                          for side in ("left", "right")]
        self.last_state = -np.inf

    def connected(self):
        return all(pub.get_num_connections() > 0 for pub in self.image_pubs + [self.pose_pub])

    def play(self, images, T_map_base):
        """One frame stamped now; returns its stamp (ns)."""
        stamp = rospy.Time.now()
        if time.monotonic() - self.last_state >= STATE_PERIOD:
            self.last_state = time.monotonic()
            self.state_pub.publish(State(header=Header(stamp=stamp), connected=True, armed=True, guided=True,
                                         mode="POSCTL", system_status=4))   # MAV_STATE_ACTIVE
            self.extended_pub.publish(ExtendedState(header=Header(stamp=stamp),
                                                    landed_state=ExtendedState.LANDED_STATE_IN_AIR))
        pose = PoseStamped(header=Header(stamp=stamp, frame_id="map"))
        p, q = pose.pose.position, pose.pose.orientation
        p.x, p.y, p.z = T_map_base[:3, 3]
        q.x, q.y, q.z, q.w = Rotation.from_matrix(T_map_base[:3, :3]).as_quat()
        self.pose_pub.publish(pose)
        header = Header(stamp=stamp, frame_id=OPTICAL_FRAME)
        for right, info_pub in zip((False, True), self.info_pubs):
            info_pub.publish(camera_info(self.camera, right, header))
        for image, image_pub in zip(images, self.image_pubs):
            image_pub.publish(conversions.array_to_image(image, "bgr8", header))
        return stamp.to_nsec()


class Recorder:
    """Arrival times (ns of ROS time) of the clouds, maps and outputs by header stamp (ns), the
    ``map_load_time`` of each map and output, and the nodes' ~debug messages by stamp."""

    STAGES = (("cloud", "/PointCloud", PointCloud2), ("map", "/projected_map", numpy_msg(OccupancyGrid)),
              ("output", "/occupancy_output", numpy_msg(OccupancyGrid)))

    def __init__(self):
        self.lock = threading.Lock()
        self.arrivals = {stage: {} for stage, _, _ in self.STAGES}
        self.load_times = {"map": {}, "output": {}}
        self.debug = {module: {} for module, _, _ in MODULES}
        self.subs = [rospy.Subscriber(topic, kind, self.on_message, stage, queue_size=50, buff_size=1 << 26,
                                      tcp_nodelay=True) for stage, topic, kind in self.STAGES]
        for module, topic, kind in MODULES:
            rospy.Subscriber(topic, kind, self.on_debug, module, queue_size=50)

    def outputs(self):
        with self.lock:
            return set(self.arrivals["output"])

    def connected(self):
        return all(sub.get_num_connections() > 0 for sub in self.subs)

    def on_message(self, msg, stage):
        arrival = rospy.Time.now().to_nsec()
        if stage != "cloud" and msg.info.map_load_time.is_zero():
            return   # a map of no observation yet (the octomap's timer before the first cloud)
        with self.lock:
            self.arrivals[stage].setdefault(msg.header.stamp.to_nsec(), arrival)
            if stage in self.load_times:
                self.load_times[stage][msg.header.stamp.to_nsec()] = msg.info.map_load_time.to_nsec()

    def on_debug(self, msg, module):
        with self.lock:
            self.debug[module][msg.header.stamp.to_nsec()] = msg


def wait(condition, timeout, what, stack):
    deadline = time.monotonic() + timeout
    while not condition():
        if not stack.alive():
            raise RuntimeError(f"the pipeline stopped while waiting for {what} (log {stack.log})")
        if time.monotonic() > deadline:
            raise RuntimeError(f"timed out after {timeout:.0f} s waiting for {what} (log {stack.log})")
        time.sleep(0.05)


def run(images, poses, rate, stack):
    """Plays the recording; ``(frame stamps, warm-up stamps, played seconds, recorder)``."""
    player, recorder = Player(CAMERA), Recorder()
    wait(lambda: player.connected() and recorder.connected(), READY_TIMEOUT,
         "the pipeline's nodes to subscribe to the camera and publish their outputs", stack)
    period = 1.0 / rate
    warmup = []
    deadline = time.monotonic() + WARMUP_TIMEOUT
    while not set(warmup) & recorder.outputs():
        if time.monotonic() > deadline or not stack.alive():
            raise RuntimeError(f"no /occupancy_output for {len(warmup)} warm-up frames (log {stack.log})")
        warmup.append(player.play(images[0], poses[0]))
        time.sleep(period)
    stamps = []
    start = time.monotonic()
    for k, (pair, pose) in enumerate(zip(images, poses)):
        time.sleep(max(0.0, start + k * period - time.monotonic()))
        stamps.append(player.play(pair, pose))
    played = time.monotonic() - start
    time.sleep(DRAIN)
    return stamps, warmup, played, recorder


# ---------------------------------------------------------------- figures
def _median(values):
    return float(np.median(values)) if len(values) else float("nan")


def _p95(values):
    return float(np.percentile(values, 95)) if len(values) else float("nan")


def _near(times, stamps, tolerance=1000):
    """bool per time (ns): one of ``stamps`` (ns) lies within ``tolerance`` ns. A map_load_time passes
    through a double of seconds in the octomap: it comes back within a few hundred ns of its stamp."""
    stamps, times = np.sort(np.fromiter(stamps, np.int64)), np.asarray(times, np.int64)
    if not len(stamps):
        return np.zeros(len(times), bool)
    k = np.searchsorted(stamps, times)
    below, above = stamps[np.maximum(k - 1, 0)], stamps[np.minimum(k, len(stamps) - 1)]
    return np.minimum(abs(times - below), abs(above - times)) <= tolerance


def figures(stamps, warmup, played, recorder, rate):
    with recorder.lock:
        arrivals = {stage: dict(times) for stage, times in recorder.arrivals.items()}
        load_times = {stage: dict(times) for stage, times in recorder.load_times.items()}
        debug = {module: dict(messages) for module, messages in recorder.debug.items()}
    frames, warm = set(stamps), set(warmup)
    reached = {stage: [s for s in stamps if s in times] for stage, times in arrivals.items()}
    counts = {}
    for stage in ("map", "output"):
        others = [s for s in arrivals[stage] if s not in frames and s not in warm]
        newest = [load_times[stage][s] for s in others]
        counts[f"{stage}s_by_load_time"] = int(_near(newest, frames).sum())
        counts[f"{stage}s_untraced"] = int((~_near(newest, frames | warm)).sum())
    latency = [(arrivals["output"][s] - s) / 1e6 for s in reached["output"]]
    through = [s for s in reached["output"] if s in arrivals["cloud"] and s in arrivals["map"]]

    def stage_ms(later, earlier):
        return _median([(arrivals[later][s] - (s if earlier is None else arrivals[earlier][s])) / 1e6
                        for s in through])

    def debug_ms(module, *fields):
        return _median([sum(getattr(m, f) for f in fields) for s, m in debug[module].items() if s in frames])

    out = {
        "frames": len(stamps), "rate_hz": rate, "played_hz": (len(stamps) - 1) / played if played else float("nan"),
        "warmup_frames": len(warmup), "cores": len(os.sched_getaffinity(0)),
        "clouds": len(reached["cloud"]), "maps": len(reached["map"]), "outputs": len(reached["output"]), **counts,
        "latency_ms_median": _median(latency), "latency_ms_p95": _p95(latency),
        "latency_ms_min": min(latency, default=float("nan")), "latency_ms_max": max(latency, default=float("nan")),
        "output_share": len(reached["output"]) / len(stamps),
        "image_to_cloud_ms_median": stage_ms("cloud", None), "cloud_to_map_ms_median": stage_ms("map", "cloud"),
        "map_to_output_ms_median": stage_ms("output", "map"),
        "detector_ms_median": debug_ms("point_cloud_generator", "total_ms"),
        "detect_ms_median": debug_ms("point_cloud_generator", "detect_ms"),
        "match_ms_median": debug_ms("point_cloud_generator", "match_ms"),
        "octomap_ms_median": debug_ms("temporal_octomap", "total_ms"),
        "commander_ms_median": debug_ms("landing_commander", "convert_ms", "total_ms", "output_ms"),
        "commander_convert_ms_median": debug_ms("landing_commander", "convert_ms"),
        "commander_search_ms_median": debug_ms("landing_commander", "total_ms"),
    }
    out["frames_per_s"] = out["output_share"] * rate
    out["latency_ok"] = out["latency_ms_median"] <= TARGET_MEDIAN_MS
    out["frames_ok"] = out["output_share"] >= TARGET_SHARE
    return out


def report(f, load_before):
    def verdict(ok):
        return "ok" if ok else "MISSED"
    n = f["frames"]
    print(f"played {n} frames at {f['played_hz']:.1f} Hz after {f['warmup_frames']} warm-up frames; "
          f"{f['cores']} cores, load average {load_before:.2f} -> {os.getloadavg()[0]:.2f}")
    print(f"frames reaching each stage: camera {n} -> detector clouds {f['clouds']} -> octomap maps {f['maps']} "
          f"-> commander outputs {f['outputs']}")
    print(f"octomap timer maps (stamped now; traced by map_load_time): {f['maps_by_load_time']} maps, "
          f"{f['outputs_by_load_time']} outputs; untraced: {f['maps_untraced']} maps, {f['outputs_untraced']} outputs")
    print(f"stage latency, median ms: image -> cloud {f['image_to_cloud_ms_median']:.1f}, cloud -> map "
          f"{f['cloud_to_map_ms_median']:.1f}, map -> output {f['map_to_output_ms_median']:.1f}")
    print(f"processing, median ms (~debug): detector {f['detector_ms_median']:.1f} (detect "
          f"{f['detect_ms_median']:.1f}, match {f['match_ms_median']:.1f}), octomap {f['octomap_ms_median']:.2f}, "
          f"commander {f['commander_ms_median']:.1f} (map and predicted cells {f['commander_convert_ms_median']:.1f}, "
          f"search {f['commander_search_ms_median']:.1f})")
    print(f"{'latency image stamp -> /occupancy_output':<44} median {f['latency_ms_median']:7.1f} ms  p95 "
          f"{f['latency_ms_p95']:7.1f} ms  target median <= {TARGET_MEDIAN_MS:g} ms  {verdict(f['latency_ok'])}")
    print(f"{'frames with an output':<44} {f['frames_per_s']:5.1f} of {f['rate_hz']:g} per s "
          f"({100 * f['output_share']:.0f} %)  target >= {100 * TARGET_SHARE:g} % (15 of 20)  "
          f"{verdict(f['frames_ok'])}")
    print(f"reference: {REFERENCE}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=300, help="stereo pairs played (default 300: 15 s at 20 Hz)")
    parser.add_argument("--rate", type=float, default=20.0, help="camera rate, Hz (default 20)")
    parser.add_argument("--cores", type=int, default=2, help="cores the pipeline runs on (default 2)")
    parser.add_argument("--json", action="store_true", help="end with one JSON line of the figures")
    parser.add_argument("launch_args", nargs="*", help="safety_pipeline.launch args (name:=value)")
    args = parser.parse_args(argv)
    if args.frames < 2 or args.rate <= 0 or args.cores < 1:
        parser.error("--frames must be >= 2, --rate > 0 and --cores >= 1")
    start = time.monotonic()
    images, poses = recording(args.frames, args.rate)
    print(f"bench_pipeline: {args.frames} pairs {images.shape[3]}x{images.shape[2]} at {args.rate:g} Hz "
          f"({SCENARIO.stem}, descent {TOP:g} m -> {BOTTOM:g} m at {DESCENT_SPEED:g} m/s), ready in "
          f"{time.monotonic() - start:.1f} s; safety_pipeline.launch {' '.join(args.launch_args) or '(defaults)'}",
          flush=True)
    load_before = os.getloadavg()[0]
    CACHE.mkdir(exist_ok=True)
    stack = Stack(CACHE / f"stack_{os.getpid()}.log")
    try:
        stack.start(args.cores, args.launch_args)
        rospy.init_node("bench_pipeline", disable_signals=True)
        result = figures(*run(images, poses, args.rate, stack), args.rate)
    except RuntimeError as error:
        print(f"bench_pipeline: {error}", file=sys.stderr)
        return 1
    finally:
        rospy.signal_shutdown("bench_pipeline done")
        stack.stop()
    stack.log.unlink()   # kept only when something failed
    report(result, load_before)
    if args.json:
        print(json.dumps(result))
    return 0
