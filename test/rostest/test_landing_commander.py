#!/usr/bin/env python3
"""Drives the real landing_commander from the MAVROS side: this test node publishes
/mavros/state, /mavros/extended_state and /mavros/local_position/pose of a small point-mass
vehicle that follows the setpoints in OFFBOARD and sinks in AUTO.LAND, serves /mavros/set_mode
(recording every call), and publishes the maps. Malformed grids, the setpoint stream and the
OFFBOARD warm-up, approach and retarget, hold on a stale map, AUTO.LAND on arrival, abort during
the descent, touchdown: each case disarms the vehicle (the commander back to IDLE) and flies on
from there to the phase it checks."""
import math
import threading
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PoseStamped, TransformStamped
from mavros_msgs.msg import ExtendedState, State
from mavros_msgs.srv import SetMode, SetModeResponse
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Log
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker, MarkerArray

from safety_pipeline import conversions
from safety_pipeline.conversions import GridMeta
from safety_pipeline.msg import LandingCommanderDebug, LandingTargets
from rostest_helpers import assert_nothing_within, run_node, wait_for

# The grids come in frame "grid", which this node places at (5, -3) in map by a static tf: the same
# cells as GridMeta(1.0, -20.0, -20.0, "map"), so positions in map are what the node must work with.
META = GridMeta(1.0, -25.0, -17.0, "grid")
META_IN_MAP = GridMeta(1.0, -20.0, -20.0, "map")
SPEED, SINK = 1.0, 2.0   # m/s in OFFBOARD, m/s in AUTO.LAND
RATE = 50.0


class FakeMavros:
    """The MAVROS side: vehicle state, pose and set_mode, stepped at RATE Hz."""

    def __init__(self):
        self.lock = threading.Lock()
        self.setpoints = []          # (receipt time, (x, y, z))
        self.mode_calls = []         # (time, custom_mode)
        self.reset()
        self.state_pub = rospy.Publisher("/mavros/state", State, queue_size=10)
        self.ext_pub = rospy.Publisher("/mavros/extended_state", ExtendedState, queue_size=10)
        self.pose_pub = rospy.Publisher("/mavros/local_position/pose", PoseStamped, queue_size=10)
        rospy.Subscriber("/mavros/setpoint_position/local", PoseStamped, self.on_setpoint)
        rospy.Service("/mavros/set_mode", SetMode, self.on_set_mode)
        self.timer = rospy.Timer(rospy.Duration(1.0 / RATE), self.step)

    def reset(self):
        """Disarmed at (0, 0, 10) in POSCTL, nothing recorded."""
        with self.lock:
            self.position = np.array([0.0, 0.0, 10.0])
            self.mode, self.armed, self.landed_state = "POSCTL", False, ExtendedState.LANDED_STATE_IN_AIR
            self.nan_pose = False        # publish a broken (NaN) pose instead of the true one
            self.setpoints.clear()
            self.mode_calls.clear()

    def setpoint_age(self):
        """s since the last setpoint came (inf before one)."""
        with self.lock:
            return rospy.get_time() - self.setpoints[-1][0] if self.setpoints else math.inf

    def on_setpoint(self, msg):
        p = msg.pose.position
        with self.lock:
            self.setpoints.append((rospy.get_time(), (p.x, p.y, p.z)))

    def on_set_mode(self, request):
        with self.lock:
            now = rospy.get_time()
            self.mode_calls.append((now, request.custom_mode))
            streaming = self.setpoints and now - self.setpoints[-1][0] < 0.5
            if request.custom_mode != "OFFBOARD" or streaming:   # PX4 refuses OFFBOARD without a stream
                self.mode = request.custom_mode
        return SetModeResponse(mode_sent=True)

    def step(self, _event):
        dt = 1.0 / RATE
        with self.lock:
            if self.mode == "OFFBOARD" and self.setpoints:
                delta = np.array(self.setpoints[-1][1]) - self.position
                dist = np.linalg.norm(delta)
                self.position += delta if dist <= SPEED * dt else delta / dist * SPEED * dt
            elif self.mode == "AUTO.LAND" and self.landed_state != ExtendedState.LANDED_STATE_ON_GROUND:
                self.position[2] = max(0.0, self.position[2] - SINK * dt)
                if self.position[2] == 0.0:
                    self.landed_state = ExtendedState.LANDED_STATE_ON_GROUND
            state = State(connected=True, armed=self.armed, mode=self.mode)
            extended = ExtendedState(landed_state=self.landed_state)
            pose = PoseStamped()
            pose.header.frame_id = "map"
            pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = (
                (math.nan,) * 3 if self.nan_pose else self.position)
            pose.pose.orientation.w = 1.0
        self.state_pub.publish(state)
        self.ext_pub.publish(extended)
        self.pose_pub.publish(pose)


class MapSource:
    """Publishes the current grid at 5 Hz while not paused."""

    def __init__(self):
        self.grid = np.zeros((40, 40), np.int8)
        self.lock = threading.Lock()
        self.paused = False
        self.stamp = None            # of the last map published
        self.pub = rospy.Publisher("/projected_map", OccupancyGrid, queue_size=5)
        transform = TransformStamped()
        transform.header.stamp = rospy.Time.now()
        transform.header.frame_id, transform.child_frame_id = "map", "grid"
        transform.transform.translation.x, transform.transform.translation.y = 5.0, -3.0
        transform.transform.rotation.w = 1.0
        self.tf = tf2_ros.StaticTransformBroadcaster()
        self.tf.sendTransform(transform)
        self.timer = rospy.Timer(rospy.Duration(0.2), self.publish)

    def publish(self, _event=None):
        with self.lock:
            if not self.paused:
                self.stamp = rospy.Time.now()
                self.pub.publish(conversions.array_to_grid(self.grid, META, stamp=self.stamp))

    def pause(self):
        """No map is published from the return on; returns the stamp of the last one."""
        with self.lock:
            self.paused = True
            return self.stamp

    def resume(self):
        with self.lock:
            self.paused = False

    def occupy(self, x, y, half=0):
        """Occupy the cells around map point (x, y)."""
        row, col = META_IN_MAP.world_to_cell(x, y)
        self.grid[max(0, row - half):row + half + 1, max(0, col - half):col + half + 1] = 100


def back_to_idle(fcu, maps, debug):
    """The commander in IDLE from wherever it is: the vehicle disarmed at (0, 0, 10), maps
    flowing, the setpoint stream stopped, nothing recorded. ``debug``: the ~debug messages."""
    fcu.reset()
    maps.resume()
    since = rospy.Time.now() + rospy.Duration(0.1)    # maps processed after the disarm was seen

    def state():
        return debug[-1].state if debug and debug[-1].header.stamp > since else None
    wait_for(lambda: state() in ("IDLE", "LANDED"), 10.0, "IDLE or LANDED once disarmed")
    if state() == "LANDED":                             # it waits for the next flight: arm once
        with fcu.lock:
            fcu.armed = True
        wait_for(lambda: debug[-1].state == "IDLE", 5.0, "IDLE once armed again")
        with fcu.lock:
            fcu.armed = False
    wait_for(lambda: fcu.setpoint_age() > 0.3, 5.0, "the setpoint stream stopped")
    fcu.reset()


class TestLandingCommander(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_landing_commander")
        cls.fcu = FakeMavros()
        cls.debug, cls.targets, cls.outputs, cls.markers, cls.logs = [], [], [], [], []
        rospy.Subscriber("/rosout", Log, lambda m: m.name == "/landing_commander" and cls.logs.append(m.msg))
        rospy.Subscriber("/landing_commander/markers", MarkerArray, cls.markers.append)
        rospy.Subscriber("/occupancy_output", OccupancyGrid, cls.outputs.append)
        rospy.Subscriber("/landing_commander/debug", LandingCommanderDebug, cls.debug.append)
        rospy.Subscriber("/Debug_Landing_Targets", LandingTargets, cls.targets.append)
        rospy.wait_for_service("/landing_commander/engage", timeout=30.0)
        cls.engage = rospy.ServiceProxy("/landing_commander/engage", Trigger)
        cls.maps = MapSource()

    @classmethod
    def tearDownClass(cls):
        for timer in (cls.fcu.timer, cls.maps.timer):   # no publish on topics rostest is closing
            timer.shutdown()
            timer.join()

    def setUp(self):
        self.maps.grid[:] = 0
        back_to_idle(self.fcu, self.maps, self.debug)

    def active(self):
        msg = self.targets[-1]
        return msg.targets[msg.active_index] if msg.active_index >= 0 else None

    def last_setpoint(self):
        with self.fcu.lock:
            return self.fcu.setpoints[-1][1] if self.fcu.setpoints else None

    def mode_calls(self, mode):
        with self.fcu.lock:
            return [t for t, m in self.fcu.mode_calls if m == mode]

    def map_processed(self):
        """Waits for the commander's update on a map published from now on."""
        now = rospy.Time.now()
        wait_for(lambda: self.debug and self.debug[-1].header.stamp > now, 5.0, "a map update")

    def armed_over_people(self):
        """Armed, the hold stream running, people right below the vehicle."""
        self.maps.occupy(0.0, 0.0, half=2)
        self.map_processed()
        with self.fcu.lock:
            self.fcu.armed = True                     # the pilot arms; the node never does
        wait_for(lambda: self.fcu.setpoints, 5.0, "the hold stream once armed")

    def approaching(self):
        """Engaged, in OFFBOARD, flying to an active target."""
        self.armed_over_people()
        response = self.engage()
        self.assertTrue(response.success, response.message)
        wait_for(lambda: self.mode_calls("OFFBOARD"), 5.0, "the OFFBOARD request")
        wait_for(lambda: self.active() is not None, 5.0, "an active target")

    def descending(self):
        """In AUTO.LAND over the target, below 8 m."""
        self.approaching()
        wait_for(lambda: self.mode_calls("AUTO.LAND"), 15.0, "AUTO.LAND on arrival")
        wait_for(lambda: self.fcu.position[2] < 8.0, 5.0, "the descent")

    def abort_descent(self):
        """Occupies the target of the descent: OFFBOARD again; returns the target given up."""
        target = self.active()
        offboard_before = len(self.mode_calls("OFFBOARD"))
        self.maps.occupy(target.x, target.y)
        wait_for(lambda: len(self.mode_calls("OFFBOARD")) > offboard_before, 2.0, "OFFBOARD after the abort")
        return target

    def test_malformed_grids_are_dropped_and_the_node_keeps_serving(self):
        last = self.maps.pause()
        wait_for(lambda: self.debug[-1].header.stamp >= last, 5.0, "the update on the last map before the pause")
        before = len(self.debug)
        bad = [conversions.array_to_grid(self.maps.grid, META, stamp=rospy.Time.now()) for _ in range(4)]
        bad[0].data = bad[0].data[:-3]
        bad[1].info.resolution = 0.0
        bad[2].info.origin.position.x = math.nan
        bad[3].header.frame_id = "nowhere"
        for msg in bad:
            self.maps.pub.publish(msg)
            rospy.sleep(0.15)     # paced: the node's map queue is short
        self.assertEqual(len(self.debug), before, "a malformed grid was processed")
        self.maps.resume()
        wait_for(lambda: len(self.debug) > before, 5.0, "a map update after the malformed grids")
        self.assertTrue(all(d.header.stamp > bad[-1].header.stamp for d in self.debug[before:]),
                        "a malformed grid was processed")
        self.assertEqual(self.debug[-1].state, "IDLE")
        wait_for(lambda: self.outputs, 2.0, "an /occupancy_output")
        output = self.outputs[-1]
        wait_for(lambda: any(t.header.stamp == output.header.stamp for t in self.targets), 2.0, "the output's targets")
        targets = next(t for t in self.targets if t.header.stamp == output.header.stamp)
        # empty grid: every cell safety_dist + selection_margin = 2.5 m (3 cells) from the border
        out = np.array(output.data).reshape(40, 40)
        if targets.active_index >= 0:   # the target of an earlier flight: kept in IDLE, its cell marked active
            active = targets.targets[targets.active_index]
            cell = META_IN_MAP.world_to_cell(active.x, active.y)
            self.assertEqual(out[cell], -150 + 256)
            out[cell] = -120
        self.assertTrue((out[3:-3, 3:-3] == -120).all())
        self.assertEqual(np.count_nonzero(out), 34 * 34)
        self.assertFalse(self.fcu.setpoints, "setpoints streamed while the vehicle was disarmed")

    def test_setpoint_stream_and_offboard_after_one_second(self):
        self.armed_over_people()
        stream_start = self.fcu.setpoints[0][0]
        self.fcu.nan_pose = True                      # broken poses are dropped: the stream goes on
        nan_start = rospy.get_time()
        wait_for(lambda: self.fcu.setpoints[-1][0] > nan_start + 0.5, 2.0, "setpoints 0.5 s into the NaN poses")
        self.fcu.nan_pose = False
        with self.fcu.lock:
            held = [sp for t, sp in self.fcu.setpoints if nan_start + 0.05 < t <= nan_start + 0.5]
        self.assertGreaterEqual(len(held), 8, "the stream stopped on NaN poses")
        self.assertTrue(np.isfinite(held).all(), "a setpoint computed from a NaN pose")
        response = self.engage()
        self.assertTrue(response.success, response.message)
        wait_for(lambda: self.mode_calls("OFFBOARD"), 5.0, "the OFFBOARD request")
        # >= 1 s from the node's first setpoint; the exact bound is unit-tested with a fake clock
        self.assertGreaterEqual(self.mode_calls("OFFBOARD")[0] - stream_start, 0.95)
        offboard = rospy.get_time()
        wait_for(lambda: self.fcu.setpoints[-1][0] >= offboard + 1.0, 3.0, "a second of setpoints in OFFBOARD")
        with self.fcu.lock:
            times = [t for t, _ in self.fcu.setpoints]
        window = [t for t in times if times[-1] - 1.0 <= t <= times[-1]]
        self.assertGreaterEqual(len(window), 20, f"only {len(window)} setpoints in the last second")
        self.assertLess(max(np.diff(times[-30:])), 0.25)   # far from PX4's 0.5 s offboard-loss timeout

    def test_approach_at_altitude_and_retarget_when_the_target_turns_occupied(self):
        self.approaching()
        target = self.active()
        self.assertGreater(target.clearance, 2.0)
        self.assertGreater(math.hypot(target.x, target.y), 2.0 + 2.0)   # outside the people's inflation
        wait_for(lambda: self.last_setpoint()[:2] == (target.x, target.y), 2.0, "setpoints at the target")
        self.assertAlmostEqual(self.last_setpoint()[2], 10.0)
        self.map_processed()
        markers = {m.ns: m for m in self.markers[-1].markers}
        self.assertEqual(markers["active_target"].action, Marker.ADD)
        self.assertEqual((markers["active_target"].pose.position.x, markers["active_target"].pose.position.y),
                         (target.x, target.y))
        radii = [math.hypot(p.x - target.x, p.y - target.y) for p in markers["safety_circle"].points]
        self.assertTrue(np.allclose(radii, 2.0))
        self.assertEqual(len(markers["targets"].points), len(self.targets[-1].targets))
        self.assertEqual(len(markers["candidates"].points), self.debug[-1].candidates)   # < 5000: all drawn
        self.assertIn((target.x, target.y), {(p.x, p.y) for p in markers["candidates"].points})
        self.maps.occupy(target.x, target.y)
        wait_for(lambda: self.last_setpoint()[:2] != (target.x, target.y), 1.5, "the retarget")
        new = self.last_setpoint()
        self.assertGreater(math.hypot(new[0] - target.x, new[1] - target.y), 2.0)
        self.assertFalse(self.mode_calls("AUTO.LAND"))

    def test_hold_on_a_stale_map_never_descends(self):
        self.approaching()
        self.maps.pause()
        count = len(self.logs)
        wait_for(lambda: any("state HOLD (map stale)" in m for m in self.logs[count:]), 3.0,
                 "HOLD on the stale map (map_timeout is 1 s in this test)")
        held_at = rospy.get_time()
        wait_for(lambda: self.fcu.setpoints[-1][0] > held_at + 0.1, 2.0, "setpoints of the hold")
        held = self.last_setpoint()
        assert_nothing_within(1.5, lambda: self.last_setpoint() != held, "a setpoint other than the hold's")
        self.assertEqual(self.last_setpoint(), held)
        self.assertFalse(self.mode_calls("AUTO.LAND"), "descent begun on a stale map")

    def test_auto_land_on_arrival(self):
        self.approaching()
        wait_for(lambda: self.mode_calls("AUTO.LAND"), 15.0, "AUTO.LAND on arrival")
        target = self.active()
        with self.fcu.lock:
            position = self.fcu.position.copy()
        self.assertLessEqual(math.hypot(position[0] - target.x, position[1] - target.y), 1.0)

    def test_abort_during_descent_climbs_back_and_retargets(self):
        self.descending()
        target = self.abort_descent()
        self.assertAlmostEqual(self.last_setpoint()[2], 10.0)
        wait_for(lambda: self.active() is not None and (self.active().x, self.active().y) != (target.x, target.y),
                 10.0, "a new target after the abort")

    def test_lands_on_the_new_target_after_an_abort(self):
        self.descending()
        self.abort_descent()
        wait_for(lambda: self.debug[-1].state == "LANDED", 35.0, "LANDED")
        self.assertEqual(self.fcu.landed_state, ExtendedState.LANDED_STATE_ON_GROUND)
        self.assertGreaterEqual(len(self.mode_calls("AUTO.LAND")), 2)

    def test_bad_parameter_stops_the_node_naming_it(self):
        status, output = run_node("landing_commander", "bad_commander", "_setpoint_rate:=5.0")
        self.assertEqual(status, 2, output)
        self.assertIn("parameter ~setpoint_rate = 5.0 is out of range", output)


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "landing_commander", TestLandingCommander)
