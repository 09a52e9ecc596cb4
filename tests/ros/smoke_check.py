#!/usr/bin/python3
"""rostest node for smoke.test: the nodes are up and answer each other.

Checks that /command (sensor_msgs/JointState) arrives from controller_node
carrying the six UR5 joint names in order, six positions and velocities
(the measured state) and six finite efforts (the torques), stamped on the
simulator's 1 ms grid, and that /joint_states and /clock are published.

With ~check_launch true (ur5_launch.test), also checks what launch/ur5.launch
sets up: /robot_description, the nodes' private string parameters, and /tf
from robot_state_publisher.

Private params: ~messages (how many messages of each topic to wait for,
default 20), ~timeout (seconds per topic, default 20), ~check_launch
(default false).
"""
import math
import threading
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage

from tsc_rostest import JOINT_NAMES

PKG = "task_space_control"


class Collector:
    """Keeps the messages of one topic until `wanted` of them arrived."""

    def __init__(self, topic, msg_type, wanted):
        self.msgs = []
        self.wanted = wanted
        self.done = threading.Event()
        self.lock = threading.Lock()
        self.sub = rospy.Subscriber(topic, msg_type, self.callback, queue_size=100)

    def callback(self, msg):
        with self.lock:
            if len(self.msgs) < self.wanted:
                self.msgs.append(msg)
            if len(self.msgs) >= self.wanted:
                self.done.set()

    def wait(self, timeout):
        self.done.wait(timeout)
        self.sub.unregister()
        with self.lock:
            return list(self.msgs)


class SmokeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.wanted = int(rospy.get_param("~messages", 20))
        cls.timeout = float(rospy.get_param("~timeout", 20.0))

    def collect(self, topic, msg_type):
        msgs = Collector(topic, msg_type, self.wanted).wait(self.timeout)
        self.assertEqual(
            len(msgs), self.wanted,
            "%d of %d %s messages within %.0f s" % (len(msgs), self.wanted, topic, self.timeout))
        return msgs

    def test_command(self):
        for msg in self.collect("/command", JointState):
            self.assertEqual(list(msg.name), JOINT_NAMES)
            self.assertEqual(len(msg.position), 6)
            self.assertEqual(len(msg.velocity), 6)
            self.assertEqual(len(msg.effort), 6)
            self.assertTrue(all(math.isfinite(x) for x in msg.effort), list(msg.effort))
            self.assertEqual(msg.header.stamp.to_nsec() % 1000000, 0, "stamp on the 1 ms grid")

    def test_joint_states(self):
        for msg in self.collect("/joint_states", JointState):
            self.assertEqual(list(msg.name), JOINT_NAMES)
            self.assertEqual(len(msg.position), 6)

    def test_clock(self):
        msgs = self.collect("/clock", Clock)
        stamps = [m.clock.to_sec() for m in msgs]
        self.assertEqual(stamps, sorted(stamps), "/clock went backwards")
        self.assertGreater(stamps[-1], stamps[0], "/clock did not advance")


class LaunchTest(SmokeTest):
    """SmokeTest plus what launch/ur5.launch sets up."""

    def test_launch_params(self):
        self.assertIn("<robot", rospy.get_param("/robot_description"))
        for node, names in (("sim_node", ("exercise", "mode")), ("controller_node", ("exercise", "controller", "mode"))):
            for name in names:
                value = rospy.get_param("/%s/%s" % (node, name))
                self.assertIsInstance(value, str, "/%s/%s" % (node, name))
        self.assertEqual(rospy.get_param("/controller_node/exercise"), "2.1")
        self.assertEqual(rospy.get_param("/controller_node/sim"), "standalone")

    def test_tf(self):
        frames = set()
        for msg in self.collect("/tf", TFMessage):
            frames.update(t.child_frame_id for t in msg.transforms)
        self.assertIn("wrist_3_link", frames)


if __name__ == "__main__":
    rospy.init_node("smoke_check", anonymous=True)
    if rospy.get_param("~check_launch", False):
        rostest.rosrun(PKG, "ur5_launch", LaunchTest)
    else:
        rostest.rosrun(PKG, "smoke", SmokeTest)
