#!/usr/bin/python3
"""rostest node: a PoseStamped on ~target moves the reference smoothly.

controller_node simulates exercise 2.3 in-process without its force (the
arm rests at p0). At t >= 0.5 s the test sends p0 + (0, 0, 0.1) m (zero
quaternion: keep the orientation). The desired marker on /ee_ref rises
without jumps and reaches the target after ~target_duration (0.5 s), and
the end effector follows it (error below 2 mm 0.5 s later). A target in
another frame is refused with a warning and changes nothing.
"""
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped, Vector3Stamped
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import JointState
from visualization_msgs.msg import MarkerArray

from tsc_rostest import Collector, fk, norm, rms

Q0 = [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
TARGET = "/controller_node/target"


def desired(arrays):
    out = []
    for a in arrays:
        for m in a.markers:
            if m.id == 1:
                out.append((m.header.stamp.to_sec(), [m.pose.position.x, m.pose.position.y, m.pose.position.z]))
    return out


class TargetTest(unittest.TestCase):
    def test_target(self):
        states = Collector("/joint_states", JointState)
        ee = Collector("/ee_ref", MarkerArray)
        errors = Collector("/tracking_error", Vector3Stamped)
        rosout = Collector("/rosout", Log)
        pub = rospy.Publisher(TARGET, PoseStamped, queue_size=1)
        deadline = rospy.Time.now() + rospy.Duration(10.0)
        while pub.get_num_connections() < 1 and rospy.Time.now() < deadline:
            rospy.sleep(0.01)
        errors.wait_until(lambda m: bool(m) and m[-1].header.stamp.to_sec() >= 0.5, 20.0)
        p0 = fk(Q0)
        goal = [p0[0], p0[1], p0[2] + 0.1]
        msg = PoseStamped()
        msg.header.frame_id = "world"
        msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = goal
        pub.publish(msg)
        t_sent = errors.snapshot()[-1].header.stamp.to_sec()

        def reached(arrays):
            d = desired(arrays)
            return bool(d) and norm([a - b for a, b in zip(d[-1][1], goal)]) < 1e-9
        arrays = ee.wait_until(reached, 10.0)
        self.assertTrue(reached(arrays), "the desired position did not reach the target")
        path = desired(arrays)
        t_reach = next(t for t, p in path if norm([a - b for a, b in zip(p, goal)]) < 1e-9)
        rospy.loginfo("target_check: sent at t ~ %.3f s, desired at the target from t = %.3f s", t_sent, t_reach)
        self.assertGreater(t_reach - t_sent, 0.3, "the move takes about ~target_duration")
        zs = [p[2] for t, p in path]
        steps = [b - a for a, b in zip(zs, zs[1:])]
        self.assertGreaterEqual(min(steps), -1e-12, "the desired z rises monotonically")
        self.assertLess(max(steps), 0.02, "no jump in the desired position")

        settle = errors.wait_until(lambda m: m[-1].header.stamp.to_sec() >= t_reach + 0.8, 10.0)
        late = [norm((e.vector.x, e.vector.y, e.vector.z)) for e in settle if e.header.stamp.to_sec() >= t_reach + 0.5]
        self.assertTrue(late)
        rospy.loginfo("target_check: RMS error %.3f mm after the move", rms(late) * 1e3)
        self.assertLess(max(late), 2e-3, "the end effector follows to the target")

        bad = PoseStamped()
        bad.header.frame_id = "tool0"
        pub.publish(bad)
        logged = rosout.wait_until(lambda m: any(x.level == Log.WARN and "target" in x.msg for x in m), 5.0)
        self.assertTrue(any(x.level == Log.WARN and "target" in x.msg and "tool0" in x.msg for x in logged))
        n = len(ee.snapshot())
        later = desired(ee.wait_until(lambda a: len(a) > n + 5, 5.0)[n:])
        self.assertTrue(later)
        for t, p in later:
            self.assertLess(norm([a - b for a, b in zip(p, goal)]), 1e-9, "a refused target changes nothing")
        states.close()


if __name__ == "__main__":
    rospy.init_node("target_check")
    rostest.rosrun("task_space_control", "target", TargetTest)
