#!/usr/bin/python3
"""rostest node: a law switch by dynamic_reconfigure is as bumpless as the
same switch by rosparam.

Exercise 2.3 with its force off: a constant reference, run by
cartesian_pd_gravity (1.6's law). cartesian_pd_feedforward (1.7's) adds
J^T Lambda p''_d, zero for a constant reference: the two laws command the
same torque at every state, so a switch between them done between two
ticks from the state, as it must be, changes the command by no more than
a tick of the arm's motion does. The switch 1.6 -> 1.7 and back is done by
`rosparam set controller`, then by dynamic_reconfigure
(dynamic_reconfigure.client, then dynparam). For each switch the largest
change of /command's effort between two ticks around it is measured: the
dynamic_reconfigure switches' is no larger than twice the rosparam
switches' + 1e-6 N*m, under 1e-3 of the torque held, and no more than
twice the largest change between two of the 25 ticks before the switch
(the rosparam switches come first, while the arm still settles, so the
last bound is the one that does not depend on the order). A switch that
re-started the reference, lost a tick or ran a law on a stale state would
show as a jump of the torque's own size.
"""
import subprocess
import unittest

import rospy
import rostest
from dynamic_reconfigure.client import Client
from sensor_msgs.msg import JointState

from tsc_rostest import Collector, Status, stamp_step

NODE = "/controller_node"
DYNPARAM = ["/usr/bin/python3", "/usr/lib/dynamic_reconfigure/dynparam"]


class DynparamSwitchTest(unittest.TestCase):
    def test_switch(self):
        commands = Collector("/command", JointState)
        states = Collector("/joint_states", JointState)
        status = Status(NODE + "/status")
        self.assertIsNotNone(status.wait(lambda e: e["event"] == "started", 20.0), "no `started` on ~status")
        client = Client(NODE, timeout=10)

        def at_sim_time(t):
            states.wait_until(lambda m: bool(m) and m[-1].header.stamp.to_sec() >= t, 30.0)

        def switched(law, since):
            e = status.wait(lambda e: e["event"] == "reconfigured" and e["controller"] == law, 20.0, since=since)
            self.assertIsNotNone(e, "no switch to %s" % law)
            return e["t"]

        def jump(t_switch):
            """Largest |tau_k - tau_k-1| (any joint) for k within 3 ticks of the switch."""
            k_s = int(round(t_switch * 1000))
            msgs = commands.wait_until(lambda m: any(stamp_step(x.header.stamp) == k_s + 4 for x in m), 20.0)
            tau = {}
            for m in msgs:
                if m._connection_header.get("callerid") == NODE:
                    tau[stamp_step(m.header.stamp)] = list(m.effort)
            def change(k):
                return max(abs(a - b) for a, b in zip(tau[k], tau[k - 1]))
            ks = [k for k in range(k_s - 2, k_s + 5) if k in tau and k - 1 in tau]
            self.assertGreaterEqual(len(ks), 5, "commands missing around the switch at step %d" % k_s)
            before = [k for k in range(k_s - 30, k_s - 5) if k in tau and k - 1 in tau]
            self.assertGreaterEqual(len(before), 20, "commands missing before the switch at step %d" % k_s)
            return max(change(k) for k in ks), max(abs(x) for x in tau[k_s]), max(change(k) for k in before)

        def by_rosparam(law):
            n = len(status.events)
            rospy.set_param(NODE + "/controller", law)
            return switched(law, n)

        def by_client(law):
            n = len(status.events)
            reply = client.update_configuration({"controller": law})
            self.assertEqual(reply["controller"], law)
            return switched(law, n)

        def by_dynparam(law):
            n = len(status.events)
            r = subprocess.run(DYNPARAM + ["set", NODE, "controller", law], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               universal_newlines=True, timeout=60)
            self.assertEqual(r.returncode, 0, r.stdout)
            return switched(law, n)

        at_sim_time(0.5)
        jumps = {}
        for how, switch in (("rosparam", by_rosparam), ("rosparam", by_rosparam), ("dynamic_reconfigure", by_client), ("dynamic_reconfigure", by_dynparam)):
            law = "cartesian_pd_feedforward" if len(jumps.get(how, [])) == 0 else "cartesian_pd_gravity"
            t = switch(law)
            jumps.setdefault(how, []).append((t, law) + jump(t))
            at_sim_time(t + 0.2)
        j_ros = max(j for _, _, j, _, _ in jumps["rosparam"])
        j_dyn = max(j for _, _, j, _, _ in jumps["dynamic_reconfigure"])
        tau = max(x for v in jumps.values() for _, _, _, x, _ in v)
        for how, v in jumps.items():
            for t, law, j, _, b in v:
                rospy.loginfo("dynparam_switch_check: %s -> %s at t = %.3f s: largest torque change between two ticks %.3g N*m "
                              "(the 25 ticks before it: %.3g N*m)", how, law, t, j, b)
                if how == "dynamic_reconfigure":
                    self.assertLess(j, 2.0 * b + 1e-9, "%s: the switch changes the torque no more than the ticks before it" % law)
        rospy.loginfo("dynparam_switch_check: |tau| at the switches up to %.2f N*m", tau)
        self.assertEqual([law for _, law, _, _, _ in jumps["dynamic_reconfigure"]], ["cartesian_pd_feedforward", "cartesian_pd_gravity"])
        self.assertGreater(tau, 1.0, "the arm is held against gravity")
        self.assertLess(j_dyn, 2.0 * j_ros + 1e-6, "a dynamic_reconfigure switch is no rougher than a rosparam one")
        self.assertLess(j_dyn, 1e-3 * tau, "a dynamic_reconfigure switch between laws of equal torque does not jump")


if __name__ == "__main__":
    rospy.init_node("dynparam_switch_check")
    rostest.rosrun("task_space_control", "dynparam_switch", DynparamSwitchTest)
