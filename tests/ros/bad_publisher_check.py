#!/usr/bin/python3
"""rostest node for bad_publisher.test: broken bytes on /joint_states.

The test is a TCPROS publisher written from the protocol: an XML-RPC slave
that answers requestTopic, registered with the master as the publisher of
/joint_states, and a TCP server that does the header exchange and then
sends, as framed messages:

* a JointState whose position count is 0xFFFFFFFF (a decoder that reserves
  capacity from the count would ask for 32 GB and abort the process);
* one whose name count is 0xFFFFFFFF;
* a good JointState cut short by 10 bytes;
* a good JointState with 3 bytes after its last field;
* then a good JointState, stamped 0.9 s.

controller_node must answer none of the bad ones, answer the good one (a
/command stamped 0.9 s, six finite torques) and still be running.
"""
import math
import socket
import struct
import threading
import unittest
from io import BytesIO
from xmlrpc.server import SimpleXMLRPCServer

import rosgraph
import rospy
import rostest
from sensor_msgs.msg import JointState

from tsc_rostest import JOINT_NAMES, Collector, read_exact, tcpros_header

PKG = "task_space_control"
CALLER = "/broken_joint_state_publisher"
Q = [0.05, -0.95, 1.1, 0.45, 0.1, 0.55]
V = [0.0] * 6


def serialized(stamp):
    m = JointState()
    m.header.stamp = rospy.Time(stamp)
    m.name = JOINT_NAMES
    m.position = Q
    m.velocity = V
    buf = BytesIO()
    m.serialize(buf)
    return buf.getvalue()


def frame(payload):
    return struct.pack("<I", len(payload)) + payload


def huge_position_count(stamp):
    b = bytearray(serialized(stamp))
    # header (12) + frame_id (4 + 0), then name: count + strings
    at = 16
    (n,) = struct.unpack_from("<I", b, at)
    at += 4
    for _ in range(n):
        (k,) = struct.unpack_from("<I", b, at)
        at += 4 + k
    struct.pack_into("<I", b, at, 0xFFFFFFFF)
    return bytes(b)


def huge_name_count(stamp):
    b = bytearray(serialized(stamp))
    struct.pack_into("<I", b, 16, 0xFFFFFFFF)
    return bytes(b)


class BadPublisher:
    """Registers as the publisher of /joint_states; sends `frames` to each
    subscriber that connects."""

    def __init__(self, frames):
        self.frames = frames
        self.connected = threading.Event()
        self.tcp = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.tcp.bind(("127.0.0.1", 0))
        self.tcp.listen(4)
        self.rpc = SimpleXMLRPCServer(("127.0.0.1", 0), logRequests=False, allow_none=True)
        self.rpc.register_function(self.request_topic, "requestTopic")
        self.rpc.register_function(lambda *a: [1, "", 0], "publisherUpdate")
        self.rpc.register_function(lambda *a: [1, "", 0], "paramUpdate")
        self.rpc.register_function(lambda *a: [1, "", 0], "shutdown")
        self.rpc.register_function(lambda *a: [1, "", 0], "getPid")
        self.uri = "http://127.0.0.1:%d/" % self.rpc.server_address[1]
        threading.Thread(target=self.rpc.serve_forever, daemon=True).start()
        threading.Thread(target=self.serve, daemon=True).start()
        self.master = rosgraph.Master(CALLER)
        self.master.registerPublisher("/joint_states", "sensor_msgs/JointState", self.uri)

    def request_topic(self, caller_id, topic, protocols):
        return [1, "", ["TCPROS", "127.0.0.1", self.tcp.getsockname()[1]]]

    def serve(self):
        while True:
            conn, _ = self.tcp.accept()
            threading.Thread(target=self.handle, args=(conn,), daemon=True).start()

    def handle(self, conn):
        (n,) = struct.unpack("<I", read_exact(conn, 4))
        read_exact(conn, n)
        conn.sendall(tcpros_header({
            "callerid": CALLER,
            "topic": "/joint_states",
            "md5sum": JointState._md5sum,
            "type": JointState._type,
            "message_definition": JointState._full_text,
            "latching": "0",
        }))
        self.connected.set()
        for f in self.frames:
            conn.sendall(f)
            rospy.sleep(0.2)
        rospy.sleep(30.0)

    def close(self):
        try:
            self.master.unregisterPublisher("/joint_states", self.uri)
        except Exception:  # the master may be gone already
            pass


class BadPublisherTest(unittest.TestCase):
    def test_bad_bytes(self):
        commands = Collector("/command", JointState)
        good = serialized(0.9)
        frames = [
            frame(huge_position_count(0.5)),
            frame(huge_name_count(0.6)),
            frame(serialized(0.7)[:-10]),
            frame(serialized(0.8) + b"\x00\x01\x02"),
            frame(good),
        ]
        pub = BadPublisher(frames)
        try:
            self.assertTrue(pub.connected.wait(20.0), "controller_node did not connect to the publisher")
            msgs = commands.wait_until(lambda c: any(abs(x.header.stamp.to_sec() - 0.9) < 1e-9 for x in c), 20.0)
            stamps = sorted(round(x.header.stamp.to_sec(), 3) for x in msgs)
            self.assertEqual(stamps, [0.9], "answered: %s" % stamps)
            answer = [x for x in msgs if abs(x.header.stamp.to_sec() - 0.9) < 1e-9][0]
            self.assertEqual(list(answer.name), JOINT_NAMES)
            self.assertEqual(len(answer.effort), 6)
            self.assertTrue(all(math.isfinite(t) for t in answer.effort), list(answer.effort))
            self.assertTrue(rosgraph.Master(CALLER).lookupNode("/controller_node"), "controller_node is gone")
        finally:
            pub.close()


if __name__ == "__main__":
    rospy.init_node("bad_publisher_check", anonymous=True)
    rostest.rosrun(PKG, "bad_publisher", BadPublisherTest)
