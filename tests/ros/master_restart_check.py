#!/usr/bin/python3
"""rostest node for master_restart.test: the master dies and comes back.

On a master of its own (a free port; rostest's master is not touched):

1. sim_node (realtime, 2.1, 9 s, ~stats_file) and controller_node start.
2. At 3 s the master is killed with SIGKILL; at 5 s a new one starts on
   the same port (empty: no registrations, no parameters).
3. What must hold: both nodes stay up and the pair keeps running over the
   connections it has (sim_node ends its 9000 steps and writes its stats:
   the controller answered at least 95 % of the states, through the outage
   and after it, and no answer took a second). How many answers came
   later than the next step is timing, not connectivity: a starting
   rosmaster loads the 2 cores (6.9 % missed commands seen in a CI run
   that otherwise passed), so it is only bounded loosely (25 %).
4. What happens to the graph, checked so the README stays true: after the
   restart the new master lists neither node's publications (rosrust
   registers once, at start, and does not register again).
"""
import json
import os
import signal
import socket
import subprocess
import tempfile
import time
import unittest
import xmlrpc.client

import rospy
import rostest

from tsc_rostest import binary, stop

PKG = "task_space_control"


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def wait_master(uri, timeout=10.0):
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            xmlrpc.client.ServerProxy(uri).getPid("/master_restart_check")
            return True
        except OSError:
            time.sleep(0.1)
    return False


def published_topics(uri):
    code, _, (pubs, _, _) = xmlrpc.client.ServerProxy(uri).getSystemState("/master_restart_check")
    return {t: nodes for t, nodes in pubs}


class MasterRestartTest(unittest.TestCase):
    def test_master_restart(self):
        work = tempfile.mkdtemp(prefix="tsc_master_restart_")
        port = free_port()
        uri = "http://localhost:%d" % port
        env = dict(os.environ, ROS_MASTER_URI=uri, ROS_HOSTNAME="localhost", ROS_HOME=work)
        env.pop("ROS_IP", None)
        procs = []

        def start(name, args):
            log = open(os.path.join(work, name + ".log"), "w")
            p = subprocess.Popen(args, env=env, stdout=log, stderr=subprocess.STDOUT)
            procs.append(p)
            return p

        urdf = rospy.get_param("~urdf")
        urdf_file = os.path.join(work, "ur5.urdf")
        with open(urdf_file, "w") as f:
            f.write(urdf)
        stats = os.path.join(work, "sim.json")
        try:
            master = start("master1", ["rosmaster", "--core", "-p", str(port)])
            self.assertTrue(wait_master(uri), "the private master did not come up")
            ctl = start("controller", [binary("controller_node"), "__name:=controller_node", "_exercise:=2.1",
                                       "_urdf_file:=" + urdf_file])
            time.sleep(1.0)
            sim = start("sim", [binary("sim_node"), "__name:=sim_node", "_exercise:=2.1", "_mode:=realtime",
                                "_min_subscribers:=0", "_duration:=9", "_stats_file:=" + stats, "_urdf_file:=" + urdf_file])
            time.sleep(3.0)
            before = published_topics(uri)
            self.assertIn("/joint_states", before, "sim_node did not register")
            master.send_signal(signal.SIGKILL)
            master.wait(5)
            time.sleep(2.0)
            self.assertIsNone(sim.poll(), "sim_node died with the master")
            self.assertIsNone(ctl.poll(), "controller_node died with the master")
            start("master2", ["rosmaster", "--core", "-p", str(port)])
            self.assertTrue(wait_master(uri), "the second master did not come up")
            time.sleep(2.0)
            after = published_topics(uri)
            self.assertIsNone(ctl.poll(), "controller_node died after the master came back")
            rc = sim.wait(30)
            self.assertEqual(rc, 0, "sim_node did not end its run cleanly")
            with open(stats) as f:
                s = json.load(f)
            c = s["cycles"]
            missed = c["missed_commands"] / max(c["steps"], 1)
            rospy.loginfo("master_restart_check: %d steps, %d missed commands (%.2f %%), latency p50/p99/max %s/%s/%s us; "
                          "topics registered after the restart: %s",
                          s["steps"], c["missed_commands"], 100 * missed, c["latency_p50_us"], c["latency_p99_us"],
                          c["latency_max_us"], sorted(after))
            self.assertEqual(s["steps"], 9000)
            answered = c["answered"] / max(c["steps"], 1)
            self.assertGreaterEqual(answered, 0.95, "the controller stopped answering during or after the outage")
            self.assertLess(c["latency_max_us"], 1e6, "an answer took more than a second: the pair stalled")
            self.assertLess(missed, 0.25, "most commands came too late for their step")
            # rosrust does not register again with a new master.
            self.assertNotIn("/joint_states", after, "sim_node registered again: update the README")
            self.assertNotIn("/command", after, "controller_node registered again: update the README")
        finally:
            stop(*procs)


if __name__ == "__main__":
    rospy.init_node("master_restart_check", anonymous=True)
    rostest.rosrun(PKG, "master_restart", MasterRestartTest)
