#!/usr/bin/env python3
"""Drives the emulator through the bridge with /mavros/* only: OFFBOARD refused without a
setpoint stream, take-off, a flight to a setpoint (pose and tf agree), AUTO.LAND to touchdown and
auto-disarm; the bridge's diagnostics (noise from another port counted); bad parameters stop the nodes naming them."""
import math
import socket
import subprocess
import threading
import unittest

import rospy
import rostest
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from mavros_msgs.msg import ExtendedState, State
from mavros_msgs.srv import CommandBool, SetMode


class Streamer:
    """Publishes a setpoint at 20 Hz from a thread, as an offboard controller does."""

    def __init__(self):
        self.publisher = rospy.Publisher("/mavros/setpoint_position/local", PoseStamped, queue_size=10)
        self.target = None
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        rate = rospy.Rate(20)
        while not rospy.is_shutdown():
            if self.target is not None:
                msg = PoseStamped()
                msg.header.stamp, msg.header.frame_id = rospy.Time.now(), "map"
                msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = self.target
                msg.pose.orientation.w = 1.0  # facing east (ENU yaw 0)
                self.publisher.publish(msg)
            rate.sleep()


class TestSimVehicle(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_sim_vehicle")
        cls.state = cls.landed = cls.pose = cls.diagnostics = None
        rospy.Subscriber("/mavros/state", State, lambda m: setattr(cls, "state", m))
        rospy.Subscriber("/mavros/extended_state", ExtendedState, lambda m: setattr(cls, "landed", m.landed_state))
        rospy.Subscriber("/mavros/local_position/pose", PoseStamped, lambda m: setattr(cls, "pose", m))
        rospy.Subscriber("/diagnostics", DiagnosticArray, lambda m: setattr(cls, "diagnostics", m))
        rospy.wait_for_service("/mavros/set_mode", 30.0)
        rospy.wait_for_service("/mavros/cmd/arming", 30.0)
        cls.set_mode = rospy.ServiceProxy("/mavros/set_mode", SetMode)
        cls.arming = rospy.ServiceProxy("/mavros/cmd/arming", CommandBool)
        cls.tf = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf)

    def wait(self, condition, timeout, what):
        deadline = rospy.get_time() + timeout
        while not condition():
            if rospy.get_time() > deadline:
                self.fail(f"timed out after {timeout} s waiting for {what}; state {self.state}, pose {self.position()}")
            rospy.sleep(0.05)

    def yaw(self):
        q = self.pose.pose.orientation
        return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y ** 2 + q.z ** 2))

    def position(self):
        return None if self.pose is None else (self.pose.pose.position.x, self.pose.pose.position.y,
                                               self.pose.pose.position.z)

    def test_take_off_fly_to_a_setpoint_and_land(self):
        self.wait(lambda: self.state is not None and self.state.connected and self.pose is not None, 20.0,
                  "the bridge to connect")
        self.assertEqual(self.state.mode, "POSCTL")
        self.assertFalse(self.set_mode(custom_mode="OFFBOARD").mode_sent)  # no stream yet

        streamer = Streamer()
        streamer.target = (0.0, 0.0, 3.0)
        rospy.sleep(1.5)
        self.assertTrue(self.set_mode(custom_mode="OFFBOARD").mode_sent)
        self.assertTrue(self.arming(value=True).success)
        self.wait(lambda: self.state.armed and self.state.mode == "OFFBOARD", 5.0, "armed in OFFBOARD")
        self.wait(lambda: abs(self.position()[2] - 3.0) < 0.2, 15.0, "take-off to 3 m")
        self.assertEqual(self.landed, ExtendedState.LANDED_STATE_IN_AIR)

        streamer.target = (5.0, -3.0, 3.0)
        self.wait(lambda: math.dist(self.position(), (5.0, -3.0, 3.0)) < 0.2, 20.0, "the setpoint")
        self.assertEqual(self.pose.header.frame_id, "map")
        self.wait(lambda: abs(self.yaw()) < 0.05, 3.0, "the heading of the setpoint (ENU yaw 0)")
        self.assertAlmostEqual(self.yaw(), 0.0, delta=0.05)
        transform = self.tf.lookup_transform("map", "base_link", rospy.Time(0), rospy.Duration(2.0))
        self.assertAlmostEqual(transform.transform.translation.x, 5.0, delta=0.3)
        self.assertAlmostEqual(transform.transform.translation.y, -3.0, delta=0.3)

        self.assertTrue(self.set_mode(custom_mode="AUTO.LAND").mode_sent)
        streamer.target = None
        self.wait(lambda: self.state.mode == "AUTO.LAND", 3.0, "AUTO.LAND")
        self.wait(lambda: self.landed == ExtendedState.LANDED_STATE_LANDING, 3.0, "landed_state LANDING")
        self.assertFalse(self.arming(value=False).success)  # disarming in the air is refused
        self.wait(lambda: self.landed == ExtendedState.LANDED_STATE_ON_GROUND, 15.0, "touchdown")
        self.wait(lambda: not self.state.armed, 5.0, "auto-disarm")
        x, y, z = self.position()
        self.assertLess(math.hypot(x - 5.0, y + 3.0), 0.3)
        self.assertAlmostEqual(z, 0.0, delta=0.02)

        self.wait(lambda: self.diagnostics is not None, 3.0, "diagnostics")
        values = {kv.key: kv.value for kv in self.diagnostics.status[0].values}
        self.assertGreater(int(values["received"]), 100)
        self.assertEqual(values["garbage"], "0")
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sender:  # noise from another port
            for _ in range(3):
                sender.sendto(b"\x00not mavlink at all\x00" * 4, ("127.0.0.1", rospy.get_param("~gcs_port")))
        self.wait(lambda: int({kv.key: kv.value for kv in self.diagnostics.status[0].values}["other_sender"]) >= 3,
                  3.0, "the count of datagrams from other addresses")
        self.assertTrue(self.state.connected)

    def test_unusable_fcu_url_stops_the_bridge_naming_it(self):
        result = subprocess.run(["rosrun", "safety_pipeline", "mavros_bridge", "__name:=bad_bridge",
                                 "_fcu_url:=tcp://127.0.0.1:5760"], capture_output=True, text=True, timeout=30)
        output = result.stdout + result.stderr
        self.assertEqual(result.returncode, 2, output)
        self.assertIn("parameter ~fcu_url = 'tcp://127.0.0.1:5760' is unusable", output)
        self.assertIn("scheme 'tcp' is not supported", output)

    def test_bad_emulator_parameters_stop_it_naming_them(self):
        for argument, expected in (("_link_url:=udp://:1", "parameter ~link_url = 'udp://:1' is unusable"),
                                   ("_land_speed:=-0.7", "parameter ~land_speed = -0.7 is out of range")):
            result = subprocess.run(["rosrun", "safety_pipeline", "vehicle_emulator", "__name:=bad_vehicle", argument],
                                    capture_output=True, text=True, timeout=30)
            output = result.stdout + result.stderr
            self.assertEqual(result.returncode, 2, output)
            self.assertIn(expected, output)


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "sim_vehicle", TestSimVehicle)
