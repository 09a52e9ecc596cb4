#!/usr/bin/python3
"""rostest node for master_restart.test: the master dies and comes back.

On a master of its own (a free port; rostest's master is not touched), once
with the realtime pair and once in lockstep:

1. controller_node and sim_node (2.1) start; `rosparam set
   /controller_node/kx [400, 400, 400]` changes the gains (dynparam get shows
   them in force).
2. Lockstep only: the master is stopped (SIGSTOP) for 3 s, then goes on;
   both nodes say it stopped answering and that the same process is back,
   and every registration is still there.
   Then the master is killed with SIGKILL; 2 s later a new one starts on
   the same port (empty: no registrations, no parameters).
3. Within 1 s of the new master's first answer both nodes are registered
   with it again: sim_node's /joint_states, controller_node's /command and
   ~set_parameters, the lanes' subscriptions (/command by sim_node,
   /joint_states by controller_node). Then, as a user would, with commands
   started after the restart: `rostopic echo -n 1 /joint_states` receives,
   `rosparam get /controller_node/kx` shows 400, `dynparam get
   /controller_node` answers with kx_x 400, `rostopic echo /diagnostics`
   shows a master status that is OK with one new master seen.
4. Realtime only: registrations under the nodes' names that they do not
   have (a publication of sim_node, a service of controller_node, put on
   the new master by this test) are removed, the logs saying so; then the
   new master is killed for good, and both nodes run on, saying so in
   their logs and on /diagnostics (a `rostopic echo` started before).
5. The pair never stopped: sim_node ends its run and writes its stats.
   Realtime: the controller answered at least 95 % of the states, no answer
   took a second (how many came later than the next step is timing, not
   connectivity: the rosmaster, rostopic, rosparam and dynparam this test
   starts during the 18 s load the 2 cores, so it is only bounded loosely:
   fewer than half, against 1.6 % on a quiet machine, 6 % with
   scripts/test.sh's idle-class builds beside and 25.7 % on a noisy CI
   machine; a controller whose every answer came a step late would be
   caught). Lockstep: every step done, none waited a second, the run took
   its simulated time at real_time_factor 1 (+ 3 s). The runs last long
   enough (18 s, 22 s) for every check to find the nodes still running.
"""
import ast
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
import yaml

from tsc_rostest import binary, stop

PKG = "task_space_control"
ID = "/master_restart_check"
GAINS = [400.0, 400.0, 400.0]
DYNPARAM = ["/usr/bin/python3", "/usr/lib/dynamic_reconfigure/dynparam"]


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
            xmlrpc.client.ServerProxy(uri).getPid(ID)
            return True
        except OSError:
            time.sleep(0.02)
    return False


def system_state(uri):
    """(publishers, subscribers, services), each {name: [nodes]}."""
    code, _, state = xmlrpc.client.ServerProxy(uri).getSystemState(ID)
    return tuple({name: nodes for name, nodes in part} for part in state)


def registered(uri):
    """The registrations this test waits for, as (kind, name, node) found."""
    try:
        pubs, subs, srvs = system_state(uri)
    except OSError:
        return set()
    found = set()
    for kind, part, name, node in (
        ("pub", pubs, "/joint_states", "/sim_node"),
        ("pub", pubs, "/command", "/controller_node"),
        ("sub", subs, "/command", "/sim_node"),
        ("sub", subs, "/joint_states", "/controller_node"),
        ("srv", srvs, "/controller_node/set_parameters", "/controller_node"),
        ("srv", srvs, "/sim_node/set_parameters", "/sim_node"),
    ):
        if node in part.get(name, []):
            found.add((kind, name, node))
    return found


ALL = 6


def text(path):
    with open(path) as f:
        return f.read()


class MasterRestartTest(unittest.TestCase):
    def run_pair(self, mode):
        work = tempfile.mkdtemp(prefix="tsc_master_restart_%s_" % mode)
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

        def tool(args, timeout=20):
            r = subprocess.run(args, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True,
                               timeout=timeout)
            return r.returncode, r.stdout

        def dynparam_kx():
            code, out = tool(DYNPARAM + ["get", "/controller_node"], timeout=30)
            self.assertEqual(code, 0, "dynparam get /controller_node: " + out)
            got = ast.literal_eval(out.strip().splitlines()[-1])
            return [got["kx_%s" % a] for a in "xyz"]

        def wait_for(predicate, timeout):
            deadline = time.time() + timeout
            while time.time() < deadline:
                if predicate():
                    return True
                time.sleep(0.05)
            return predicate()

        urdf_file = os.path.join(work, "ur5.urdf")
        with open(urdf_file, "w") as f:
            f.write(rospy.get_param("~urdf"))
        stats = os.path.join(work, "sim.json")
        realtime = mode == "realtime"
        try:
            master = start("master1", ["rosmaster", "--core", "-p", str(port)])
            self.assertTrue(wait_master(uri), "the private master did not come up")
            ctl = start("controller", [binary("controller_node"), "__name:=controller_node", "_exercise:=2.1",
                                       "_mode:=" + mode, "_urdf_file:=" + urdf_file])
            run = ["_duration:=18", "_min_subscribers:=0"] if realtime else ["_steps:=22000", "_real_time_factor:=1"]
            sim = start("sim", [binary("sim_node"), "__name:=sim_node", "_exercise:=2.1", "_mode:=" + mode,
                                "_stats_file:=" + stats, "_urdf_file:=" + urdf_file] + run)
            self.assertTrue(wait_for(lambda: len(registered(uri)) == ALL, 20.0),
                            "the nodes did not register: %s" % sorted(registered(uri)))
            code, out = tool(["rosparam", "set", "/controller_node/kx", str(GAINS)])
            self.assertEqual(code, 0, out)
            self.assertTrue(wait_for(lambda: dynparam_kx() == GAINS, 10.0), "the controller did not take kx")
            proxy = xmlrpc.client.ServerProxy(uri)
            sim_uri = proxy.lookupNode(ID, "/sim_node")[2]
            ctl_uri = proxy.lookupNode(ID, "/controller_node")[2]
            time.sleep(1.0)

            if not realtime:
                # The same master unreachable for 3 s (stopped: it holds
                # its socket and answers nothing), then back.
                master.send_signal(signal.SIGSTOP)
                time.sleep(3.0)
                master.send_signal(signal.SIGCONT)
                for name in ("sim", "controller"):
                    log = os.path.join(work, name + ".log")
                    self.assertTrue(wait_for(lambda: "(the same process, pid %d)" % master.pid in text(log), 5.0),
                                    "%s did not say the same master is back" % name)
                    self.assertIn("does not answer (no answer within 1 s)", text(log), "%s did not say the master stopped" % name)
                self.assertEqual(len(registered(uri)), ALL, "a registration went while the master was stopped")

            master.send_signal(signal.SIGKILL)
            master.wait(5)
            time.sleep(2.0)
            self.assertIsNone(sim.poll(), "sim_node died with the master")
            self.assertIsNone(ctl.poll(), "controller_node died with the master")

            master = start("master2", ["rosmaster", "--core", "-p", str(port)])
            self.assertTrue(wait_master(uri), "the second master did not come up")
            up = time.time()
            if realtime:
                # Registrations under the nodes' names that they do not have.
                proxy.registerPublisher("/sim_node", "/stale_topic", "std_msgs/String", sim_uri)
                proxy.registerService("/controller_node", "/controller_node/stale_service", "rosrpc://localhost:9", ctl_uri)
            wait_for(lambda: len(registered(uri)) == ALL, 10.0)
            again = time.time() - up
            self.assertEqual(len(registered(uri)), ALL, "not registered again: %s" % sorted(registered(uri)))
            rospy.loginfo("master_restart_check %s: registered again %.3f s after the new master's first answer", mode, again)
            self.assertLess(again, 1.0, "the nodes took %.2f s to register with the new master" % again)

            # A user's commands, started after the restart.
            code, out = tool(["rostopic", "echo", "-n", "1", "/joint_states"], timeout=20)
            self.assertEqual(code, 0, "rostopic echo /joint_states: " + out)
            self.assertIn("shoulder_pan_joint", out, "rostopic echo received no joint state")
            code, out = tool(["rosparam", "get", "/controller_node/kx"])
            self.assertEqual(code, 0, out)
            self.assertEqual(yaml.safe_load(out), GAINS, "rosparam get shows the gains in force")
            self.assertEqual(dynparam_kx(), GAINS, "dynparam get answers with the gains in force")
            code, out = tool(["rosparam", "get", "/sim_node/mode"])
            self.assertEqual((code, out.strip()), (0, mode), "sim_node's private parameters are back")
            code, out = tool(["rosparam", "get", "/sim_node/tcpros_lane/joint_states"])
            self.assertEqual(code, 0, out)
            self.assertIn(sim_uri, out, "sim_node's lane is announced again")
            # /diagnostics, echoed after the restart: the node's master status
            # says it answers and that a new master was seen.
            code, out = tool(["rostopic", "echo", "-n", "1", "/diagnostics"], timeout=20)
            self.assertEqual(code, 0, "rostopic echo /diagnostics: " + out)
            doc = next(d for d in yaml.safe_load_all(out) if d)
            master_st = [st for st in doc["status"] if st["name"].endswith(": master")]
            self.assertEqual(len(master_st), 1, out)
            kv = {v["key"]: v["value"] for v in master_st[0]["values"]}
            self.assertEqual((master_st[0]["level"], kv["connected"], kv["new_masters"]), (0, "true", "1"), out)

            if realtime:
                def stale_gone():
                    pubs, _, srvs = system_state(uri)
                    return "/stale_topic" not in pubs and "/controller_node/stale_service" not in srvs
                self.assertTrue(wait_for(stale_gone, 10.0), "the stale registrations stayed: %s" % (system_state(uri),))
                self.assertEqual(len(registered(uri)), ALL, "a registration went with the stale ones")
                self.assertIn("/stale_topic", text(os.path.join(work, "sim.log")), "sim_node did not log the stale publication")
                self.assertIn("/controller_node/stale_service", text(os.path.join(work, "controller.log")),
                              "controller_node did not log the stale service")
                # A master that never comes back, /diagnostics echoed from before.
                echo_path = os.path.join(work, "diagnostics_echo.log")
                start("diagnostics_echo", ["rostopic", "echo", "/diagnostics"])
                self.assertTrue(wait_for(lambda: "master_uri" in text(echo_path), 10.0), "rostopic echo /diagnostics got nothing")
                master.send_signal(signal.SIGKILL)
                master.wait(5)
                time.sleep(3.0)
                self.assertIn("no answer from the ROS master", text(echo_path), "the diagnostics do not say the master is gone")
                self.assertIsNone(ctl.poll(), "controller_node died when the master went for good")
                for name in ("sim", "controller"):
                    self.assertIn("does not answer", text(os.path.join(work, name + ".log")),
                                  "%s did not log that the master is gone" % name)

            rc = sim.wait(40)
            self.assertEqual(rc, 0, "sim_node did not end its run cleanly")
            self.assertIsNone(ctl.poll(), "controller_node died")
            with open(stats) as f:
                s = json.load(f)
            c = s["cycles"]
            rospy.loginfo("master_restart_check %s: %d steps in %.2f s, latency p50/p99/max %s/%s/%s us, %d missed commands",
                          mode, s["steps"], s["wall_s"], c["latency_p50_us"], c["latency_p99_us"], c["latency_max_us"],
                          c["missed_commands"])
            self.assertLess(c["latency_max_us"], 1e6, "an answer took more than a second: the pair stalled")
            if realtime:
                self.assertEqual(s["steps"], 18000)
                answered = c["answered"] / max(c["steps"], 1)
                self.assertGreaterEqual(answered, 0.95, "the controller stopped answering during or after the outage")
                self.assertLess(c["missed_commands"] / max(c["steps"], 1), 0.5, "most commands came too late for their step")
            else:
                self.assertEqual(s["steps"], 22000)
                self.assertLess(s["wall_s"], 22.0 + 3.0, "the lockstep run stalled")
        finally:
            stop(*procs)

    def test_realtime(self):
        self.run_pair("realtime")

    def test_lockstep(self):
        self.run_pair("lockstep")


if __name__ == "__main__":
    rospy.init_node("master_restart_check", anonymous=True)
    rostest.rosrun(PKG, "master_restart", MasterRestartTest)
