#!/usr/bin/python3
"""rostest node: controller_node's dynamic_reconfigure server, driven by
Debian's `dynparam` and `dynamic_reconfigure.client` (not a client of ours).

Exercise 1.4 (cartesian_pd, Kx = 1000) runs in lockstep at a quarter of real
time.

1. `dynparam list` names both nodes; `dynparam get /controller_node` lists every parameter (the law, the gains
   per axis and per joint, rho, the switches) with 1.4's values, and
   `rosparam get` shows them too (a fresh node writes its values in force).
2. `dynparam set` of Kx (500 on every axis): the RMS tracking error grows
   (E2 > 1.3 E1), and `rosparam get kx` follows.
3. `dynparam set controller cartesian_id`: the law switches, `rosparam get
   controller` follows, and the error drops (E3 < 0.5 E2). (The switch's
   torque against a rosparam switch's: dynparam_switch.test.)
4. Refused, by name, with the configuration kept (the reply and
   `~parameter_updates` carry the values in force, `~status` says
   `refused`): Kx out of range (-5, 1e6), a string for a double (a raw
   Config through the service; dynparam itself refuses it before sending),
   an unknown law.
5. `rosparam set dx 200` appears on `~parameter_updates` (dx_* = 200);
   `rosparam set kx nan` is refused and `rosparam get kx` shows the value in
   force.
"""
import ast
import subprocess
import time
import unittest

import rospy
import rostest
from dynamic_reconfigure import DynamicReconfigureParameterException
from dynamic_reconfigure.client import Client
from dynamic_reconfigure.msg import Config, DoubleParameter, StrParameter
from dynamic_reconfigure.srv import Reconfigure
from geometry_msgs.msg import Vector3Stamped
from sensor_msgs.msg import JointState

from tsc_rostest import JOINT_NAMES, Collector, Status, norm, rms

NODE = "/controller_node"
DYNPARAM = ["/usr/bin/python3", "/usr/lib/dynamic_reconfigure/dynparam"]


def dynparam(*args):
    r = subprocess.run(DYNPARAM + list(args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True, timeout=60)
    return r.returncode, r.stdout


def expected_14():
    v = {"exercise": "1.4", "controller": "cartesian_pd", "rho": 1e-4, "pseudo_inverse": "damped",
         "null_space": "lab", "torque_limits": "none", "torque_rate_limit": 0.0}
    for g, x in (("kx", 1000.0), ("dx", 300.0), ("ko", 800.0), ("do", 30.0)):
        for a in "xyz":
            v["%s_%s" % (g, a)] = x
    for g, x in (("kq", 50.0), ("dq", 10.0), ("kp", 400.0), ("kd", 26.0)):
        for j in JOINT_NAMES:
            v["%s_%s" % (g, j)] = x
    return v


def param_soon(name, value, timeout=5.0):
    """The param `name` once it equals `value` (or at the timeout): the node
    writes its values in force just after it switched."""
    deadline = time.time() + timeout
    while True:
        v = rospy.get_param(name, None)
        if v == value or time.time() > deadline:
            return v
        time.sleep(0.05)


class DynparamTest(unittest.TestCase):
    def test_dynparam(self):
        errors = Collector("/tracking_error", Vector3Stamped)
        states = Collector("/joint_states", JointState)
        updates = Collector(NODE + "/parameter_updates", Config)
        status = Status(NODE + "/status")
        self.assertIsNotNone(status.wait(lambda e: e["event"] == "started", 20.0), "no `started` on ~status")

        # 1. Both nodes are servers; every parameter, with the preset's values.
        code, out = dynparam("list")
        self.assertEqual(code, 0, out)
        self.assertEqual(sorted(out.split()), ["/controller_node", "/sim_node"], out)
        code, out = dynparam("get", NODE)
        self.assertEqual(code, 0, out)
        got = ast.literal_eval(out.strip().splitlines()[-1])
        want = expected_14()
        listed = {k: v for k, v in got.items() if k != "groups"}
        self.assertEqual(sorted(listed), sorted(want), "dynparam get lists exactly the parameters")
        for k, v in want.items():
            self.assertEqual(listed[k], v, "dynparam get: %s" % k)
        self.assertEqual((got["groups"]["name"], got["groups"]["id"], got["groups"]["state"]), ("Default", 0, True))
        client = Client(NODE, timeout=10)
        descr = {p["name"]: p for p in client.get_parameter_descriptions(timeout=10)}
        self.assertEqual(sorted(descr), sorted(want))
        for name, p in descr.items():
            self.assertTrue(p["description"], "%s has a description" % name)
            self.assertEqual(p["default"], want[name], "%s: the default is the preset's" % name)
        self.assertEqual((descr["kx_x"]["type"], descr["kx_x"]["min"]), ("double", 0.0))
        self.assertGreater(descr["kx_x"]["max"], 1000.0)
        laws = [c["name"] for c in eval(descr["controller"]["edit_method"])["enum"]]
        self.assertIn("cartesian_id", laws)
        self.assertIn("pd_6d", laws)
        self.assertEqual(param_soon(NODE + "/kx", [1000.0] * 3), [1000.0] * 3, "rosparam shows the gains in force")
        self.assertEqual(rospy.get_param(NODE + "/controller"), "cartesian_pd")
        self.assertEqual(rospy.get_param(NODE + "/kq"), [50.0] * 6)

        def window(t0, t1):
            msgs = errors.wait_until(lambda m: bool(m) and m[-1].header.stamp.to_sec() >= t1, 30.0)
            vals = [norm((m.vector.x, m.vector.y, m.vector.z)) for m in msgs if t0 <= m.header.stamp.to_sec() < t1]
            self.assertGreater(len(vals), 10, "too few /tracking_error samples in [%.2f, %.2f)" % (t0, t1))
            return rms(vals)

        def switched(predicate, since):
            e = status.wait(lambda e: e["event"] == "reconfigured" and predicate(e), 20.0, since=since)
            self.assertIsNotNone(e, "no `reconfigured` status")
            return e

        # 2. A gain changes the law's behaviour.
        e1 = window(0.5, 0.9)
        n = len(status.events)
        code, out = dynparam("set", NODE, "{'kx_x': 500, 'kx_y': 500, 'kx_z': 500}")
        self.assertEqual(code, 0, out)
        ta = switched(lambda e: e["config"]["controller"]["gains"]["kx"] == [500.0] * 3, n)["t"]
        self.assertEqual(param_soon(NODE + "/kx", [500.0] * 3), [500.0] * 3, "rosparam follows dynparam")
        e2 = window(ta + 0.5, ta + 0.9)

        # 3. A law switch by dynparam: inverse dynamics tracks the sine that
        # the soft PD sags from (the switch's bumplessness: dynparam_switch.test).
        n = len(status.events)
        code, out = dynparam("set", NODE, "controller", "cartesian_id")
        self.assertEqual(code, 0, out)
        tb = switched(lambda e: e["controller"] == "cartesian_id", n)["t"]
        self.assertEqual(param_soon(NODE + "/controller", "cartesian_id"), "cartesian_id")
        self.assertEqual(client.get_configuration(timeout=5)["controller"], "cartesian_id")
        e3 = window(tb + 0.8, tb + 1.2)
        self.assertLess(tb + 1.2, 4.0, "the machine is too slow for the windows to end before the sine does")

        # 4. Refusals, the configuration kept.
        in_force = dict(client.get_configuration(timeout=5))
        for change in ({"kx_x": -5.0}, {"kx_y": 1e6}, {"controller": "bogus"}):
            n = len(status.events)
            reply = client.update_configuration(change)
            name = list(change)[0]
            self.assertEqual(reply[name], in_force[name], "%s: the reply carries the value in force" % change)
            e = status.wait(lambda e: e["event"] == "refused", 10.0, since=n)
            self.assertIsNotNone(e, "%s: no `refused` status" % change)
            self.assertIn("`%s`" % name, e["message"])
            self.assertEqual(e["controller"], "cartesian_id")
        with self.assertRaises(DynamicReconfigureParameterException):
            client.update_configuration({"kx_x": "abc"})
        # The wrong type through the service itself.
        rospy.wait_for_service(NODE + "/set_parameters", 5)
        raw = rospy.ServiceProxy(NODE + "/set_parameters", Reconfigure)
        n = len(status.events)
        reply = raw(Config(strs=[StrParameter("kx_x", "abc")], doubles=[DoubleParameter("controller", 1.0)])).config
        values = {p.name: p.value for p in reply.doubles + reply.strs}
        self.assertEqual((values["kx_x"], values["controller"]), (500.0, "cartesian_id"))
        e = status.wait(lambda e: e["event"] == "refused" and "kx_x" in e["message"], 10.0, since=n)
        self.assertIsNotNone(e, "a string for kx_x is refused by name")
        self.assertEqual(rospy.get_param(NODE + "/kx"), [500.0] * 3, "the configuration stays")
        self.assertEqual(client.get_configuration(timeout=5)["kx_y"], 500.0)

        # 5. rosparam changes appear on ~parameter_updates.
        def doubles(m):
            return {p.name: p.value for p in m.doubles}
        rospy.set_param(NODE + "/dx", 200)
        msgs = updates.wait_until(lambda m: any(doubles(x).get("dx_z") == 200.0 for x in m), 10.0)
        self.assertTrue(any(doubles(x).get("dx_z") == 200.0 and doubles(x).get("dx_x") == 200.0 for x in msgs),
                        "rosparam set dx 200 is published on ~parameter_updates")
        self.assertEqual(param_soon(NODE + "/dx", [200.0] * 3), [200.0] * 3)
        n = len(status.events)
        rospy.set_param(NODE + "/kx", float("nan"))
        self.assertIsNotNone(status.wait(lambda e: e["event"] == "refused" and "kx" in e["message"], 10.0, since=n))
        self.assertEqual(param_soon(NODE + "/kx", [500.0] * 3), [500.0] * 3, "rosparam get shows the value in force, not nan")

        rospy.loginfo("dynparam_check: RMS error E1 %.2f mm (pd, kx 1000), E2 %.2f mm (pd, kx 500 by dynparam at t = %.3f s), "
                      "E3 %.2f mm (cartesian_id by dynparam at t = %.3f s)", e1 * 1e3, e2 * 1e3, ta, e3 * 1e3, tb)
        self.assertGreater(e2, 1.3 * e1, "a softer Kx set by dynparam raises the PD's error")
        self.assertLess(e3, 0.5 * e2, "inverse dynamics, set by dynparam, tracks better than the soft PD")


if __name__ == "__main__":
    rospy.init_node("dynparam_check")
    rostest.rosrun("task_space_control", "dynparam", DynparamTest)
