#!/usr/bin/python3
"""rostest node: sim_node's external force by dynamic_reconfigure.

sim_node runs exercise 2.3 with its force off (~ext_force 0,0,0), so the
arm rests at p0. `dynparam get /sim_node` shows the force off. After
t = 1 s, `dynparam set /sim_node` switches on 200 N along +z: from the step
it acts (the first /arrow) the deflection z - z0 follows the offline 2.3
run's (the same force from step 1000) to 1 % of its peak. A magnitude of
1000 N (above ~max_wrench, 500) is refused with the force kept (the reply
says 200). `force_on false` ends it: the arrow is cleared and the arm
comes back to within 2 mm of p0 in 1.5 s. Then, on controller_node (which
shows 2.3's law, cartesian_id_simplified, in its params as its own
write), `rosparam set exercise 3.1` brings 3.1's law, pd_6d.
"""
import ast
import subprocess
import time
import unittest

import rospy
import rostest
from dynamic_reconfigure.client import Client
from geometry_msgs.msg import Vector3Stamped
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker, MarkerArray

from tsc_rostest import Collector, Status, deflection_vs_offline, stamp_step

NODE = "/sim_node"
DYNPARAM = ["/usr/bin/python3", "/usr/lib/dynamic_reconfigure/dynparam"]
SPAN = 1000  # steps compared after the force starts


def dynparam(*args):
    r = subprocess.run(DYNPARAM + list(args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True, timeout=60)
    return r.returncode, r.stdout


class DynparamForceTest(unittest.TestCase):
    def test_force(self):
        states = Collector("/joint_states", JointState)
        errors = Collector("/tracking_error", Vector3Stamped)
        arrow = Collector("/arrow", MarkerArray)
        status = Status(NODE + "/status")
        code, out = dynparam("get", NODE)
        self.assertEqual(code, 0, out)
        got = ast.literal_eval(out.strip().splitlines()[-1])
        self.assertEqual({k: v for k, v in got.items() if k.startswith("force_")},
                         {"force_on": False, "force_magnitude": 0.0, "force_direction_x": 0.0, "force_direction_y": 0.0, "force_direction_z": 1.0})
        client = Client(NODE, timeout=10)
        descr = {p["name"]: p for p in client.get_parameter_descriptions(timeout=10)}
        self.assertEqual((descr["force_magnitude"]["min"], descr["force_magnitude"]["max"]), (0.0, 500.0))
        self.assertEqual(descr["force_on"]["type"], "bool")

        states.wait_until(lambda m: bool(m) and stamp_step(m[-1].header.stamp) >= 1100, 30.0)
        self.assertFalse(arrow.snapshot(), "an arrow without a force")
        code, out = dynparam("set", NODE, "{'force_on': True, 'force_magnitude': 200.0, 'force_direction_x': 0.0, 'force_direction_y': 0.0, 'force_direction_z': 1.0}")
        self.assertEqual(code, 0, out)
        arrows = arrow.wait_until(lambda a: any(m.action == Marker.ADD for x in a for m in x.markers), 10.0)
        adds = [m for a in arrows for m in a.markers if m.action == Marker.ADD]
        self.assertTrue(adds, "no /arrow after dynparam set")
        k0 = min(stamp_step(m.header.stamp) for m in adds)

        # Refused above ~max_wrench: the force in force stays.
        n = len(status.events)
        reply = client.update_configuration({"force_magnitude": 1000.0})
        self.assertEqual(reply["force_magnitude"], 200.0, "the reply carries the force in force")

        msgs = errors.wait_until(lambda m: bool(m) and stamp_step(m[-1].header.stamp) >= k0 + SPAN, 30.0)
        ros = {stamp_step(e.header.stamp): -e.vector.z for e in msgs}
        worst, compared, final, off_end, peak = deflection_vs_offline(ros, k0, SPAN)

        code, out = dynparam("set", NODE, "force_on", "false")
        self.assertEqual(code, 0, out)
        cleared = arrow.wait_until(lambda a: any(m.action == Marker.DELETEALL for x in a for m in x.markers), 10.0)
        k_off = min(stamp_step(m.header.stamp) for x in cleared for m in x.markers if m.action == Marker.DELETEALL)
        msgs = errors.wait_until(lambda m: bool(m) and stamp_step(m[-1].header.stamp) >= k_off + 1500, 30.0)
        back = abs(msgs[-1].vector.z)
        refusals = status.wait(lambda e: any("force_magnitude" in r for r in e.get("params_refused", [])), 10.0, since=n)
        cfg = client.get_configuration(timeout=5)
        rospy.loginfo("dynparam_force_check: force on from step %d (t = %.3f s); deflection after %.1f s: ROS %.2f mm, offline %.2f mm; "
                      "worst difference %.3g m over %d samples; off at step %d, |e_z| %.3f mm 1.5 s later",
                      k0, k0 * 1e-3, SPAN * 1e-3, final * 1e3, off_end * 1e3, worst, compared, k_off, back * 1e3)
        self.assertGreater(k0, 1000)
        self.assertGreater(compared, 50)
        self.assertGreater(final, 0.01, "200 N up lifts the end effector")
        self.assertLess(worst, 0.01 * peak, "the dynamic_reconfigure force moves the arm as the offline one does")
        self.assertFalse(cfg["force_on"])
        self.assertEqual(cfg["force_magnitude"], 200.0, "off keeps the magnitude")
        self.assertLess(back, 0.002, "with the force off the arm comes back to p0")
        self.assertIsNotNone(refusals, "the refused magnitude is in sim_node's ~status params_refused")

        # controller_node shows 2.3's law in its params; those are its own
        # writes, not settings: a new exercise brings its own law.
        ctrl = "/controller_node"
        self.assertEqual(rospy.get_param(ctrl + "/controller"), "cartesian_id_simplified")
        cstatus = Status(ctrl + "/status")
        rospy.set_param(ctrl + "/exercise", "3.1")
        e = cstatus.wait(lambda e: e["event"] == "reconfigured" and e["exercise"] == "3.1", 10.0)
        self.assertIsNotNone(e, "no switch to 3.1")
        self.assertEqual(e["controller"], "pd_6d", "3.1's law, not the written cartesian_id_simplified")
        deadline = time.time() + 5.0
        while rospy.get_param(ctrl + "/controller") != "pd_6d" and time.time() < deadline:
            time.sleep(0.05)
        self.assertEqual(rospy.get_param(ctrl + "/controller"), "pd_6d")
        self.assertEqual(Client(ctrl, timeout=10).get_configuration(timeout=5)["controller"], "pd_6d")


if __name__ == "__main__":
    rospy.init_node("dynparam_force_check")
    rostest.rosrun("task_space_control", "dynparam_force", DynparamForceTest)
