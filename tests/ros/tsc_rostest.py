"""Helpers shared by the rostest nodes of tests/ros (imported, not run).

* Collector: keeps the messages of a topic (with their arrival times).
* binary(), cli(): a binary (node or CLI) of the build under test.
* offline_run(): the offline runner's log of an exercise, as columns.
* fk(): the controlled frame's position at q, from `task_space_control
  dynamics` (the library's forward kinematics).
* stamp_step(): the simulation step a stamp stands for (stamps are
  step * dt in whole nanoseconds).
* tcpros_header(), read_tcpros_header(), read_exact(): TCPROS on a raw
  socket, written from the protocol, for the transport tests.
"""
import csv
import json
import os
import shutil
import struct
import subprocess
import tempfile
import threading
import time

import rospy

JOINT_NAMES = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
]
DT_NS = 1000000  # the lab's dt = 1 ms


class Collector:
    """Keeps every message of `topic` with its arrival time (wall clock)."""

    def __init__(self, topic, msg_type):
        self.topic = topic
        self.msgs = []
        self.arrivals = []
        self.lock = threading.Lock()
        self.cond = threading.Condition(self.lock)
        self.sub = rospy.Subscriber(topic, msg_type, self.callback, queue_size=None)

    def callback(self, msg):
        with self.cond:
            self.msgs.append(msg)
            self.arrivals.append(time.time())
            self.cond.notify_all()

    def snapshot(self):
        with self.lock:
            return list(self.msgs)

    def wait_until(self, predicate, timeout):
        """Waits until predicate(messages) is true; returns the messages."""
        deadline = time.time() + timeout
        with self.cond:
            while not predicate(self.msgs):
                left = deadline - time.time()
                if left <= 0 or rospy.is_shutdown():
                    break
                self.cond.wait(min(left, 0.1))
            return list(self.msgs)

    def close(self):
        self.sub.unregister()


def stamp_step(stamp, dt_ns=DT_NS):
    """The step k of a stamp k * dt (None if the stamp is off the grid)."""
    ns = stamp.to_nsec()
    return ns // dt_ns if ns % dt_ns == 0 else None


def binary(name):
    """Path of one of the package's binaries (the CLI or a node) from the
    build under test."""
    for prefix in os.environ.get("CMAKE_PREFIX_PATH", "").split(":"):
        path = os.path.join(prefix, "lib", "task_space_control", name)
        if prefix and os.access(path, os.X_OK):
            return path
    found = shutil.which(name)
    if found:
        return found
    raise RuntimeError("%s not found on CMAKE_PREFIX_PATH/lib/task_space_control or PATH" % name)


def cli():
    """Path of the task_space_control binary built with the nodes."""
    return binary("task_space_control")


def offline_run(exercise, sets=()):
    """Runs `task_space_control run EXERCISE --set ...`; returns the log
    as {column: [float, ...]}. The log holds shortest round-trip decimals,
    so the floats are the runner's values bit for bit."""
    out = tempfile.mkdtemp(prefix="tsc_offline_")
    try:
        cmd = [cli(), "run", exercise, "--out", out, "--quiet"]
        for s in sets:
            cmd += ["--set", s]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, timeout=120)
        with open(os.path.join(out, exercise, "log.csv")) as f:
            rows = list(csv.reader(f))
        header = rows[0]
        cols = {h: [] for h in header}
        for r in rows[1:]:
            for h, v in zip(header, r):
                cols[h].append(float(v))
        return cols
    finally:
        shutil.rmtree(out, ignore_errors=True)


def fk(q):
    """Position of ee_link at q (library forward kinematics, via the CLI)."""
    arg = "--q=" + ",".join(repr(float(x)) for x in q)
    out = subprocess.run([cli(), "dynamics", arg], check=True, stdout=subprocess.PIPE, timeout=30).stdout
    return json.loads(out)["position"]


def rms(values):
    return (sum(v * v for v in values) / len(values)) ** 0.5 if values else float("nan")


def norm(v):
    return sum(x * x for x in v) ** 0.5


def tcpros_header(fields):
    """A TCPROS connection header: length-prefixed key=value fields, the
    whole length-prefixed (little endian u32)."""
    body = b""
    for k, v in fields.items():
        e = ("%s=%s" % (k, v)).encode()
        body += struct.pack("<I", len(e)) + e
    return struct.pack("<I", len(body)) + body


def read_exact(sock, n):
    """Exactly n bytes from `sock` (EOFError if it closes first)."""
    data = b""
    while len(data) < n:
        chunk = sock.recv(n - len(data))
        if not chunk:
            raise EOFError("connection closed after %d of %d bytes" % (len(data), n))
        data += chunk
    return data


def read_tcpros_header(sock):
    """Reads one TCPROS connection header from `sock`: {key: value}."""
    (n,) = struct.unpack("<I", read_exact(sock, 4))
    body = read_exact(sock, n)
    fields, i = {}, 0
    while i < n:
        (m,) = struct.unpack("<I", body[i:i + 4])
        k, _, v = body[i + 4:i + 4 + m].decode().partition("=")
        fields[k] = v
        i += 4 + m
    return fields
