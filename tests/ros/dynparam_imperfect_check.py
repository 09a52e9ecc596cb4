#!/usr/bin/python3
"""rostest node: a real arm's imperfections by dynamic_reconfigure.

sim_node runs 1.6 (PD + gravity compensation, Kz = 1000 N/m) with no
imperfection: `dynparam get /sim_node` shows them all zero. Early in the
run `dynparam set /sim_node payload 2` puts 2 kg at the end effector that
the controller's model does not have; at rest (the last 0.5 s of 12 s) the
end effector is m g / K_z = 19.62 mm below its reference, as offline
(tests/integration/robustness.rs), to 1 %. Bad values are refused by name
and the reply carries what is in force: payload -1, joint_friction -1,
joint_damping with 2 values for 6 joints, delay_steps 1.5; each refusal is
in ~status params_refused; the good change in the same call (noise_qd 0
to 0) goes through, and the steady error shows the payload kept.
"""
import ast
import subprocess
import unittest

import rospy
import rostest
from dynamic_reconfigure.client import Client
from geometry_msgs.msg import Vector3Stamped
from sensor_msgs.msg import JointState

from tsc_rostest import Collector, Status, stamp_step

NODE = "/sim_node"
DYNPARAM = ["/usr/bin/python3", "/usr/lib/dynamic_reconfigure/dynparam"]
G0 = 9.81
KZ = 1000.0
STEPS = 12000


def dynparam(*args):
    r = subprocess.run(DYNPARAM + list(args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True, timeout=60)
    return r.returncode, r.stdout


class DynparamImperfectTest(unittest.TestCase):
    def test_imperfections(self):
        errors = Collector("/tracking_error", Vector3Stamped)
        # sim_node's second /joint_states subscriber (~min_subscribers 2):
        # the run starts once this test listens.
        states = Collector("/joint_states", JointState)
        status = Status(NODE + "/status")
        code, out = dynparam("get", NODE)
        self.assertEqual(code, 0, out)
        got = ast.literal_eval(out.strip().splitlines()[-1])
        self.assertEqual({k: got[k] for k in ("payload", "payload_com", "joint_damping", "joint_friction", "armature",
                                              "noise_q", "noise_qd", "seed", "delay_steps")},
                         {"payload": 0.0, "payload_com": "0,0,0", "joint_damping": "0", "joint_friction": "0", "armature": "0",
                          "noise_q": 0.0, "noise_qd": 0.0, "seed": 0.0, "delay_steps": 0.0})
        client = Client(NODE, timeout=10)
        descr = {p["name"]: p for p in client.get_parameter_descriptions(timeout=10)}
        self.assertEqual((descr["payload"]["min"], descr["payload"]["type"]), (0.0, "double"))
        self.assertEqual(descr["joint_friction"]["type"], "str")

        code, out = dynparam("set", NODE, "payload", "2")
        self.assertEqual(code, 0, out)
        cfg = client.get_configuration(timeout=5)
        self.assertEqual(cfg["payload"], 2.0)
        first = errors.wait_until(lambda m: bool(m), 30.0)
        k_set = stamp_step(first[-1].header.stamp)

        n = len(status.events)
        for change, name in [({"payload": -1.0}, "payload"), ({"joint_friction": "-1"}, "joint_friction"),
                             ({"joint_damping": "1,2"}, "joint_damping"), ({"delay_steps": 1.5, "noise_qd": 0.0}, "delay_steps")]:
            reply = client.update_configuration(change)
            self.assertEqual((reply["payload"], reply["joint_friction"], reply["joint_damping"], reply["delay_steps"]),
                             (2.0, "0", "0", 0.0), "%s: the reply carries what is in force" % change)
            e = status.wait(lambda e: any("`%s`" % name in r for r in e.get("params_refused", [])), 10.0, since=n)
            self.assertIsNotNone(e, "%s refused by name in ~status" % name)

        msgs = errors.wait_until(lambda m: bool(m) and stamp_step(m[-1].header.stamp) >= STEPS - 1, 60.0)
        rest = [m.vector.z for m in msgs if stamp_step(m.header.stamp) >= STEPS - 500]
        ez = sum(rest) / len(rest)
        predicted = 2.0 * G0 / KZ
        refused = status.last().get("params_refused", [])
        rospy.loginfo("dynparam_imperfect_check: payload 2 kg set by step %d; steady e_z %.6f mm over %d samples, m g/Kz %.6f mm; "
                      "refused: %s", k_set, ez * 1e3, len(rest), predicted * 1e3, refused)
        self.assertLess(k_set, 5000, "the payload is on well before the steady window (the last 0.5 s)")
        self.assertTrue(states.msgs, "no joint state reached this test")
        self.assertGreater(len(rest), 400)
        self.assertLess(abs(ez - predicted), 0.01 * predicted, "the steady error is m g / K_z")
        self.assertEqual(len(refused), 4, refused)


if __name__ == "__main__":
    rospy.init_node("dynparam_imperfect_check")
    rostest.rosrun("task_space_control", "dynparam_imperfect", DynparamImperfectTest)
