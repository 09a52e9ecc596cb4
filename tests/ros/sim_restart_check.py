#!/usr/bin/python3
"""rostest node for sim_restart.test: sim_node killed and started again.

1. Starts sim_node (realtime, exercise 1.3, as /sim_node) and waits until
   controller_node has answered 1500 of its states.
2. Kills it with SIGKILL (nothing unregistered, its lane parameter left).
3. controller_node's ~status says `stale` (no state for ~state_timeout).
4. Starts a new sim_node under the same name. Its states start again at
   stamp 0 at q0.
5. The controller answers the new simulator within 100 ms of the first
   new state seen here, and within 100 ms of the first one it could answer
   (the first state after its connection, whose stamp a command carries), ~status
   says `resumed`, and from then on it answers (nearly) every state. The
   restart from the state that comes back (1.3's IK joint references start
   there, as a fresh start's, bit for bit) is a unit test in interface.rs.
6. No command from the controller was non-finite or beyond the URDF
   efforts.
"""
import os
import signal
import subprocess
import time
import unittest

import rospy
import rostest
from sensor_msgs.msg import JointState

from tsc_rostest import Collector, Status, binary, command_problems, stamp_step, stop

PKG = "task_space_control"
CTL = "/controller_node"


def start_sim():
    return subprocess.Popen(
        [binary("sim_node"), "__name:=sim_node", "_exercise:=1.3", "_mode:=realtime", "_min_subscribers:=0"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def from_controller(msgs):
    return [m for m in msgs if m._connection_header.get("callerid") == CTL]


class SimRestartTest(unittest.TestCase):
    def test_sim_restart(self):
        states = Collector("/joint_states", JointState)
        commands = Collector("/command", JointState)
        status = Status(CTL + "/status")
        first = start_sim()
        second = None
        try:
            msgs = commands.wait_until(lambda c: len(from_controller(c)) >= 1500, 40.0)
            run1 = from_controller(msgs)
            self.assertGreaterEqual(len(run1), 1500, "the controller did not answer the first simulator")
            n_events = len(status.events)
            first.send_signal(signal.SIGKILL)
            first.wait(10)
            killed = time.time()
            e = status.wait(lambda e: e["event"] == "stale", 5.0, since=n_events)
            self.assertIsNotNone(e, "no `stale` on ~status after the simulator died")
            stale_after = time.time() - killed
            self.assertTrue(e["health"]["stale"])

            n_states = len(states.snapshot())
            n_commands = len(commands.snapshot())
            second = start_sim()
            e = status.wait(lambda e: e["event"] == "resumed", 30.0, since=n_events)
            self.assertIsNotNone(e, "no `resumed` on ~status after the simulator came back")
            rospy.sleep(1.0)
            new_states = states.snapshot()[n_states:]
            with states.lock:
                state_arrivals = states.arrivals[n_states:]
            with commands.lock:
                new_commands = list(zip(commands.msgs[n_commands:], commands.arrivals[n_commands:]))
            new_commands = [(m, t) for m, t in new_commands if m._connection_header.get("callerid") == CTL]
            self.assertTrue(new_states and new_commands, "no states or commands after the restart")
            # The first new state the controller answered, and how long the
            # answer took from that state's arrival here.
            arrival = {}
            for m, t in zip(new_states, state_arrivals):
                arrival.setdefault(stamp_step(m.header.stamp), t)
            # (The controller may connect before this node and answer states
            # it never saw: the delay is timed on the first one both saw.)
            earliest = stamp_step(new_commands[0][0].header.stamp)
            seen = [(m, t) for m, t in new_commands if stamp_step(m.header.stamp) in arrival]
            self.assertTrue(seen, "no command after the restart answers a state seen here")
            first_cmd, first_cmd_at = seen[0]
            k = stamp_step(first_cmd.header.stamp)
            delay = first_cmd_at - arrival[k]
            first_state_at = state_arrivals[0]
            rospy.loginfo("sim_restart_check: stale %.0f ms after the kill; new states seen here from step %s; the controller "
                          "answered from step %d; first answer to a state seen here: step %d, %.1f ms after that state, "
                          "%.0f ms after the first new state seen here",
                          stale_after * 1e3, stamp_step(new_states[0].header.stamp), earliest, k, delay * 1e3,
                          (first_cmd_at - first_state_at) * 1e3)
            self.assertLess(delay, 0.1, "the controller answered the new simulator %.0f ms late" % (delay * 1e3))
            # The controller's subscriber looks for the new publisher every
            # 50 ms once the old one is gone; then it answers at once.
            self.assertLess(first_cmd_at - first_state_at, 0.1,
                            "the controller resumed %.0f ms after the first new state" % ((first_cmd_at - first_state_at) * 1e3))

            t2 = list(first_cmd.effort)
            rospy.loginfo("sim_restart_check: first torques after the restart (step %d): %s", k, [round(x, 3) for x in t2])
            # The restart itself (IK joint references from the new state, as a
            # fresh start, bit for bit) is a unit test of interface.rs; here
            # the resumed commands go on at the rate of the states.
            answered = {stamp_step(m.header.stamp) for m, _ in new_commands}
            span = stamp_step(new_states[-1].header.stamp) - k
            self.assertGreater(len(answered), 0.9 * span, "after resuming the controller answered %d of %d states" % (len(answered), span))
            problems = command_problems(commands.snapshot())
            self.assertEqual(problems[:5], [], "%d bad commands" % len(problems))
        finally:
            stop(first, second)


if __name__ == "__main__":
    rospy.init_node("sim_restart_check", anonymous=True)
    rostest.rosrun(PKG, "sim_restart", SimRestartTest)
