#!/usr/bin/env python3
"""The emulator and the bridge over a signed link: connected, commands answered, no message
refused for its signature; bad values of the bridge's hardening parameters stop it naming them."""
import subprocess
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from mavros_msgs.msg import State
from mavros_msgs.srv import SetMode

from rostest_helpers import wait_for


class TestMavrosBridgeSigned(unittest.TestCase):
    def test_signed_link(self):
        rospy.init_node("test_mavros_bridge_signed")
        state, diagnostics = [], []
        rospy.Subscriber("/mavros/state", State, state.append)
        rospy.Subscriber("/diagnostics", DiagnosticArray, diagnostics.append)
        wait_for(lambda: state and state[-1].connected, 20.0, "a signed connection")
        rospy.wait_for_service("/mavros/set_mode", 10.0)
        self.assertTrue(rospy.ServiceProxy("/mavros/set_mode", SetMode)(custom_mode="AUTO.LOITER").mode_sent)
        wait_for(lambda: state[-1].mode == "AUTO.LOITER", 3.0, "AUTO.LOITER")
        wait_for(lambda: diagnostics, 3.0, "diagnostics")
        values = {kv.key: kv.value for kv in diagnostics[-1].status[0].values}
        self.assertEqual(values["signing"], "on")
        self.assertEqual(values["bad_signature"], "0")
        self.assertGreater(int(values["received"]), 50)

    def test_bad_parameters_stop_the_bridge_naming_them(self):
        cases = (("_max_setpoint_distance:=-5.0",
                  "parameter ~max_setpoint_distance = -5.0 is out of range: must be a finite distance > 0 m"),
                 ("_signing_key:=7", "parameter ~signing_key must be of type str"))
        for i, (argument, expected) in enumerate(cases):  # a node name each: set parameters stay
            result = subprocess.run(["rosrun", "safety_pipeline", "mavros_bridge", f"__name:=bad_bridge_{i}",
                                     "_fcu_url:=udp://:16182@127.0.0.1:16183", argument],
                                    capture_output=True, text=True, timeout=30)
            output = result.stdout + result.stderr
            self.assertEqual(result.returncode, 2, output)
            self.assertIn(expected, output)


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "mavros_bridge_signed", TestMavrosBridgeSigned)
