#!/usr/bin/python3
"""rostest node: /ee_ref and /arrow carry what they should.

Exercise 2.3 (constant reference at p0 = FK(q0), 200 N up for t > 1 s) in
lockstep:

* /ee_ref: frame world, the actual position (red sphere, id 0) equals the
  library's FK of the joint state with the same stamp, the desired one
  (blue, id 1) equals FK(q0); /tracking_error = desired - actual.
* /arrow: green ARROWs in frame world, none stamped before the force acts
  (the first step with t > 1 s is step 1000: t = 1 + 7e-16 s, stamp 1.000 s),
  from the end effector to p + F/100.
"""
import unittest

import rospy
import rostest
from geometry_msgs.msg import Vector3Stamped
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker, MarkerArray

from tsc_rostest import Collector, fk, stamp_step

Q0 = [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
STEPS = 2000


def close(a, b, tol=1e-9):
    return all(abs(x - y) <= tol for x, y in zip(a, b))


class MarkersTest(unittest.TestCase):
    def test_markers(self):
        states = Collector("/joint_states", JointState)
        ee = Collector("/ee_ref", MarkerArray)
        arrow = Collector("/arrow", MarkerArray)
        errors = Collector("/tracking_error", Vector3Stamped)
        msgs = states.wait_until(lambda m: bool(m) and stamp_step(m[-1].header.stamp) >= STEPS, 40.0)
        self.assertTrue(msgs and stamp_step(msgs[-1].header.stamp) >= STEPS, "the run did not finish")
        rospy.sleep(0.5)
        q_at = {m.header.stamp.to_nsec(): list(m.position) for m in msgs}
        p0 = fk(Q0)

        arrays = ee.snapshot()
        self.assertGreater(len(arrays), 3, "too few /ee_ref arrays")
        checked = 0
        for a in arrays[:: max(1, len(arrays) // 5)]:
            by_id = {m.id: m for m in a.markers}
            self.assertEqual(sorted(by_id), [0, 1], "a position task draws actual and desired")
            for m in a.markers:
                self.assertEqual(m.header.frame_id, "world")
                self.assertEqual(m.type, Marker.SPHERE)
            actual, desired = by_id[0], by_id[1]
            self.assertEqual((actual.color.r, actual.color.b), (1.0, 0.0), "actual is red")
            self.assertEqual((desired.color.r, desired.color.b), (0.0, 1.0), "desired is blue")
            q = q_at[actual.header.stamp.to_nsec()]
            pa = [actual.pose.position.x, actual.pose.position.y, actual.pose.position.z]
            pd = [desired.pose.position.x, desired.pose.position.y, desired.pose.position.z]
            self.assertTrue(close(pa, fk(q)), "actual %s vs FK %s" % (pa, fk(q)))
            self.assertTrue(close(pd, p0), "desired %s vs p0 %s" % (pd, p0))
            checked += 1
        self.assertGreater(checked, 2)

        errs = errors.snapshot()
        self.assertTrue(errs, "no /tracking_error")
        for e in errs[:: max(1, len(errs) // 4)]:
            q = q_at[e.header.stamp.to_nsec()]
            expected = [a - b for a, b in zip(p0, fk(q))]
            got = [e.vector.x, e.vector.y, e.vector.z]
            self.assertTrue(close(got, expected, 1e-9), "error %s vs p0 - FK %s" % (got, expected))

        arrows = arrow.snapshot()
        adds = [m for a in arrows for m in a.markers if m.action == Marker.ADD]
        self.assertTrue(adds, "no arrow while the force is on")
        first = min(stamp_step(m.header.stamp) for m in adds)
        self.assertGreaterEqual(first, 1000, "an arrow before the force acts (step %d)" % first)
        rospy.loginfo("markers_check: %d /ee_ref arrays, %d arrows, the first at step %d", len(arrays), len(adds), first)
        for m in adds[:5]:
            self.assertEqual(m.type, Marker.ARROW)
            self.assertEqual(m.header.frame_id, "world")
            self.assertEqual((m.color.g, m.color.a), (1.0, 1.0))
            start = [m.points[0].x, m.points[0].y, m.points[0].z]
            end = [m.points[1].x, m.points[1].y, m.points[1].z]
            self.assertTrue(close(start, fk(q_at[m.header.stamp.to_nsec()])))
            self.assertTrue(close([e - s for e, s in zip(end, start)], [0.0, 0.0, 2.0], 1e-9), "F/100 = (0, 0, 2)")


if __name__ == "__main__":
    rospy.init_node("markers_check")
    rostest.rosrun("task_space_control", "markers", MarkersTest)
