#!/usr/bin/python3
"""rostest node for sim_refuses_steps.test: a force that makes every step
non-finite does not end the simulation.

1. Waits for sim_node's states; sends /wrench 1e300 N along z.
2. Within 2 s: ~status counts refused steps and names what was not finite,
   /rosout has the warning, the states keep coming (about 1 kHz), every
   value in them finite, q unchanged while the steps are refused.
3. Sends /wrench 0: the refusals stop (the steps go on under the
   watchdog's hold), the states keep coming, sim_node is still up.
"""
import math
import unittest

import rosgraph
import rospy
import rostest
from geometry_msgs.msg import WrenchStamped
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import JointState

from tsc_rostest import Collector, Status

PKG = "task_space_control"
SIM = "/sim_node"


def wrench(fz):
    w = WrenchStamped()
    w.header.frame_id = "world"
    w.wrench.force.z = fz
    return w


class SimRefusesStepsTest(unittest.TestCase):
    def test_sim_goes_on(self):
        states = Collector("/joint_states", JointState)
        rosout = Collector("/rosout", Log)
        status = Status(SIM + "/status")
        pub = rospy.Publisher("/wrench", WrenchStamped, queue_size=10)
        states.wait_until(lambda m: len(m) > 500, 20.0)
        self.assertGreater(len(states.snapshot()), 500, "sim_node is not publishing")
        for _ in range(150):
            if pub.get_num_connections() > 0:
                break
            rospy.sleep(0.1)
        self.assertGreater(pub.get_num_connections(), 0, "sim_node did not subscribe to /wrench")
        rospy.sleep(0.3)
        pub.publish(wrench(1e300))
        e = status.wait(lambda e: e.get("refused_steps", 0) > 100, 5.0)
        self.assertIsNotNone(e, "no refused steps counted on ~status")
        self.assertIn("refused, the state kept", e["last_refused_step"])
        logged = rosout.wait_until(lambda m: any(x.name == SIM and "refused, the state kept" in x.msg for x in m), 5.0)
        self.assertTrue(any(x.name == SIM and "refused, the state kept" in x.msg for x in logged), "no warning on /rosout")
        n = len(states.snapshot())
        rospy.sleep(1.0)
        during = states.snapshot()[n:]
        self.assertGreater(len(during), 500, "sim_node stopped publishing while its steps were refused")
        for m in during:
            self.assertTrue(all(math.isfinite(x) for x in list(m.position) + list(m.velocity) + list(m.effort)))
        self.assertEqual(list(during[0].position), list(during[-1].position), "the state was not kept")

        pub.publish(wrench(0.0))
        # ~status comes at most every second: one taken 2.5 s after the
        # zero force, one 1.5 s later, and no refusal in between.
        rospy.sleep(2.5)
        later = status.last()
        n = len(states.snapshot())
        rospy.sleep(1.5)
        after = states.snapshot()[n:]
        self.assertGreater(len(after), 750)
        self.assertEqual(status.last()["refused_steps"], later["refused_steps"], "refusals go on with no force")
        self.assertTrue(rosgraph.Master("/sim_refuses_steps_check").lookupNode(SIM))
        rospy.loginfo("sim_refuses_steps_check: %d steps refused under 1e300 N, state kept; %s",
                      later["refused_steps"], later["last_refused_step"])


if __name__ == "__main__":
    rospy.init_node("sim_refuses_steps_check", anonymous=True)
    rostest.rosrun(PKG, "sim_refuses_steps", SimRefusesStepsTest)
