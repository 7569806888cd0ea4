#!/usr/bin/env python3
"""mavros_bridge against a spoofer: with a 30 Hz setpoint stream running, packets of system 1/1
(SYSTEM_TIME, an armed vehicle's HEARTBEAT, LOCAL_POSITION_NED full of NaN) from another local
port at 100 Hz get no traffic back, produce no NaN pose and are counted; setpoints of 1e39, NaN
and 2 km away are refused and counted; set_mode and arming still work."""
import math
import socket
import threading
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from mavros_msgs.msg import State
from mavros_msgs.srv import CommandBool, SetMode
from pymavlink.dialects.v20 import common as mavlink

from rostest_helpers import wait_for


def setpoint(x, y, z):
    msg = PoseStamped()
    msg.header.stamp, msg.header.frame_id = rospy.Time.now(), "map"
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = x, y, z
    msg.pose.orientation.w = 1.0
    return msg


class Spoofer(threading.Thread):
    def __init__(self, port, target):
        super().__init__(daemon=True)
        self.socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.socket.bind(("127.0.0.1", port))
        self.socket.setblocking(False)
        self.target = target
        self.sent = self.received = 0
        self.stop = threading.Event()

    def run(self):
        mav, nan = mavlink.MAVLink(None, srcSystem=1, srcComponent=1), float("nan")
        armed = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | mavlink.MAV_MODE_FLAG_SAFETY_ARMED
        while not self.stop.is_set():
            for message in (mav.system_time_encode(0, 0),
                            mav.heartbeat_encode(mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_PX4, armed,
                                                 6 << 16, 4),
                            mav.local_position_ned_encode(0, nan, nan, nan, nan, nan, nan)):
                self.socket.sendto(message.pack(mav), self.target)
            self.sent += 1
            try:
                while self.socket.recv(65535):
                    self.received += 1
            except (BlockingIOError, ConnectionRefusedError):
                pass
            self.stop.wait(0.01)


class TestMavrosBridgeHostile(unittest.TestCase):
    def setUp(self):
        rospy.init_node("test_mavros_bridge_hostile")
        self.poses, self.states, self.diagnostics = [], [], None
        rospy.Subscriber("/mavros/local_position/pose", PoseStamped, self.poses.append)
        rospy.Subscriber("/mavros/state", State, self.states.append)
        rospy.Subscriber("/diagnostics", DiagnosticArray, lambda m: setattr(self, "diagnostics", m))
        self.publisher = rospy.Publisher("/mavros/setpoint_position/local", PoseStamped, queue_size=10)
        rospy.wait_for_service("/mavros/set_mode", 30.0)
        self.set_mode = rospy.ServiceProxy("/mavros/set_mode", SetMode)
        self.arming = rospy.ServiceProxy("/mavros/cmd/arming", CommandBool)

    def counts(self):
        return {kv.key: kv.value for kv in self.diagnostics.status[0].values}

    def test_spoofer_and_absurd_setpoints(self):
        wait_for(lambda: self.states and self.states[-1].connected and self.poses, 20.0, "the FCU")
        wait_for(lambda: self.publisher.get_num_connections() > 0, 5.0, "the bridge's setpoint subscription")
        streaming = threading.Event()

        def stream():  # 30 Hz, as an offboard controller
            rate = rospy.Rate(30)
            while not streaming.is_set() and not rospy.is_shutdown():
                self.publisher.publish(setpoint(0.0, 0.0, 2.0))
                rate.sleep()
        streamer = threading.Thread(target=stream, daemon=True)
        streamer.start()
        spoofer = Spoofer(rospy.get_param("~spoofer_port"), ("127.0.0.1", rospy.get_param("~gcs_port")))
        spoofer.start()
        try:
            for bad in ((1e39, 0.0, 2.0), (float("nan"), 0.0, 2.0), (2000.0, 0.0, 2.0)):
                self.publisher.publish(setpoint(*bad))
            rospy.sleep(2.0)
            self.assertTrue(self.set_mode(custom_mode="OFFBOARD").mode_sent)
            self.assertTrue(self.arming(value=True).success)
            wait_for(lambda: self.poses[-1].pose.position.z > 1.0, 10.0, "the climb")
            wait_for(lambda: self.diagnostics is not None and int(self.counts()["other_sender"]) > 100, 3.0,
                      "the count of the spoofer's datagrams")
            wait_for(lambda: self.counts()["rejected_setpoints"] == "3", 3.0, "the refused setpoints")
        finally:
            spoofer.stop.set()
            spoofer.join()
            streaming.set()
        counts = self.counts()
        self.assertGreater(spoofer.sent, 100)
        self.assertEqual(spoofer.received, 0)  # no setpoint, heartbeat or command went to the spoofer
        self.assertEqual(counts["peer"], "127.0.0.1:16161")
        self.assertEqual(counts["rejected_telemetry"], "0")  # its NaN poses were not even read
        for pose in self.poses:
            p = pose.pose.position
            self.assertTrue(all(map(math.isfinite, (p.x, p.y, p.z))))
        first_offboard = next(i for i, s in enumerate(self.states) if s.mode == "OFFBOARD")
        self.assertFalse(any(s.armed for s in self.states[:first_offboard]))  # the spoofer's armed state unseen


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "mavros_bridge_hostile", TestMavrosBridgeHostile)
