#!/usr/bin/python3
"""rostest node: a force on /wrench moves the end effector as offline.

sim_node runs exercise 2.3 with its parameter force switched off
(~ext_force 0,0,0), so the arm rests at p0 under the controller. After
t = 1 s the test publishes a WrenchStamped of (0, 0, 200) N in frame world.
From the step the force starts acting (the first /arrow), the deflection
z - z0 (= -/tracking_error z, the reference being p0) follows the offline
2.3 run's, whose same force starts at step 1000: same sign (up), and the
same values to 1 % of the peak.
"""
import unittest

import rospy
import rostest
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker, MarkerArray

from tsc_rostest import Collector, deflection_vs_offline, stamp_step

SPAN = 1500  # steps compared after the force starts


class WrenchTest(unittest.TestCase):
    def test_wrench(self):
        states = Collector("/joint_states", JointState)
        errors = Collector("/tracking_error", Vector3Stamped)
        arrow = Collector("/arrow", MarkerArray)
        pub = rospy.Publisher("/wrench", WrenchStamped, queue_size=1, latch=True)
        states.wait_until(lambda m: bool(m) and stamp_step(m[-1].header.stamp) >= 1100, 30.0)
        before = [e for e in errors.snapshot()]
        self.assertTrue(before, "no /tracking_error before the force")
        rest = max(abs(e.vector.z) for e in before)
        self.assertLess(rest, 1e-9, "the arm rests at p0 without a force (|e_z| = %g)" % rest)
        self.assertFalse(arrow.snapshot(), "an arrow without a force")

        w = WrenchStamped()
        w.header.frame_id = "world"
        w.wrench.force.z = 200.0
        pub.publish(w)
        arrows = arrow.wait_until(lambda a: any(m.action == Marker.ADD for x in a for m in x.markers), 10.0)
        adds = [m for a in arrows for m in a.markers if m.action == Marker.ADD]
        self.assertTrue(adds, "no /arrow after publishing the wrench")
        k0 = min(stamp_step(m.header.stamp) for m in adds)
        msgs = errors.wait_until(lambda m: bool(m) and stamp_step(m[-1].header.stamp) >= k0 + SPAN, 30.0)
        ros = {stamp_step(e.header.stamp): -e.vector.z for e in msgs}

        worst, compared, final, off_end, peak = deflection_vs_offline(ros, k0, SPAN)
        rospy.loginfo("wrench_check: force from step %d (t = %.3f s); deflection after %.1f s: ROS %.2f mm, "
                      "offline %.2f mm; worst difference %.3g m over %d samples", k0, k0 * 1e-3, SPAN * 1e-3,
                      final * 1e3, off_end * 1e3, worst, compared)
        self.assertGreater(compared, 50)
        self.assertGreater(final, 0.01, "200 N up lifts the end effector")
        self.assertGreater(off_end, 0.01)
        self.assertLess(worst, 0.01 * peak, "ROS and offline deflections differ by more than 1 % of the peak")


if __name__ == "__main__":
    rospy.init_node("wrench_check")
    rostest.rosrun("task_space_control", "wrench", WrenchTest)
