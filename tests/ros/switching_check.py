#!/usr/bin/python3
"""rostest node: live reconfiguration of controller_node by parameters.

Exercise 1.4 (cartesian_pd, kx = 1000) runs in lockstep at half real time.
Each phase measures the RMS of /tracking_error over a window after the
change took effect (the time comes from the latched ~status, JSON):

1. kx = 1000 (the preset)                  -> E1
2. rosparam set kx 4000: a stiffer PD      -> E2 < 0.6 E1
3. rosparam set controller cartesian_id    -> E3 < 0.2 E2 (inverse dynamics
   tracks the sine, the PD sags under gravity)
4. rosparam set controller bogus: refused (status event `refused`, an ERROR
   on /rosout naming `bogus`), cartesian_id keeps running: E4 < 2 E3 + 0.5 mm.

All windows end before t = 4 s, where the sine reference stops.
"""
import unittest

import rospy
import rostest
from geometry_msgs.msg import Vector3Stamped
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import JointState

from tsc_rostest import Collector, Status, norm, rms

NODE = "/controller_node"


class SwitchingTest(unittest.TestCase):
    def test_switching(self):
        errors = Collector("/tracking_error", Vector3Stamped)
        # sim_node waits for this subscriber too (~min_subscribers 2), so
        # the test sees the run from its start.
        states = Collector("/joint_states", JointState)
        rosout = Collector("/rosout", Log)
        status = Status(NODE + "/status")
        started = status.wait(lambda e: e["event"] == "started", 20.0)
        self.assertIsNotNone(started, "no `started` on ~status")
        self.assertEqual(started["controller"], "cartesian_pd")

        def window(t0, t1):
            msgs = errors.wait_until(lambda m: bool(m) and m[-1].header.stamp.to_sec() >= t1, 20.0)
            vals = [norm((m.vector.x, m.vector.y, m.vector.z)) for m in msgs if t0 <= m.header.stamp.to_sec() < t1]
            self.assertGreater(len(vals), 10, "too few /tracking_error samples in [%.2f, %.2f)" % (t0, t1))
            return rms(vals)

        def change(name, value, predicate):
            n = len(status.events)
            rospy.set_param(NODE + "/" + name, value)
            e = status.wait(predicate, 10.0, since=n)
            self.assertIsNotNone(e, "no status after setting %s = %r" % (name, value))
            return e

        e1 = window(0.5, 0.9)
        ev = change("kx", 4000, lambda e: e["event"] == "reconfigured" and e["config"]["controller"]["gains"]["kx"] == [4000.0] * 3)
        ta = ev["t"]
        e2 = window(ta + 0.4, ta + 0.8)
        ev = change("controller", "cartesian_id", lambda e: e["event"] == "reconfigured" and e["controller"] == "cartesian_id")
        tb = ev["t"]
        e3 = window(tb + 0.4, tb + 0.8)
        ev = change("controller", "bogus", lambda e: e["event"] == "refused")
        tc = ev["t"]
        self.assertIn("bogus", ev["message"])
        self.assertEqual(ev["controller"], "cartesian_id", "the running controller stays")
        e4 = window(tc + 0.05, tc + 0.45)
        rospy.loginfo("switching_check: E1 %.2f mm (pd, kx 1000), E2 %.2f mm (pd, kx 4000), E3 %.3f mm (id), "
                      "E4 %.3f mm (bogus refused); switches at t = %.3f, %.3f, %.3f s",
                      e1 * 1e3, e2 * 1e3, e3 * 1e3, e4 * 1e3, ta, tb, tc)
        self.assertLess(tc + 0.45, 4.0, "the machine is too slow for the windows to end before the sine does")
        self.assertLess(e2, 0.6 * e1, "a stiffer kx lowers the PD's error")
        self.assertLess(e3, 0.2 * e2, "inverse dynamics tracks better than the PD")
        self.assertLess(e4, 2.0 * e3 + 5e-4, "after the refusal the same controller keeps tracking")
        logged = rosout.wait_until(
            lambda m: any(x.level == Log.ERROR and "bogus" in x.msg for x in m), 5.0)
        self.assertTrue(any(x.level == Log.ERROR and "bogus" in x.msg and x.name == NODE for x in logged),
                        "controller_node logs an error naming `bogus`")
        # No switch after the refusal.
        later = [e for e in status.events if e["event"] == "reconfigured" and e["t"] > tc]
        self.assertFalse(later, "a refused setting must not switch the controller: %s" % later)


if __name__ == "__main__":
    rospy.init_node("switching_check")
    rostest.rosrun("task_space_control", "switching", SwitchingTest)
