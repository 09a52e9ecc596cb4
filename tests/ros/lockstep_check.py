#!/usr/bin/python3
"""rostest node: a lockstep ROS run equals the offline runner step for step.

Records /joint_states of a lockstep run (sim_node + controller_node over
TCPROS, or controller_node simulating in-process) and compares every state
with `task_space_control run EXERCISE --set duration=...`: q and q-dot of
state k with row k of the offline log, and the effort of state k+1 (the
torque applied in step k) with tau of row k. The goal is bit-identical;
the check asserts |difference| <= ~tolerance (default 0: bit for bit).

Private params: ~exercise (2.1), ~steps (2000), ~timeout (s, 40),
~tolerance (0.0), ~check_markers (false: with true, also checks /ee_ref of
a 6D task: five markers in frame world, and /orientation_error), ~sets
(the offline run's --set NAME=VALUE, space separated, e.g.
`torque_limits=urdf` when the nodes run with the limits on), ~saturated
(false: with true, the run must have saturated some torque, so that the
limits were exercised: some |tau| equals a URDF effort of the UR5),
~joint_names (the model's joints in order, space separated; default the
UR5's: the Panda's for lockstep_panda.test), ~example (empty: the
offline run is the runner's; else the offline example of that name, run
with `~exercise --csv FILE`: the user's law of user_law.test).
"""
import math
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import Vector3Stamped
from sensor_msgs.msg import JointState
from visualization_msgs.msg import MarkerArray

from tsc_rostest import EFFORT_LIMITS, JOINT_NAMES, Collector, offline_example, offline_run, stamp_step


class LockstepTest(unittest.TestCase):
    def test_ros_run_equals_offline_run(self):
        exercise = str(rospy.get_param("~exercise", "2.1"))
        steps = int(rospy.get_param("~steps", 2000))
        timeout = float(rospy.get_param("~timeout", 40.0))
        tol = float(rospy.get_param("~tolerance", 0.0))
        check_markers = bool(rospy.get_param("~check_markers", False))
        sets = str(rospy.get_param("~sets", "")).split()
        saturated = bool(rospy.get_param("~saturated", False))
        names = str(rospy.get_param("~joint_names", " ".join(JOINT_NAMES))).split()
        example = str(rospy.get_param("~example", ""))
        states = Collector("/joint_states", JointState)
        markers = Collector("/ee_ref", MarkerArray) if check_markers else None
        eo = Collector("/orientation_error", Vector3Stamped) if check_markers else None

        def done(msgs):
            return bool(msgs) and stamp_step(msgs[-1].header.stamp) is not None and stamp_step(msgs[-1].header.stamp) >= steps

        msgs = states.wait_until(done, timeout)
        states.close()
        self.assertTrue(msgs, "no /joint_states within %.0f s" % timeout)
        self.assertTrue(done(msgs), "the run did not reach step %d within %.0f s (last stamp %s)"
                        % (steps, timeout, msgs[-1].header.stamp.to_sec()))
        by_step = {}
        for m in msgs:
            k = stamp_step(m.header.stamp)
            self.assertIsNotNone(k, "stamp %d ns is not on the 1 ms grid" % m.header.stamp.to_nsec())
            self.assertEqual(list(m.name), names)
            self.assertEqual(m.header.frame_id, "")
            by_step[k] = m  # a resent state is the same state
        missing = [k for k in range(steps + 1) if k not in by_step]
        self.assertFalse(missing, "%d states missing, first %s" % (len(missing), missing[:5]))
        arrivals = states.arrivals
        first = min(i for i, m in enumerate(msgs) if stamp_step(m.header.stamp) == 0)
        wall = arrivals[-1] - arrivals[first]
        rospy.loginfo("lockstep_check: %d steps in %.3f s of wall clock: %.0f steps/s", steps, wall, steps / max(wall, 1e-9))

        duration = steps * 1e-3
        if example:
            log = offline_example(example, [exercise])
            self.assertGreaterEqual(len(log["t"]), steps)
        else:
            log = offline_run(exercise, ["duration=%r" % duration] + sets)
            self.assertEqual(len(log["t"]), steps)
        self.assertNotIn("q%d" % (len(names) + 1), log, "the offline model has more joints than %s" % names)
        worst = 0.0
        exact = True
        for k in range(steps):
            m = by_step[k]
            nxt = by_step[k + 1]
            for i in range(len(names)):
                for ros_value, off_value in (
                    (m.position[i], log["q%d" % (i + 1)][k]),
                    (m.velocity[i], log["qd%d" % (i + 1)][k]),
                    (nxt.effort[i], log["tau%d" % (i + 1)][k]),
                ):
                    d = abs(ros_value - off_value)
                    exact = exact and ros_value == off_value
                    worst = max(worst, d)
                    if not d <= tol:
                        self.fail("step %d joint %d: ROS %r, offline %r (difference %g > %g)"
                                  % (k, i + 1, ros_value, off_value, d, tol))
        at_limit = sum(1 for k in range(1, steps + 1) for e, lim in zip(by_step[k].effort, EFFORT_LIMITS)
                       if abs(e) == lim)
        rospy.loginfo("lockstep_check: %s %s%s: %d joints, %d steps, worst difference %g, bit-identical: %s; %d torques at a URDF effort",
                      exercise, " ".join(sets), " (example %s)" % example if example else "", len(names), steps, worst, exact, at_limit)
        if saturated:
            self.assertGreater(at_limit, 0, "no torque reached a limit: the limits were not exercised")
        self.assertTrue(math.isfinite(worst))

        if check_markers:
            arrays = markers.snapshot()
            markers.close()
            self.assertTrue(arrays, "no /ee_ref")
            for a in arrays:
                self.assertEqual(sorted(m.id for m in a.markers), [0, 1, 2, 3, 4], "6D task: actual, desired and three axes")
                for m in a.markers:
                    self.assertEqual(m.header.frame_id, "world")
            errors = eo.snapshot()
            eo.close()
            self.assertTrue(errors, "no /orientation_error for a 6D task")


if __name__ == "__main__":
    rospy.init_node("lockstep_check")
    rostest.rosrun("task_space_control", "lockstep", LockstepTest)
