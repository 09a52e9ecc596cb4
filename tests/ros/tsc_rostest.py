"""Helpers shared by the rostest nodes of tests/ros (imported, not run).

* Collector: keeps the messages of a topic (with their arrival times).
* Status: keeps a node's ~status events (JSON on std_msgs/String).
* command_problems(): /command messages of a node that hold a non-finite
  value or a torque beyond the UR5's URDF efforts.
* binary(), cli(): a binary (node or CLI) of the build under test.
* stop(): ends processes a test started (SIGINT, then SIGKILL).
* offline_run(): the offline runner's log of an exercise, as columns;
  offline_example(): the same of an example run with --csv.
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
# The UR5's <limit effort> (N·m), joint 1 first.
EFFORT_LIMITS = [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]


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


class Status:
    """Keeps every event published on `topic` (a node's ~status: JSON in a
    std_msgs/String)."""

    def __init__(self, topic):
        from std_msgs.msg import String
        self.events = []
        self.cond = threading.Condition()
        self.sub = rospy.Subscriber(topic, String, self.callback, queue_size=None)

    def callback(self, msg):
        with self.cond:
            self.events.append(json.loads(msg.data))
            self.cond.notify_all()

    def wait(self, predicate, timeout, since=0):
        """The first event from index `since` on with predicate(event)
        true, waiting up to `timeout` s; None if none came."""
        deadline = time.time() + timeout
        with self.cond:
            while True:
                for e in self.events[since:]:
                    if predicate(e):
                        return e
                left = deadline - time.time()
                if left <= 0 or rospy.is_shutdown():
                    return None
                self.cond.wait(min(left, 0.1))

    def last(self):
        with self.cond:
            return self.events[-1] if self.events else None


def command_problems(msgs, node="/controller_node", limits=EFFORT_LIMITS, slack=1e-9):
    """The /command messages sent by `node` whose position, velocity or
    effort holds a non-finite value, or whose effort exceeds `limits`."""
    import math
    bad = []
    for m in msgs:
        if m._connection_header.get("callerid") != node:
            continue
        values = list(m.position) + list(m.velocity) + list(m.effort)
        if not all(math.isfinite(x) for x in values):
            bad.append(("non-finite", m.header.stamp.to_sec(), values))
        elif limits is not None and any(abs(t) > lim + slack for t, lim in zip(m.effort, limits)):
            bad.append(("beyond the limits", m.header.stamp.to_sec(), list(m.effort)))
    return bad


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


def stop(*procs):
    """Ends each process still running (None skipped), newest first:
    SIGINT, and SIGKILL if it is not gone within 5 s."""
    import signal
    for p in reversed(procs):
        if p is not None and p.poll() is None:
            p.send_signal(signal.SIGINT)
            try:
                p.wait(5)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(5)


def cli():
    """Path of the task_space_control binary built with the nodes."""
    return binary("task_space_control")


def offline_run(exercise, sets=()):
    """Runs `task_space_control run EXERCISE --set ...` (EXERCISE a preset
    name or a YAML file); returns the log as {column: [float, ...]}. The log
    holds shortest round-trip decimals, so the floats are the runner's
    values bit for bit."""
    out = tempfile.mkdtemp(prefix="tsc_offline_")
    try:
        cmd = [cli(), "run", exercise, "--out", out, "--quiet"]
        for s in sets:
            cmd += ["--set", s]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, timeout=120)
        return read_log(os.path.join(out, os.listdir(out)[0], "log.csv"))
    finally:
        shutil.rmtree(out, ignore_errors=True)


def offline_example(example, args=()):
    """Runs the offline example EXAMPLE (a binary of the build under test,
    linked by scripts/build_ros.sh) with ARGS and `--csv FILE`; returns the
    log it wrote, as offline_run() does."""
    out = tempfile.mkdtemp(prefix="tsc_example_")
    try:
        path = os.path.join(out, "log.csv")
        subprocess.run([binary(example)] + list(args) + ["--csv", path], check=True, stdout=subprocess.DEVNULL, timeout=120)
        return read_log(path)
    finally:
        shutil.rmtree(out, ignore_errors=True)


def deflection_vs_offline(ros, k0, span, sets=()):
    """The z deflection of a ROS run of 2.3 (`ros`: step -> -e_z, the force
    from step k0 on) against the offline 2.3, whose force starts at step
    1000, over `span` steps: (worst difference, samples compared, the ROS
    deflection at the end, the offline one there, the offline peak)."""
    log = offline_run("2.3", ["duration=%r" % ((1000 + span + 1) * 1e-3)] + list(sets))
    off = [z - zd for z, zd in zip(log["z"], log["z_des"])]
    peak = max(abs(x) for x in off[1000:])
    worst, compared = 0.0, 0
    for k, dz in ros.items():
        j = k - k0
        if 0 <= j <= span:
            worst = max(worst, abs(dz - off[1000 + j]))
            compared += 1
    final = ros[max(k for k in ros if k - k0 <= span)]
    return worst, compared, final, off[1000 + span], peak


def read_log(path):
    """A log.csv as {column: [float, ...]}."""
    with open(path) as f:
        rows = list(csv.reader(f))
    header = rows[0]
    cols = {h: [] for h in header}
    for r in rows[1:]:
        for h, v in zip(header, r):
            cols[h].append(float(v))
    return cols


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
