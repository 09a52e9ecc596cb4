#!/usr/bin/python3
"""rostest node for panda_launch.test: what launch/panda.launch sets up.

* /joint_states (sim_node) names the Panda's 7 arm joints, in order (the
  fingers locked by the preset are not joints of the model);
* /display_joint_states (joint_state_publisher) adds the two fingers at 0,
  and robot_state_publisher publishes the fingers' links on /tf;
* /tf_static has world = panda_link0 (scripts/world_frame.py);
* /robot_description's mesh URIs name example_robot_descriptions;
* controller_node tracks the lab's sine: |p_des - p| on /tracking_error
  below 2 mm for 1 s < t < 4 s (the offline run: under 1 mm).
"""
import math
import unittest

import rospy
import rostest
from geometry_msgs.msg import Vector3Stamped
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage

from tsc_rostest import Collector

ARM = ["panda_joint%d" % i for i in range(1, 8)]
FINGERS = ["panda_finger_joint1", "panda_finger_joint2"]


class PandaLaunchTest(unittest.TestCase):
    def test_panda_launch(self):
        timeout = float(rospy.get_param("~timeout", 30.0))
        states = Collector("/joint_states", JointState)
        display = Collector("/display_joint_states", JointState)
        tf = Collector("/tf", TFMessage)
        tf_static = Collector("/tf_static", TFMessage)
        errors = Collector("/tracking_error", Vector3Stamped)

        msgs = states.wait_until(lambda m: len(m) >= 10, timeout)
        self.assertGreaterEqual(len(msgs), 10, "no /joint_states")
        for m in msgs:
            self.assertEqual(list(m.name), ARM)
            self.assertEqual(len(m.position), 7)

        shown = display.wait_until(lambda m: any(FINGERS[0] in x.name for x in m), timeout)
        full = [x for x in shown if FINGERS[0] in x.name]
        self.assertTrue(full, "no /display_joint_states with the fingers")
        d = dict(zip(full[-1].name, full[-1].position))
        self.assertEqual(sorted(d), sorted(ARM + FINGERS))
        self.assertEqual((d[FINGERS[0]], d[FINGERS[1]]), (0.0, 0.0))

        def children(col):
            return {t.child_frame_id: t for m in col.snapshot() for t in m.transforms}

        tf.wait_until(lambda m: any(t.child_frame_id == "panda_leftfinger" for x in m for t in x.transforms), timeout)
        self.assertIn("panda_leftfinger", children(tf))
        tf_static.wait_until(lambda m: any(t.child_frame_id == "panda_link0" for x in m for t in x.transforms), timeout)
        w = children(tf_static).get("panda_link0")
        self.assertIsNotNone(w, "no world -> panda_link0 on /tf_static")
        self.assertEqual(w.header.frame_id, "world")

        desc = rospy.get_param("/robot_description")
        self.assertIn("package://example_robot_descriptions/robots/panda_description/meshes/", desc)
        self.assertNotIn("package://example-robot-data/", desc)

        def late(m):
            return m and m[-1].header.stamp.to_sec() >= 4.0

        e = errors.wait_until(late, timeout + 10.0)
        window = [x for x in e if 1.0 < x.header.stamp.to_sec() < 4.0]
        self.assertGreater(len(window), 100, "too few /tracking_error messages in 1 s < t < 4 s: %d" % len(window))
        worst = max(math.sqrt(x.vector.x ** 2 + x.vector.y ** 2 + x.vector.z ** 2) for x in window)
        rospy.loginfo("panda_launch_check: %d joint states, worst |e| on 1-4 s %.3f mm over %d messages",
                      len(msgs), worst * 1e3, len(window))
        self.assertLess(worst, 2e-3)
        for c in (states, display, tf, tf_static, errors):
            c.close()


if __name__ == "__main__":
    rospy.init_node("panda_launch_check")
    rostest.rosrun("task_space_control", "panda_launch", PandaLaunchTest)
