"""sim_world: the embedded simulator's world, its stereo camera and the sim clock.

Loads a scenario (YAML or Gazebo SDF world, ``~world``), steps its social-force crowd in fixed
sim-time steps and publishes ``/clock``: sim time advances ``1 / physics_rate`` per step, paced at
``~real_time_factor`` of wall time and never faster than the work of a step allows, so results do
not depend on how loaded the machine is. Renders the stereo pair of the downward camera on the
vehicle pose (``mavros/local_position/pose``, the default pose before the first one), publishes
both images with their camera_info, the static camera frames, the ground-truth people and
their markers.

With ``~clock: wall`` it plays a camera driver beside a real clock instead: no ``/clock``, every
stamp is the wall time of ROS (``/use_sim_time`` false), as a real camera's are.
``~publish_camera_tf: false`` leaves the camera mount to another node (a URDF, or
safety_pipeline.launch), and ``~camera_convention: body`` stamps the images in the camera's body
frame (x forward, z up: a Gazebo camera link), not its optical frame.
"""
import math
import threading
import time

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, TransformStamped
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

from safety_pipeline import conversions
from safety_pipeline.core.geometry import transform
from safety_pipeline.msg import People, Person
from safety_pipeline.nodes.params import Alias, Depends, Param, ParameterError, read_params
from safety_pipeline.sim.camera import BASE_TO_CAMERA, CAMERA_TO_OPTICAL, StereoCamera, vehicle_pose
from safety_pipeline.sim.scenario import ScenarioError, load_scenario
from safety_pipeline.sim.world import World

PERSON_HEIGHT = 1.7  # m, of the markers
CLOCKS = ("sim", "wall")
CONVENTIONS = ("optical", "body")


def _numbers(count):
    return lambda v: len(v) == count and all(
        isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v)


_CAMERA = StereoCamera()
_SCENARIO = "the scenario's camera section, else "
_FRAME = dict(valid=lambda v: v != "", expectation="a frame name")
PARAMS = (
    Param("world", "", str, "scenario YAML or Gazebo SDF world (`.world` / `.sdf`)", lambda v: v != "",
          "the path of a scenario YAML or a Gazebo SDF world"),
    Param("physics_rate", 20.0, float, "social-force steps and `/clock` ticks per sim second",
          lambda v: 20.0 <= v <= 1000.0, "in [20, 1000] Hz"),
    Param("width", _CAMERA.width, int, "image width, px", lambda v: v >= 16, ">= 16", in_config=False,
          default_note=_SCENARIO + str(_CAMERA.width)),
    Param("height", _CAMERA.height, int, "image height, px", lambda v: v >= 16, ">= 16", in_config=False,
          default_note=_SCENARIO + str(_CAMERA.height)),
    Param("hfov", _CAMERA.hfov, float, "rad, horizontal field of view", lambda v: 0.1 <= v <= 2.8,
          "in [0.1, 2.8] rad", in_config=False, default_note=_SCENARIO + str(_CAMERA.hfov)),
    Param("baseline", _CAMERA.baseline, float, "m between the cameras", lambda v: 0.0 < v <= 2.0, "in (0, 2] m",
          in_config=False, default_note=_SCENARIO + str(_CAMERA.baseline)),
    Param("camera_rate", 20.0, float, "stereo pairs per sim second",
          Depends(lambda v, p: 0.0 < v <= p.physics_rate), "in (0, physics_rate]", in_config=False,
          default_note=_SCENARIO + "20.0"),
    Param("mount_xyz", [0.01, 0.025, -0.035], list, "m, the camera's position on `base_link`", _numbers(3),
          "[x, y, z] (3 finite numbers, m)", in_config=False, default_note=_SCENARIO + "[0.01, 0.025, -0.035]"),
    Param("real_time_factor", 1.0, float, "sim seconds per wall second (at most; lower when the machine cannot "
          "keep up)", lambda v: 0.0 < v <= 100.0, "in (0, 100]"),
    Param("people_rate", 10.0, float, "ground-truth people and markers per sim second",
          Depends(lambda v, p: 0.0 < v <= p.physics_rate), "in (0, physics_rate]"),
    Param("default_pose", [0.0, 0.0, 10.0, 0.0], list, "x, y, z, yaw of `base_link` in `map` until the first "
          "vehicle pose", _numbers(4), "[x, y, z, yaw] (4 finite numbers)"),
    Param("frame_id", "map", str, "the world frame (MAVROS's local ENU frame)", aliases=(Alias("map_frame"),),
          **_FRAME),
    Param("base_frame", "base_link", str, "the vehicle frame", **_FRAME),
    Param("camera_frame", "stereo_cam", str, "the camera body frame (x forward, z up)", **_FRAME),
    Param("optical_frame", "stereo_cam_optical", str, "the left camera's optical frame", **_FRAME),
    Param("clock", "sim", str, "`sim`: publish `/clock` and stamp everything with sim time; `wall`: a camera "
          "driver beside a real clock (needs `/use_sim_time` false): no `/clock`, every stamp is ROS's wall time "
          "(`real_stack.test`)", lambda v: v in CLOCKS, "one of " + ", ".join(CLOCKS)),
    Param("publish_camera_tf", True, bool, "false leaves the camera mount to another node (a URDF, "
          "`safety_pipeline.launch`)"),
    Param("camera_convention", "optical", str, "the images' frame: `optical` (`optical_frame`) or `body` "
          "(`camera_frame`, as a Gazebo camera link)", lambda v: v in CONVENTIONS, "one of " + ", ".join(CONVENTIONS)),
)


def camera_info(camera, right, header):
    """The CameraInfo of the left or right image of a rectified :class:`StereoCamera` (no distortion)."""
    info = CameraInfo(header=header, width=camera.width, height=camera.height, distortion_model="plumb_bob")
    info.D = [0.0] * 5
    info.K = camera.K.flatten().tolist()
    info.R = np.eye(3).flatten().tolist()
    info.P = camera.P(right).flatten().tolist()
    return info


class SimWorld:
    def __init__(self):
        path = read_params(PARAMS[:1]).world
        try:
            scenario = load_scenario(path)
        except ScenarioError as error:
            raise ParameterError(f"parameter ~world: {error}") from None
        for warning in scenario.warnings:
            rospy.logwarn("sim_world: %s", warning)
        try:
            p = read_params(PARAMS[1:], defaults=scenario.camera)
        except ParameterError as error:
            if error.name in scenario.camera and not rospy.has_param("~" + error.name):
                raise ParameterError(f"{error} (camera.{error.name} of the scenario)") from None
            raise
        physics_rate = p.physics_rate
        camera = StereoCamera(p.width, p.height, p.hfov, p.baseline)
        self.camera_rate = p.camera_rate
        self.mount_xyz = tuple(p.mount_xyz)
        self.real_time_factor = p.real_time_factor
        people_rate = p.people_rate
        x, y, z, yaw = p.default_pose
        self.frames = {"map": p.frame_id, "base": p.base_frame, "camera": p.camera_frame, "optical": p.optical_frame}
        self.sim_clock = p.clock == "sim"
        if not self.sim_clock and rospy.get_param("/use_sim_time", False):
            raise ParameterError("parameter ~clock = 'wall' needs /use_sim_time false (nothing publishes /clock)")
        publish_camera_tf = p.publish_camera_tf
        convention = p.camera_convention
        self.image_frame = self.frames["optical" if convention == "optical" else "camera"]
        self.world = World(scenario, camera, self.mount_xyz, 1.0 / physics_rate)
        self.camera = camera
        self.T_map_base = vehicle_pose(x, y, z, yaw)
        self.pose_stamp = None  # stamp of the pose T_map_base came from; None: the default pose
        self.periods = {"camera": 1.0 / self.camera_rate, "people": 1.0 / people_rate}
        self.due = {"camera": 0.0, "people": 0.0}
        self.bad_poses = 0
        self.lock = threading.Lock()
        self.redirects = []  # (name, goal, speed) from sim/walker_goal, applied by the loop between steps

        if self.sim_clock:
            self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        self.image_pubs = [rospy.Publisher(f"stereo/{side}/image_raw", Image, queue_size=2)
                           for side in ("left", "right")]
        self.info_pubs = [rospy.Publisher(f"stereo/{side}/camera_info", CameraInfo, queue_size=2)
                          for side in ("left", "right")]
        self.people_pub = rospy.Publisher("sim/people", People, queue_size=10)
        self.marker_pub = rospy.Publisher("sim/people_markers", MarkerArray, queue_size=2)
        if publish_camera_tf:
            self.static_tf = tf2_ros.StaticTransformBroadcaster()
            self.static_tf.sendTransform(self._static_transforms())
        self.pose_sub = rospy.Subscriber("mavros/local_position/pose", PoseStamped, self.on_pose, queue_size=1)
        self.goal_sub = rospy.Subscriber("sim/walker_goal", Person, self.on_walker_goal, queue_size=10)
        rospy.loginfo("sim_world: %s, %d people (%d walking), %dx%d camera at %.0f Hz, real time factor %.2f",
                      path, len(scenario.people), sum(p.walking for p in scenario.people), camera.width,
                      camera.height, self.camera_rate, self.real_time_factor)
        self.thread = threading.Thread(target=self.run, name="sim_world", daemon=True)
        self.thread.start()

    def _static_transforms(self):
        transforms = []
        for parent, child, xyz, quaternion in (("base", "camera", self.mount_xyz, BASE_TO_CAMERA),
                                                ("camera", "optical", (0.0, 0.0, 0.0), CAMERA_TO_OPTICAL)):
            msg = TransformStamped()
            msg.header.frame_id, msg.child_frame_id = self.frames[parent], self.frames[child]
            msg.transform.translation.x, msg.transform.translation.y, msg.transform.translation.z = xyz
            q = msg.transform.rotation
            q.x, q.y, q.z, q.w = quaternion
            transforms.append(msg)
        return transforms

    def on_pose(self, msg):
        p, q = msg.pose.position, msg.pose.orientation
        values = [p.x, p.y, p.z, q.x, q.y, q.z, q.w]
        problem = None
        if msg.header.frame_id not in (self.frames["map"], "/" + self.frames["map"]):
            problem = f"frame '{msg.header.frame_id}' is not '{self.frames['map']}'"
        elif not all(math.isfinite(v) for v in values):
            problem = "position or orientation is not finite"
        elif abs(math.sqrt(sum(v * v for v in values[3:])) - 1.0) > 0.1:
            problem = "orientation is not a unit quaternion"
        if problem:
            self.bad_poses += 1
            rospy.logerr_throttle(5.0, f"sim_world: ignored vehicle pose on {self.pose_sub.resolved_name}: "
                                       f"{problem} ({self.bad_poses} ignored so far)")
            return
        stamp = msg.header.stamp if not msg.header.stamp.is_zero() else None
        with self.lock:
            if stamp is not None and stamp == self.pose_stamp:
                # tf2 keeps the first transform of a stamp (a coarse sim clock gives two poses one):
                # images rendered from the second would disagree with tf at their stamp
                return
            self.T_map_base = transform(values[:3], values[3:])
            self.pose_stamp = stamp

    def on_walker_goal(self, msg):
        """A walker (by name) sent to a new goal, e.g. an intruder walking onto a landing target; the
        magnitude of ``velocity``, when not zero, is its new walking speed."""
        goal = (msg.position.x, msg.position.y)
        speed = math.hypot(msg.velocity.x, msg.velocity.y)
        if not all(math.isfinite(v) for v in goal + (speed,)):
            rospy.logerr(f"sim_world: ignored walker goal for {msg.name!r}: position or velocity is not finite")
            return
        with self.lock:
            self.redirects.append((msg.name, goal, speed or None))

    def _apply_redirects(self):
        with self.lock:
            redirects, self.redirects = self.redirects, []
        for name, goal, speed in redirects:
            try:
                self.world.crowd.redirect(name, goal, speed)
                rospy.loginfo(f"sim_world: walker {name!r} heads for ({goal[0]:.2f}, {goal[1]:.2f})"
                              + (f" at {speed:.2f} m/s" if speed else ""))
            except (KeyError, ValueError) as error:
                rospy.logerr(f"sim_world: ignored walker goal: {error.args[0]}")

    def run(self):
        """Step, publish the clock, people and images when due, sleep to the real time factor."""
        try:
            self._loop()
        except Exception as error:  # a crash of the loop must not leave a node without a clock
            if rospy.is_shutdown():
                return  # a publish raced the shutdown (topic closed)
            rospy.logfatal(f"sim_world: simulation loop failed: {error!r}")
            rospy.signal_shutdown("simulation loop failed")
            raise

    def _loop(self):
        world = self.world
        wall = time.monotonic()
        while not rospy.is_shutdown():
            self._apply_redirects()
            world.step()
            if self.sim_clock:
                stamp = rospy.Time.from_sec(world.time)
                self.clock_pub.publish(Clock(clock=stamp))
            else:
                stamp = rospy.Time.now()
            if self._due("people", world.time):
                self.publish_people(stamp)
            if self._due("camera", world.time):
                self.publish_images(stamp)
            wall += world.step_size / self.real_time_factor
            delay = wall - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            elif delay < -world.step_size / self.real_time_factor:
                wall = time.monotonic()  # more than a step behind: sim time runs slower, it never skips

    def _due(self, what, now):
        if now + 1e-9 < self.due[what]:
            return False
        self.due[what] += self.periods[what]
        return True

    def publish_images(self, stamp):
        with self.lock:
            T_map_base, pose_stamp = self.T_map_base, self.pose_stamp
        # Stamped at the pose they are rendered from, so tf at the image stamp is the rendered pose
        # even while the attitude changes fast (a braking tilt moved people metres otherwise).
        header = Header(stamp=stamp if pose_stamp is None else pose_stamp, frame_id=self.image_frame)
        images = self.world.render(T_map_base)
        for right, image, image_pub, info_pub in zip((False, True), images, self.image_pubs, self.info_pubs):
            image_pub.publish(conversions.array_to_image(image, "bgr8", header))
            info_pub.publish(camera_info(self.camera, right, header))

    def publish_people(self, stamp):
        header = Header(stamp=stamp, frame_id=self.frames["map"])
        msg = People(header=header)
        markers = MarkerArray()
        for person in self.world.people():
            item = Person(id=person.id, name=person.name, radius=person.radius)
            item.position.x, item.position.y = person.position
            item.velocity.x, item.velocity.y = person.velocity
            msg.people.append(item)
            marker = Marker(header=header, ns="people", id=person.id, type=Marker.CYLINDER, action=Marker.ADD)
            marker.pose.position.x, marker.pose.position.y = person.position
            marker.pose.position.z = PERSON_HEIGHT / 2.0
            marker.pose.orientation.w = 1.0
            marker.scale.x = marker.scale.y = 2.0 * person.radius
            marker.scale.z = PERSON_HEIGHT
            marker.color = ColorRGBA(1.0, 0.5, 0.0, 0.8) if person.walking else ColorRGBA(0.9, 0.1, 0.1, 0.8)
            markers.markers.append(marker)
        self.people_pub.publish(msg)
        self.marker_pub.publish(markers)
