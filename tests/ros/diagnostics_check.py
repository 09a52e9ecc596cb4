#!/usr/bin/python3
"""rostest node: /diagnostics (diagnostic_msgs/DiagnosticArray) of both
nodes.

~check = pair (diagnostics.test: sim_node realtime, controller_node 2.1;
  sim_node's ~latency_warn is 0, so its loop must warn; the controller's
  ~euler_singularity_warn is -1, which it must refuse by name):
  * each node publishes about once a second, every concern it reports is
    there with its keys (controller_node: loop, torque limits, refusals,
    watchdog, joint limits, singularity, master; sim_node: loop, torque
    limits, refusals, watchdog, master), named `<node>: <concern>`, hardware_id `ur5`;
  * after 2.1's sine has stopped (t > 5 s) every level is OK but the
    loops': sim_node's is never OK (latency_warn 0), each loop's level is
    the one its figures and thresholds give (on a loaded machine a loop
    misses cycles), and sim_node steps about 1000 times a second;
    the refused threshold is named in the controller's refusals;
  * `rosdiagnostic --topic /diagnostics` shows all twelve statuses;
  * provoked: a NaN joint state makes the controller's refusals WARN, an
    absurd /command (1e9 N·m) makes sim_node's torque limits WARN
    (saturated by the actuators), and when sim_node stops (its ~steps) the
    controller's watchdog goes to ERROR (stale).

~check = singular (diagnostics_singular.test: controller_node simulating
  3.2 in-process, lockstep at real time): the lab's q0 has the wrist
  singular (q5 = 0), so the 6D task's σ_min starts below singularity_warn
  (WARN); then the Euler set-point, pitch π/2, brings the Euler-rate map's
  conditioning below euler_singularity_warn (WARN naming it), and the
  watchdog says the simulation is in-process (OK).
"""
import math
import os
import signal
import subprocess
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from sensor_msgs.msg import JointState

from tsc_rostest import JOINT_NAMES, Collector, stamp_step

CONTROLLER = ["loop", "torque limits", "refusals", "watchdog", "joint limits", "singularity", "master"]
SIM = ["loop", "torque limits", "refusals", "watchdog", "master"]
KEYS = {
    "loop": ["window [s]", "cycles", "missed cycles", "missed cycles [%]", "late cycles", "latency p50 [us]", "latency p99 [us]",
             "latency max [us]"],
    "torque limits": ["torque_limits", "limits [N·m]", "ticks", "saturated ticks per joint", "beyond URDF effort ticks per joint"],
    "refusals": ["in the window", "params refused"],
    "watchdog": [],
    "joint limits": ["states", "beyond position limit per joint", "beyond velocity limit per joint"],
    "singularity": ["task rows", "sigma_min", "sigma_min lowest in window", "manipulability", "euler rate conditioning"],
    "master": ["master_uri", "connected", "master_pid", "unanswered_for_s", "outages", "new_masters", "registered_again"],
}
NAMES = {DiagnosticStatus.OK: "OK", DiagnosticStatus.WARN: "WARN", DiagnosticStatus.ERROR: "ERROR"}


class Arrays:
    """Every DiagnosticArray on /diagnostics, by node, with the simulated
    time of the latest joint state when it came."""

    def __init__(self):
        self.cond = threading.Condition()
        self.by_node = {}
        self.sim_t = 0.0
        self.sub = rospy.Subscriber("/diagnostics", DiagnosticArray, self.callback, queue_size=None)
        self.states = rospy.Subscriber("/joint_states", JointState, self.state, queue_size=10)

    def state(self, msg):
        with self.cond:
            self.sim_t = max(self.sim_t, msg.header.stamp.to_sec())

    def callback(self, msg):
        node = msg._connection_header.get("callerid", "?")
        statuses = {s.name.split(": ", 1)[1]: s for s in msg.status if ": " in s.name}
        with self.cond:
            self.by_node.setdefault(node, []).append((time.time(), self.sim_t, msg, statuses))
            self.cond.notify_all()

    def count(self, node):
        with self.cond:
            return len(self.by_node.get(node, []))

    def next(self, node, predicate=lambda st, t: True, timeout=15.0, since=None):
        """The first array of `node` arriving from now on (or from its
        `since`-th on) with predicate(statuses, sim time) true, or None."""
        with self.cond:
            start = len(self.by_node.get(node, [])) if since is None else since
        deadline = time.time() + timeout
        with self.cond:
            while True:
                for _, t, _, st in self.by_node.get(node, [])[start:]:
                    if predicate(st, t):
                        return st
                left = deadline - time.time()
                if left <= 0 or rospy.is_shutdown():
                    return None
                self.cond.wait(min(left, 0.1))


def values(status):
    return {kv.key: kv.value for kv in status.values}


def level(status):
    return NAMES.get(status.level, str(status.level))


def check_loop(test, s, warn_us, node):
    """The loop's level is the one its figures and the default thresholds
    give (missed_cycles_warn 1 %, missed_cycles_error 10 %, latency_warn
    `warn_us`)."""
    v = values(s)
    missed = float(v["missed cycles [%]"])
    p99 = float(v["latency p99 [us]"]) if v["latency p99 [us]"] != "n/a" else 0.0
    want = "ERROR" if missed > 10.0 else "WARN" if missed > 1.0 or p99 > warn_us else "OK"
    rospy.loginfo("diagnostics_check: %s loop %s: %s", node, level(s), s.message)
    test.assertEqual(level(s), want, "%s loop: %s (%s)" % (node, s.message, v))


class PairTest(unittest.TestCase):
    def check_concerns(self, st, concerns, node):
        self.assertEqual(sorted(st), sorted(concerns), "%s reports exactly its concerns" % node)
        for c in concerns:
            s = st[c]
            self.assertEqual(s.name, "%s: %s" % (node, c))
            self.assertEqual(s.hardware_id, "ur5")
            self.assertTrue(s.message, "%s %s has a message" % (node, c))
            v = values(s)
            for k in KEYS[c]:
                self.assertIn(k, v, "%s %s has the key %r" % (node, c, k))

    def check_loop(self, s, warn_us, node):
        check_loop(self, s, warn_us, node)

    def test_pair(self):
        arrays = Arrays()
        # Both publish about every second.
        for node in ("/controller_node", "/sim_node"):
            self.assertIsNotNone(arrays.next(node, timeout=20.0), "%s publishes /diagnostics" % node)
        time.sleep(4.0)
        for node in ("/controller_node", "/sim_node"):
            with arrays.cond:
                at = [a[0] for a in arrays.by_node[node]]
            rate = (len(at) - 1) / (at[-1] - at[0])
            rospy.loginfo("diagnostics_check: %s: %d arrays at %.2f Hz", node, len(at), rate)
            self.assertGreaterEqual(len(at), 4)
            self.assertGreater(rate, 0.7)
            self.assertLess(rate, 1.3)

        # A normal run, the sine over (t > 5 s): OK but the provoked loop.
        after = lambda st, t: t > 5.0
        ctl = arrays.next("/controller_node", after, 20.0)
        sim = arrays.next("/sim_node", after, 20.0)
        self.assertIsNotNone(ctl)
        self.assertIsNotNone(sim)
        self.check_concerns(ctl, CONTROLLER, "controller_node")
        self.check_concerns(sim, SIM, "sim_node")
        for c in CONTROLLER[1:]:
            self.assertEqual(level(ctl[c]), "OK", "controller_node %s: %s %s" % (c, ctl[c].message, values(ctl[c])))
        for c in SIM[1:]:
            self.assertEqual(level(sim[c]), "OK", "sim_node %s: %s %s" % (c, sim[c].message, values(sim[c])))
        self.check_loop(ctl["loop"], 500.0, "controller_node")
        self.check_loop(sim["loop"], 0.0, "sim_node")
        # latency_warn 0: never OK (ERROR when more than 10 % were missed).
        self.assertIn(level(sim["loop"]), ("WARN", "ERROR"))
        if level(sim["loop"]) == "WARN" and float(values(sim["loop"])["missed cycles [%]"]) <= 1.0:
            self.assertIn("latency_warn", sim["loop"].message)
        cycles = int(values(sim["loop"])["cycles"]) / float(values(sim["loop"])["window [s]"])
        self.assertGreater(cycles, 700.0, "sim_node steps at about 1 kHz")
        self.assertLess(cycles, 1300.0)
        r = values(ctl["refusals"])
        self.assertEqual(r["params refused"], "1")
        self.assertIn("euler_singularity_warn", r["last param refused"])
        self.assertEqual(values(ctl["singularity"])["task rows"], "3")
        self.assertGreater(float(values(ctl["singularity"])["sigma_min"]), 0.02)
        self.assertEqual(values(sim["torque limits"])["torque_limits"], "urdf")
        for node, st in (("controller_node", ctl), ("sim_node", sim)):
            m = values(st["master"])
            self.assertEqual((m["connected"], m["outages"], m["new_masters"]), ("true", "0", "0"), "%s master: %s" % (node, m))
            self.assertTrue(m["master_uri"].startswith("http://"), m)

        # rosdiagnostic shows every status.
        tool = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "rosdiagnostic")
        p = subprocess.Popen([tool, "--topic", "/diagnostics", "-l", "0", "-f", "--nocolor"], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True)
        time.sleep(4.0)
        p.send_signal(signal.SIGINT)
        out = p.communicate(timeout=10)[0]
        rospy.loginfo("diagnostics_check: rosdiagnostic printed %d lines", len(out.splitlines()))
        for node, concerns in (("controller_node", CONTROLLER), ("sim_node", SIM)):
            for c in concerns:
                self.assertIn("] %s: %s - " % (node, c), out, "rosdiagnostic shows %s %s:\n%s" % (node, c, out[-3000:]))
        lines = out.splitlines()
        shown = lambda name: [l.split("]")[0].strip("[ ") for l in lines if "] %s - " % name in l]
        self.assertTrue(shown("sim_node: loop") and all(x in ("WARN", "ERROR") for x in shown("sim_node: loop")), out[-3000:])
        self.assertTrue(shown("controller_node: singularity") and set(shown("controller_node: singularity")) == {"OK"}, out[-3000:])

        # Provoked: a NaN joint state, an absurd command.
        states = rospy.Publisher("/joint_states", JointState, queue_size=10)
        commands = rospy.Publisher("/command", JointState, queue_size=10)
        # /joint_states: the controller and this node's own subscriber.
        deadline = time.time() + 10.0
        while (states.get_num_connections() < 2 or commands.get_num_connections() < 1) and time.time() < deadline:
            time.sleep(0.01)
        self.assertGreaterEqual(states.get_num_connections(), 2, "controller_node did not subscribe to our /joint_states")
        time.sleep(0.2)
        since = {n: arrays.count(n) for n in ("/controller_node", "/sim_node")}
        bad = JointState(name=JOINT_NAMES, position=[float("nan")] + [0.0] * 5, velocity=[0.0] * 6)
        for _ in range(3):
            bad.header.stamp = rospy.Time.from_sec(arrays.sim_t)
            states.publish(bad)
            time.sleep(0.05)
        # The controller's next command replaces an absurd one before the
        # step it would apply to; one of twenty gets there first.
        for _ in range(20):
            commands.publish(JointState(name=JOINT_NAMES, effort=[1e9] * 6))
            time.sleep(0.01)
        refused = lambda st, t: level(st["refusals"]) == "WARN" and int(values(st["refusals"]).get("states refused: non_finite", "0")) >= 1
        ctl = arrays.next("/controller_node", refused, 5.0, since["/controller_node"])
        self.assertIsNotNone(ctl, "the NaN state makes the controller's refusals WARN")
        rospy.loginfo("diagnostics_check: controller refusals: %s", ctl["refusals"].message)
        saturated = lambda st, t: level(st["torque limits"]) in ("WARN", "ERROR") and "saturating" in st["torque limits"].message
        sim = arrays.next("/sim_node", saturated, 5.0, since["/sim_node"])
        self.assertIsNotNone(sim, "the 1e9 N·m command makes sim_node's torque limits WARN")
        rospy.loginfo("diagnostics_check: sim torque limits: %s", sim["torque limits"].message)

        # sim_node stops at its ~steps: the controller's watchdog goes stale.
        stale = lambda st, t: level(st["watchdog"]) == "ERROR"
        ctl = arrays.next("/controller_node", stale, 20.0)
        self.assertIsNotNone(ctl, "the controller's watchdog goes to ERROR when the states stop")
        self.assertIn("stale", ctl["watchdog"].message)
        self.assertEqual(values(ctl["watchdog"])["stale"], "true")
        rospy.loginfo("diagnostics_check: controller watchdog: %s", ctl["watchdog"].message)


class SingularTest(unittest.TestCase):
    def test_singular(self):
        arrays = Arrays()
        node = "/controller_node"
        st = arrays.next(node, timeout=20.0)
        self.assertIsNotNone(st)
        self.assertEqual(sorted(st), sorted(CONTROLLER))
        self.assertEqual(level(st["watchdog"]), "OK")
        self.assertIn("in-process", st["watchdog"].message)
        # The first window holds q0: the wrist singular, σ_min ~ 0.
        first = arrays.by_node[node][0][3]
        v = values(first["singularity"])
        rospy.loginfo("diagnostics_check: first singularity status: %s %s", level(first["singularity"]), first["singularity"].message)
        self.assertEqual(v["task rows"], "6")
        self.assertEqual(v["euler reference"], "true")
        self.assertEqual(level(first["singularity"]), "WARN")
        self.assertLess(float(v["sigma_min lowest in window"]), 0.02)
        self.assertIn("singularity_warn", first["singularity"].message)
        # Then the Euler set-point at pitch π/2.
        euler = lambda st, t: "euler_singularity_warn" in st["singularity"].message
        st = arrays.next(node, euler, 20.0)
        self.assertIsNotNone(st, "the Euler-angle singularity is reported")
        v = values(st["singularity"])
        rospy.loginfo("diagnostics_check: %s %s", level(st["singularity"]), st["singularity"].message)
        self.assertEqual(level(st["singularity"]), "WARN")
        self.assertLess(float(v["euler rate conditioning lowest in window"]), 0.05)
        check_loop(self, st["loop"], 500.0, "controller_node")


if __name__ == "__main__":
    rospy.init_node("diagnostics_check")
    check = rospy.get_param("~check", "pair")
    case = SingularTest if check == "singular" else PairTest
    rostest.rosrun("task_space_control", "diagnostics_" + check, case)
