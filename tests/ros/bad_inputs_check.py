#!/usr/bin/python3
"""rostest node for bad_inputs.test: every class of bad input, one at a
time, to sim_node (realtime) and controller_node (2.1), both with the torque
limits on by default (the URDF efforts).

Classes (each: the refusal, or the count, seen in the node's ~status under
its class, and a warning or error on /rosout from that node naming it):

 joint states to the controller (/joint_states, beside sim_node's)
   1 NaN position               non_finite
   2 Inf velocity               non_finite
   3 beyond the sanity bound    beyond_sanity_bound (q = 1e15)
   4 beyond the URDF velocity   accepted, counted in joint_limits (5 rad/s
     limit                      on wrist_1 against 3.2)
   5 short field                short_field
   6 missing joint              missing_joint
   7 duplicate joint            duplicate_joint
   8 unknown joint              unknown_joint
   9 empty message              empty_message
 wrenches to the simulator (/wrench)
  10 absurd, 1e300 N            wrench_too_large (the issue's repro)
  11 above ~max_wrench (600 N)  wrench_too_large
  12 not finite                 wrench_not_finite
 commands to the simulator (/command)
  13 NaN effort                 non_finite
  14 absurd effort (1e9 N·m)    accepted, saturated by the actuators
                                (actuators.saturated_steps); sent in
                                bursts, the controller's commands beside
 parameters of the controller (rosparam set)
  15 kx = "nan"                 refused, named
  16 kx = NaN (an XML-RPC double)
  17 dx = -5 (negative gain)
  18 kq = 1,2,3 (wrong length)
  19 an unknown name
 After each parameter the configuration in force is still the preset's.

At the end: both nodes are up and sim_node still steps; no /command from
controller_node held a non-finite value or a torque beyond the UR5's URDF
efforts.
"""
import math
import time
import unittest

import rosgraph
import rospy
import rostest
from geometry_msgs.msg import WrenchStamped
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import JointState

from tsc_rostest import JOINT_NAMES, Collector, Status, command_problems

PKG = "task_space_control"
CTL = "/controller_node"
SIM = "/sim_node"
Q = [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]


def count(event, *path):
    """A counter in a status event (0 when absent)."""
    x = event
    for k in path:
        if not isinstance(x, dict) or k not in x:
            return 0
        x = x[k]
    return x


class BadInputsTest(unittest.TestCase):
    def setUp(self):
        self.states = Collector("/joint_states", JointState)
        self.commands = Collector("/command", JointState)
        self.rosout = Collector("/rosout", Log)
        self.ctl = Status(CTL + "/status")
        self.sim = Status(SIM + "/status")
        self.js = rospy.Publisher("/joint_states", JointState, queue_size=10)
        self.wrench = rospy.Publisher("/wrench", WrenchStamped, queue_size=10)
        self.cmd = rospy.Publisher("/command", JointState, queue_size=10)

    def logged(self, node, levels, *words, timeout=5.0):
        def found(msgs):
            return any(m.name == node and m.level in levels and all(w in m.msg for w in words) for m in msgs)
        msgs = self.rosout.wait_until(found, timeout)
        self.assertTrue(found(msgs), "no %s log from %s naming %s" % (levels, node, words))

    def wait_count(self, status, path, above, timeout=6.0):
        e = status.wait(lambda e: count(e, *path) > above, timeout)
        self.assertIsNotNone(e, "%s did not count %s past %s" % (status.sub.name, "/".join(path), above))
        return e

    def stamp(self):
        return self.states.snapshot()[-1].header.stamp

    def joint_state(self, names=JOINT_NAMES, q=Q, v=None):
        m = JointState()
        m.header.stamp = self.stamp()
        m.name = list(names)
        m.position = list(q)
        m.velocity = [0.0] * len(q) if v is None else list(v)
        return m

    def test_every_class(self):
        ctl_msgs = lambda c: [m for m in c if m._connection_header.get("callerid") == CTL]
        self.commands.wait_until(lambda c: len(ctl_msgs(c)) > 300, 30.0)
        self.assertGreater(len(ctl_msgs(self.commands.snapshot())), 300, "the pair is not running")
        # /joint_states and /command have this node's own collector among
        # their subscribers too: the node's connection makes it two.
        for pub, who, n in ((self.js, "controller_node", 2), (self.cmd, "sim_node", 2), (self.wrench, "sim_node", 1)):
            deadline = time.time() + 15.0
            while pub.get_num_connections() < n and time.time() < deadline:
                rospy.sleep(0.1)
            self.assertGreaterEqual(pub.get_num_connections(), n, "%s did not subscribe to %s" % (who, pub.name))
        rospy.sleep(0.5)
        classes = 0

        # 1-9: joint states to the controller.
        nan_q = list(Q)
        nan_q[2] = float("nan")
        inf_v = [0.0] * 6
        inf_v[4] = float("inf")
        huge_q = list(Q)
        huge_q[1] = 1e15
        refused_states = [
            ("non_finite", self.joint_state(q=nan_q), ["elbow_joint", "NaN"]),
            ("non_finite", self.joint_state(v=inf_v), ["wrist_2_joint", "inf"]),
            ("beyond_sanity_bound", self.joint_state(q=huge_q), ["shoulder_lift_joint", "max_joint_position"]),
            ("short_field", self.joint_state(v=[0.0] * 5), ["velocity"]),
            ("missing_joint", self.joint_state(names=JOINT_NAMES[:5], q=Q[:5]), ["wrist_3_joint"]),
            ("duplicate_joint", self.joint_state(names=JOINT_NAMES + ["elbow_joint"], q=Q + [1.0]), ["elbow_joint", "twice"]),
            ("unknown_joint", self.joint_state(names=JOINT_NAMES[:5] + ["gripper_joint"]), ["gripper_joint"]),
            ("empty_message", self.joint_state(names=[], q=[], v=[]), ["no names"]),
        ]
        for cls, msg, words in refused_states:
            before = count(self.ctl.last() or {}, "health", "states_refused", "by_class", cls)
            self.js.publish(msg)
            self.wait_count(self.ctl, ("health", "states_refused", "by_class", cls), before)
            self.logged(CTL, (Log.WARN,), cls, *words)
            classes += 1
            rospy.sleep(1.1)  # the refusal warning is throttled to 1 s

        # 4: beyond the URDF velocity limit: accepted and counted.
        v = [0.0] * 6
        v[3] = 5.0
        before = count(self.ctl.last() or {}, "health", "joint_limits", "velocity_limit_steps")
        before = before[3] if before else 0
        self.js.publish(self.joint_state(v=v))
        e = self.ctl.wait(lambda e: (count(e, "health", "joint_limits", "velocity_limit_steps") or [0] * 6)[3] > before, 6.0)
        self.assertIsNotNone(e, "a state beyond wrist_1's URDF velocity limit was not counted")
        self.assertGreaterEqual(e["health"]["joint_limits"]["worst_velocity_excess"][3], 5.0 - 3.2 - 1e-9)
        classes += 1

        # 10-12: wrenches to the simulator.
        def wrench(f):
            w = WrenchStamped()
            w.header.frame_id = "world"
            w.wrench.force.x, w.wrench.force.y, w.wrench.force.z = f
            return w

        for cls, f, words in [
            ("wrench_too_large", (0.0, 0.0, 1e300), ["max_wrench", "1e300"]),
            ("wrench_too_large", (600.0, 0.0, 0.0), ["max_wrench", "6e2"]),
            ("wrench_not_finite", (float("nan"), 0.0, 0.0), ["not finite"]),
        ]:
            before = count(self.sim.last() or {}, "inputs_refused", "by_class", cls)
            self.wrench.publish(wrench(f))
            self.wait_count(self.sim, ("inputs_refused", "by_class", cls), before)
            self.logged(SIM, (Log.WARN,), cls, *words)
            classes += 1
            rospy.sleep(1.1)

        # 13-14: commands to the simulator.
        bad = JointState()
        bad.name = JOINT_NAMES
        bad.effort = [0.0, float("nan"), 0.0, 0.0, 0.0, 0.0]
        before = count(self.sim.last() or {}, "commands_refused", "by_class", "non_finite")
        self.cmd.publish(bad)
        self.wait_count(self.sim, ("commands_refused", "by_class", "non_finite"), before)
        self.logged(SIM, (Log.WARN,), "non_finite", "shoulder_lift_joint")
        classes += 1
        absurd = JointState()
        absurd.name = JOINT_NAMES
        absurd.effort = [1e9] * 6
        sat = lambda e: sum(count(e, "actuators", "saturated_steps") or [0])
        before = sat(self.sim.last() or {})
        # sim_node steps on the latest command it holds, and the controller's
        # next one may replace a single absurd command before any step takes
        # it (seen on a loaded CI machine): a burst of 10, 2 ms apart (short, so
        # the arm is not flung), again until the actuators count a saturation.
        e = None
        for _ in range(5):
            for _ in range(10):
                self.cmd.publish(absurd)
                time.sleep(0.002)
            e = self.sim.wait(lambda e: sat(e) > before, 1.5)
            if e is not None:
                break
        self.assertIsNotNone(e, "an absurd command was not saturated by the actuators")
        self.assertEqual(e["torque_limits"], "urdf")
        self.logged(SIM, (Log.WARN,), "saturated")
        classes += 1

        # 15-19: parameters of the controller.
        preset = self.ctl.last()["config"]
        for name, value, words in [
            ("kx", "nan", ["kx", "nan"]),
            ("kx", float("nan"), ["kx"]),
            ("dx", -5.0, ["dx", "-5"]),
            ("kq", "1,2,3", ["kq"]),
            ("gain_that_does_not_exist", 1.0, ["gain_that_does_not_exist"]),
        ]:
            n = len(self.ctl.events)
            rospy.set_param(CTL + "/" + name, value)
            e = self.ctl.wait(lambda e: e["event"] == "refused" and all(w in e["message"] for w in words), 6.0, since=n)
            self.assertIsNotNone(e, "%s = %r: no `refused` on ~status naming %s" % (name, value, words))
            self.assertTrue(any(w in " ".join(e["health"]["params_refused"]) for w in words))
            self.logged(CTL, (Log.ERROR,), *words)
            self.assertEqual(e["config"]["controller"], preset["controller"], "%s = %r changed the configuration" % (name, value))
            rospy.delete_param(CTL + "/" + name)
            classes += 1
            rospy.sleep(0.3)
        self.assertGreaterEqual(classes, 14)

        # Both up, sim_node still stepping, no bad command from the controller.
        master = rosgraph.Master("/bad_inputs_check")
        for node in (CTL, SIM):
            self.assertTrue(master.lookupNode(node), "%s is gone" % node)
        n = len(self.states.snapshot())
        rospy.sleep(0.5)
        self.assertGreater(len(self.states.snapshot()) - n, 300, "sim_node stopped stepping")
        problems = command_problems(self.commands.snapshot())
        self.assertEqual(problems[:5], [], "%d bad commands" % len(problems))
        rospy.loginfo("bad_inputs_check: %d classes; %d commands from the controller checked; controller health %s",
                      classes, len(ctl_msgs(self.commands.snapshot())), self.ctl.last()["health"])


if __name__ == "__main__":
    rospy.init_node("bad_inputs_check", anonymous=True)
    rostest.rosrun(PKG, "bad_inputs", BadInputsTest)
