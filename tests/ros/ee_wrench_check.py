#!/usr/bin/python3
"""rostest node: /ee_wrench of exercise 2.4 (press on a table) on ROS.

sim_node (MuJoCo, the preset's table) and controller_node run 2.4 in
lockstep. Checks:

* the claim (docs/mujoco.md): at rest the normal force F_z on /ee_wrench
  equals K_z (z - z_des), K_z = 1000 N/m the preset's, z where the end
  effector rests (the forward kinematics of /joint_states at rest, through
  the CLI) and z_des the reference (the offline run's), within 3 %;
* /ee_wrench stamped k (the sensor's reading in the step that led to state
  k) equals row k-1 of the offline run's fx_contact .. tz_contact, bit for
  bit, in frame world;
* /scene holds the table as a CUBE of the preset's size, and
  /ee_wrench_arrow draws the contact force.

Private params: ~steps (3000), ~timeout (s, 60).
"""
import unittest

import rospy
import rostest
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker, MarkerArray

from tsc_rostest import Collector, fk, offline_run, stamp_step

KZ = 1000.0  # the preset's K_z (N/m)
COLUMNS = ["fx_contact", "fy_contact", "fz_contact", "tx_contact", "ty_contact", "tz_contact"]


class EeWrenchTest(unittest.TestCase):
    def test_ee_wrench_at_rest_matches_the_claim(self):
        steps = int(rospy.get_param("~steps", 3000))
        timeout = float(rospy.get_param("~timeout", 60.0))
        wrenches = Collector("/ee_wrench", WrenchStamped)
        states = Collector("/joint_states", JointState)
        scene = Collector("/scene", MarkerArray)
        arrows = Collector("/ee_wrench_arrow", MarkerArray)

        def done(msgs):
            return bool(msgs) and stamp_step(msgs[-1].header.stamp) is not None and stamp_step(msgs[-1].header.stamp) >= steps

        msgs = wrenches.wait_until(done, timeout)
        self.assertTrue(done(msgs), "/ee_wrench did not reach step %d within %.0f s" % (steps, timeout))
        by_step = {stamp_step(m.header.stamp): m for m in msgs}
        for m in msgs:
            self.assertEqual(m.header.frame_id, "world")

        log = offline_run("2.4", ["duration=%r" % (steps * 1e-3)])
        compared, exact = 0, True
        for k in range(1, steps + 1):
            m = by_step.get(k)
            if m is None:
                continue
            w = m.wrench
            ros = [w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z]
            off = [log[c][k - 1] for c in COLUMNS]
            exact = exact and ros == off
            self.assertEqual(ros, off, "step %d: /ee_wrench %r, offline %r" % (k, ros, off))
            compared += 1
        # The first ones may go out before this node's /ee_wrench connection
        # is up (sim_node waits for the /joint_states subscribers only).
        self.assertGreater(compared, steps // 2, "only %d of %d wrenches arrived" % (compared, steps))
        missing = [k for k in range(steps - 499, steps + 1) if k not in by_step]
        self.assertFalse(missing, "%d wrenches of the last 0.5 s missing" % len(missing))

        # At rest: the last 0.5 s.
        rest = [by_step[k].wrench.force.z for k in range(steps - 499, steps + 1) if k in by_step]
        fz = sum(rest) / len(rest)
        last = {stamp_step(s.header.stamp): s for s in states.snapshot()}[steps]
        z = fk(last.position)[2]
        z_des = log["z_des"][-1]
        claim = KZ * (z - z_des)
        rel = abs(fz - claim) / claim
        rospy.loginfo("ee_wrench_check: %d wrenches equal offline: %s; at rest F_z %.4f N, K_z (z - z_des) = %.4f N "
                      "(z %.6f m, z_des %.6f m): %.3f %%", compared, exact, fz, claim, z, z_des, rel * 100)
        self.assertGreater(fz, 30.0, "the tool presses on the table")
        self.assertLessEqual(rel, 0.03, "F_z %g N vs K_z (z - z_des) %g N" % (fz, claim))

        boxes = [m for a in scene.wait_until(bool, 5.0) for m in a.markers]
        self.assertEqual([(m.ns, m.type) for m in boxes], [("scene", Marker.CUBE)])
        self.assertEqual((boxes[0].scale.x, boxes[0].scale.y, boxes[0].scale.z), (0.4, 0.4, 0.04))
        self.assertAlmostEqual(boxes[0].pose.position.z, 0.28)
        drawn = [m for a in arrows.snapshot() for m in a.markers if m.action == Marker.ADD]
        self.assertTrue(drawn, "no contact force on /ee_wrench_arrow")
        self.assertEqual(drawn[-1].type, Marker.ARROW)
        self.assertGreater(drawn[-1].points[1].z, drawn[-1].points[0].z, "the force on the tool points up")


if __name__ == "__main__":
    rospy.init_node("ee_wrench_check")
    rostest.rosrun("task_space_control", "ee_wrench", EeWrenchTest)
