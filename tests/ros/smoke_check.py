#!/usr/bin/python3
"""rostest node for smoke.test: the nodes are up and answer each other.

Checks that /command (sensor_msgs/JointState) arrives from controller_node
carrying the six UR5 joint names in order, six positions and velocities
(the measured state) and six finite efforts (the torques), stamped on the
simulator's 1 ms grid, and that /joint_states and /clock are published.

With ~check_launch true (ur5_launch.test), also checks what launch/ur5.launch
sets up: /robot_description, the nodes' private string parameters, and /tf
from robot_state_publisher.

The lockstep transport (src/ros/tcpros/): the master lists
controller_node as a subscriber of /joint_states and sim_node of /command;
sim_node's lane (the /sim_node/tcpros_lane/joint_states parameter) names
sim_node's slave URI and speaks TCPROS to a client written here from the
protocol (header exchange, framed JointState); a lane client with a wrong
md5sum gets an error header, one sending garbage is dropped, and the nodes
keep answering each other.

Private params: ~messages (how many messages of each topic to wait for,
default 20), ~timeout (seconds per topic, default 20), ~check_launch
(default false).
"""
import math
import socket
import struct
import threading
import unittest

import rosgraph
import rospy
import rostest
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage

from tsc_rostest import JOINT_NAMES, read_exact, read_tcpros_header, tcpros_header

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


class TransportChecks:
    """The lockstep transport, seen from outside (mixed into the tests)."""

    def lane(self):
        lane = rospy.get_param("/sim_node/tcpros_lane/joint_states")
        master = rosgraph.Master("/smoke_check")
        self.assertEqual(lane["uri"], master.lookupNode("/sim_node"), "the lane names sim_node's slave URI")
        return lane["host"], int(lane["port"])

    def request(self, md5=JointState._md5sum):
        return tcpros_header({
            "callerid": "/smoke_check",
            "topic": "/joint_states",
            "md5sum": md5,
            "type": JointState._type,
            "message_definition": JointState._full_text,
            "tcp_nodelay": "1",
        })

    def test_graph(self):
        deadline = rospy.get_time() + 10.0
        while True:
            _, subs, _ = rosgraph.Master("/smoke_check").getSystemState()
            subs = dict(subs)
            ok = "/controller_node" in subs.get("/joint_states", []) and "/sim_node" in subs.get("/command", [])
            if ok or rospy.get_time() > deadline:
                break
            rospy.sleep(0.2)
        self.assertIn("/controller_node", subs.get("/joint_states", []))
        self.assertIn("/sim_node", subs.get("/command", []))

    def test_lane_speaks_tcpros(self):
        host, port = self.lane()
        sock = socket.create_connection((host, port), timeout=10.0)
        try:
            sock.sendall(self.request())
            reply = read_tcpros_header(sock)
            self.assertNotIn("error", reply)
            self.assertEqual(reply["md5sum"], JointState._md5sum)
            self.assertEqual(reply["type"], JointState._type)
            self.assertEqual(reply["callerid"], "/sim_node")
            stamps = []
            for _ in range(5):
                (n,) = struct.unpack("<I", read_exact(sock, 4))
                msg = JointState()
                msg.deserialize(read_exact(sock, n))
                self.assertEqual(list(msg.name), JOINT_NAMES)
                self.assertEqual(len(msg.position), 6)
                stamps.append(msg.header.stamp.to_nsec())
            self.assertEqual(stamps, sorted(stamps))
        finally:
            sock.close()

    def test_lane_refuses_bad_clients(self):
        host, port = self.lane()
        sock = socket.create_connection((host, port), timeout=10.0)
        try:
            sock.sendall(self.request(md5="0123456789abcdef0123456789abcdef"))
            reply = read_tcpros_header(sock)
            self.assertIn("error", reply)
            self.assertIn("md5sum", reply["error"])
        finally:
            sock.close()
        for garbage in (b"\xff\xff\xff\x7f" + b"x" * 64, b"\x08\x00\x00\x00\x10\x00\x00\x00abc"):
            sock = socket.create_connection((host, port), timeout=10.0)
            sock.sendall(garbage)
            sock.close()
        # Still answering each other.
        msgs = Collector("/command", JointState, 20).wait(20.0)
        self.assertEqual(len(msgs), 20, "/command stopped after the bad lane clients")


class SmokeTest(TransportChecks, unittest.TestCase):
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
