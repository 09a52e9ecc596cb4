#!/usr/bin/python3
"""rostest node: controller_node matches /joint_states by name.

controller_node alone runs exercise 2.3 (a constant reference and a law
without internal state, so the torque depends on q and q-dot only). The
test publishes one state in model order, the same state with the joints
shuffled and an extra joint, and the ordered one again, at other stamps:
the three commands are equal, bit for bit, named in model order, stamped
as the states. Then bad states (a missing joint, a short velocity field, a
NaN) get no command, and a good one after them still does.
"""
import math
import unittest

import rospy
import rostest
from sensor_msgs.msg import JointState

from tsc_rostest import JOINT_NAMES, Collector

Q = [0.05, -0.95, 1.1, 0.45, 0.1, 0.55]
V = [0.1, -0.2, 0.3, 0.0, 0.05, -0.1]


def state(stamp, names, q, v):
    m = JointState()
    m.header.stamp = rospy.Time(stamp)
    m.name = names
    m.position = q
    m.velocity = v
    return m


class JointOrderTest(unittest.TestCase):
    def test_joint_order(self):
        commands = Collector("/command", JointState)
        pub = rospy.Publisher("/joint_states", JointState, queue_size=100)
        deadline = rospy.Time.now() + rospy.Duration(20.0)
        while pub.get_num_connections() < 1 and rospy.Time.now() < deadline:
            rospy.sleep(0.05)
        self.assertGreaterEqual(pub.get_num_connections(), 1, "controller_node did not subscribe")
        rospy.sleep(0.5)

        def answer(msg, timeout=5.0):
            ns = msg.header.stamp.to_nsec()
            pub.publish(msg)
            got = commands.wait_until(lambda c: any(x.header.stamp.to_nsec() == ns for x in c), timeout)
            found = [x for x in got if x.header.stamp.to_nsec() == ns]
            return found[0] if found else None

        order = [4, 0, 5, 2, 1, 3]
        shuffled_names = [JOINT_NAMES[i] for i in order] + ["gripper_joint"]
        shuffled_q = [Q[i] for i in order] + [0.7]
        shuffled_v = [V[i] for i in order] + [-0.7]

        a = answer(state(0.5, JOINT_NAMES, Q, V))
        self.assertIsNotNone(a, "no /command for the ordered state")
        b = answer(state(0.6, shuffled_names, shuffled_q, shuffled_v))
        self.assertIsNotNone(b, "no /command for the shuffled state")
        c = answer(state(0.7, JOINT_NAMES, Q, V))
        self.assertIsNotNone(c)
        for cmd in (a, b, c):
            self.assertEqual(list(cmd.name), JOINT_NAMES, "commands name the joints in model order")
            self.assertEqual(list(cmd.position), Q, "position = the measured q, model order")
            self.assertEqual(list(cmd.velocity), V)
            self.assertEqual(len(cmd.effort), 6)
            self.assertTrue(all(math.isfinite(x) for x in cmd.effort))
        self.assertEqual(list(a.effort), list(b.effort), "shuffled joints give the same torques")
        self.assertEqual(list(a.effort), list(c.effort))
        self.assertGreater(max(abs(x) for x in a.effort), 1.0, "a real torque, not zeros")
        rospy.loginfo("joint_order_check: tau = %s for both orders", list(a.effort))

        bad_q = list(Q)
        bad_q[2] = float("nan")
        for stamp, msg in (
            (0.8, state(0.8, JOINT_NAMES[:5], Q[:5], V[:5])),
            (0.9, state(0.9, JOINT_NAMES, Q, V[:4])),
            (1.0, state(1.0, JOINT_NAMES, bad_q, V)),
        ):
            self.assertIsNone(answer(msg, timeout=1.0), "a command was sent for the bad state at %.1f s" % stamp)
        self.assertIsNotNone(answer(state(1.1, JOINT_NAMES, Q, V)), "controller_node stopped answering")


if __name__ == "__main__":
    rospy.init_node("joint_order_check")
    rostest.rosrun("task_space_control", "joint_order", JointOrderTest)
