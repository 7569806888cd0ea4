#!/usr/bin/env python3
"""safety_pipeline.launch on a stack started apart (real_stack.test), on the wall clock: no /clock
and /use_sim_time false; pose_tf publishes map -> base_link since the bridge does not (stock
MAVROS); the camera mount comes from the launch's static transforms; the map fills with people;
the commander, engaged through ~engage, descends and the vehicle touches down at least the safety
radius from everyone (ground truth of the simulated camera's world)."""
import math
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from mavros_msgs.msg import ExtendedState
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Clock
from tf2_msgs.msg import TFMessage

from rostest_helpers import wait_for
from safety_pipeline.msg import LandingCommanderDebug, People

SAFETY_DIST = 2.0   # m, safety_pipeline.launch's safety_dist
MISSION_TIME = 200  # s of wall time for take-off, survey, approach and descent


class TestRealStack(unittest.TestCase):
    def test_lands_safely_on_the_real_stack_launch(self):
        rospy.init_node("test_real_stack")
        seen = {"clock": 0, "occupied": 0, "states": [], "people": None, "pose": None, "landed": [],
                "tf_from": set()}
        rospy.Subscriber("/clock", Clock, lambda m: seen.__setitem__("clock", seen["clock"] + 1))
        rospy.Subscriber("/projected_map", OccupancyGrid, lambda m: seen.__setitem__(
            "occupied", max(seen["occupied"], int((np.asarray(m.data) == 100).sum()))))
        rospy.Subscriber("/landing_commander/debug", LandingCommanderDebug,
                         lambda m: seen["states"].append(m.state) if m.state not in seen["states"][-1:] else None)
        rospy.Subscriber("/sim/people", People, lambda m: seen.__setitem__("people", m))
        rospy.Subscriber("/mavros/local_position/pose", PoseStamped, lambda m: seen.__setitem__("pose", m))

        def on_tf(msg):
            if any((t.header.frame_id, t.child_frame_id) == ("map", "base_link") for t in msg.transforms):
                seen["tf_from"].add(msg._connection_header["callerid"])
        rospy.Subscriber("/tf", TFMessage, on_tf)

        def on_extended(msg):
            if msg.landed_state == ExtendedState.LANDED_STATE_ON_GROUND and seen["pose"] is not None \
                    and "DESCEND" in seen["states"] and not seen["landed"]:
                seen["landed"].append((seen["pose"], seen["people"]))
        rospy.Subscriber("/mavros/extended_state", ExtendedState, on_extended)

        wait_for(lambda: seen["landed"], MISSION_TIME, f"a touchdown after DESCEND (states {seen['states']})")
        self.assertFalse(rospy.get_param("/use_sim_time"))
        self.assertEqual(seen["clock"], 0, "nothing may publish /clock on the real stack")
        self.assertEqual(seen["tf_from"], {"/pose_tf"}, "map -> base_link must come from pose_tf alone")
        self.assertGreater(seen["occupied"], 0, "the map never held a person")
        self.assertIn("APPROACH", seen["states"])
        pose, people = seen["landed"][0]
        self.assertIsNotNone(people)
        p = pose.pose.position
        nearest = min(math.hypot(person.position.x - p.x, person.position.y - p.y)
                      for person in people.people)
        print(f"touchdown at ({p.x:.2f}, {p.y:.2f}), {nearest:.2f} m from the nearest person; states {seen['states']}")
        self.assertGreaterEqual(nearest, SAFETY_DIST)


if __name__ == "__main__":
    rostest.rosrun("safety_pipeline", "real_stack", TestRealStack)
