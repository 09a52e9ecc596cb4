#!/usr/bin/python3
"""rostest node for lock_joints.test: the nodes apply lock_joints, and
refuse a bad one by name. /robot_description is the full panda.urdf (9
movable joints); the nodes are started here:

* sim_node and controller_node with ~exercise 2.1 (the UR5 preset: no
  lock_joints) and ~lock_joints naming the two fingers, ~q0 7 entries:
  /joint_states names the 7 arm joints and the controller answers them
  (the locks are the parameter's, not a preset's);
* controller_node with a ~lock_joints naming a joint the URDF does not
  have exits non-zero, its output naming `lock_joints` and the joint; so
  does sim_node;
* `rosparam set` of ~lock_joints on the running controller is refused by
  name in ~status (event `refused`), the controller keeps running.
"""
import subprocess
import time
import unittest

import rospy
import rostest
from sensor_msgs.msg import JointState

from tsc_rostest import Collector, Status, binary, stop

ARM = ["panda_joint%d" % i for i in range(1, 8)]
Q0 = "0,-0.785398,0,-2.356194,0,1.570796,0.785398"
FINGERS = "panda_finger_joint1,panda_finger_joint2"


def run_until_exit(args, timeout=20.0):
    p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        out, _ = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        stop(p)
        out, _ = p.communicate()
        return None, out.decode(errors="replace")
    return p.returncode, out.decode(errors="replace")


class LockJointsTest(unittest.TestCase):
    def test_bad_lock_joints_are_refused_by_name(self):
        for node in ("controller_node", "sim_node"):
            code, out = run_until_exit([binary(node), "__name:=bad_" + node, "_exercise:=2.1",
                                        "_lock_joints:=panda_finger_joint1,no_such_joint", "_min_subscribers:=0"])
            self.assertIsNotNone(code, "%s did not exit: %s" % (node, out[-2000:]))
            self.assertNotEqual(code, 0, out[-2000:])
            self.assertIn("lock_joints", out, out[-2000:])
            self.assertIn("no_such_joint", out, out[-2000:])

    def test_lock_joints_from_the_parameter_are_applied(self):
        sim = ctl = None
        try:
            states = Collector("/joint_states", JointState)
            commands = Collector("/command", JointState)
            status = Status("/controller_node/status")
            ctl = subprocess.Popen([binary("controller_node"), "__name:=controller_node", "_exercise:=2.1", "_mode:=lockstep",
                                    "_lock_joints:=" + FINGERS, "_q0:=" + Q0, "_frame:=panda_hand_tcp"],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            sim = subprocess.Popen([binary("sim_node"), "__name:=sim_node", "_exercise:=2.1", "_mode:=lockstep", "_steps:=300",
                                    "_lock_joints:=" + FINGERS, "_q0:=" + Q0, "_frame:=panda_hand_tcp", "_min_subscribers:=2"],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            msgs = states.wait_until(lambda m: len(m) >= 300, 30.0)
            self.assertGreaterEqual(len(msgs), 300, "only %d /joint_states" % len(msgs))
            for m in msgs:
                self.assertEqual(list(m.name), ARM)
            cmds = commands.wait_until(lambda m: len(m) >= 290, 10.0)
            self.assertGreaterEqual(len(cmds), 290)
            self.assertEqual(list(cmds[-1].name), ARM)
            started = status.wait(lambda e: e["event"] == "started", 10.0)
            self.assertIsNotNone(started)
            self.assertEqual(started["config"]["lock_joints"], FINGERS.split(","))
            n = len(status.events)
            rospy.set_param("/controller_node/lock_joints", "panda_finger_joint1")
            refused = status.wait(lambda e: e["event"] == "refused" and "lock_joints" in e["message"], 10.0, since=n)
            self.assertIsNotNone(refused, "no refusal of the live lock_joints: %s" % status.events[n:])
            self.assertIn("cannot change while the node runs", refused["message"])
            self.assertIsNone(ctl.poll(), "controller_node exited")
            rospy.loginfo("lock_joints_check: %d states of the 7 arm joints, %d commands; refused: %s",
                          len(msgs), len(cmds), refused["message"])
        finally:
            stop(sim, ctl)


if __name__ == "__main__":
    rospy.init_node("lock_joints_check")
    rostest.rosrun("task_space_control", "lock_joints", LockJointsTest)
