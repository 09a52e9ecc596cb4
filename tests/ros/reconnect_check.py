#!/usr/bin/python3
"""rostest node for reconnect.test: a lockstep run outlives its controller.

1. Starts controller_node (the built binary, as /controller_node) and waits
   until it has answered state 800.
2. Kills it with SIGKILL: it unregisters nothing, and its lane parameter
   (/controller_node/tcpros_lane/command) stays behind, naming a dead node.
3. Checks that sim_node waits: within 1 s, no state more than one step past
   the last one answered (or up to three it answered that this node did not
   see), and no new state in the second after.
4. Starts a new controller_node under the same name and waits until the run
   is 800 steps further.
5. Checks that the states came in order, every step once (a state sent
   again while nobody answered may repeat), none skipped.
"""
import os
import signal
import subprocess
import time
import unittest

import rospy
import rostest
from sensor_msgs.msg import JointState

from tsc_rostest import Collector, binary, stamp_step, stop

PKG = "task_space_control"


def start_controller():
    return subprocess.Popen(
        [binary("controller_node"), "__name:=controller_node", "_exercise:=2.1", "_mode:=lockstep"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


class ReconnectTest(unittest.TestCase):
    def test_reconnect(self):
        states = Collector("/joint_states", JointState)
        commands = Collector("/command", JointState)
        first = start_controller()
        second = None
        try:
            def answered_up_to(k):
                return lambda msgs: bool(msgs) and stamp_step(msgs[-1].header.stamp) >= k

            msgs = commands.wait_until(answered_up_to(800), 30.0)
            self.assertTrue(msgs and stamp_step(msgs[-1].header.stamp) >= 800, "the first controller did not reach step 800")
            first.send_signal(signal.SIGKILL)
            first.wait(10)
            rospy.sleep(1.0)
            # Taken after the wait: a command the dead controller sent just
            # before the kill reaches sim_node and this collector each in its
            # own time (one CI run saw state 803 with command 802 still on
            # its way here).
            # The last command may also never reach this collector: sim_node
            # takes /command over its lane, this collector through the
            # controller's rosrust publisher, whose thread a SIGKILL can stop
            # before it writes (seen on loaded machines: state 819, last
            # command collected 817; state 1107, collected 1104). So sim_node
            # may be a few commands ahead of what was collected (bounded
            # here by 3), and the claim itself is checked directly: with no
            # controller, the states stop.
            killed_at = max(stamp_step(m.header.stamp) for m in commands.snapshot())
            waiting = max(stamp_step(m.header.stamp) for m in states.snapshot())
            self.assertLessEqual(waiting, killed_at + 4, "sim_node stepped on without commands (%d after %d)" % (waiting, killed_at))
            rospy.sleep(1.0)
            still = max(stamp_step(m.header.stamp) for m in states.snapshot())
            self.assertEqual(still, waiting, "sim_node stepped on without a controller (%d, then %d a second later)" % (waiting, still))
            killed_at = max(killed_at, waiting - 1)

            second = start_controller()
            msgs = commands.wait_until(answered_up_to(killed_at + 800), 40.0)
            last = stamp_step(msgs[-1].header.stamp) if msgs else None
            self.assertTrue(last is not None and last >= killed_at + 800,
                            "after the restart the run reached step %s, wanted %d" % (last, killed_at + 800))

            # Every step once, in order (a state sent again while nobody
            # answered comes twice); the step after the kill among them.
            msgs = states.wait_until(lambda m: bool(m) and stamp_step(m[-1].header.stamp) >= last, 10.0)
            state_steps = [stamp_step(m.header.stamp) for m in msgs]
            self.assertNotIn(None, state_steps)
            self.assertEqual(state_steps, sorted(state_steps), "states out of order")
            lo, hi = state_steps[0], state_steps[-1]
            self.assertEqual(sorted(set(state_steps)), list(range(lo, hi + 1)), "a step skipped")
            self.assertGreaterEqual(hi, last)
            repeats = len(state_steps) - len(set(state_steps))
            rospy.loginfo("reconnect_check: killed after step %d, resumed, reached step %d; states %d..%d, %d sent again",
                          killed_at, last, lo, hi, repeats)
        finally:
            stop(first, second)


if __name__ == "__main__":
    rospy.init_node("reconnect_check", anonymous=True)
    rostest.rosrun(PKG, "reconnect", ReconnectTest)
