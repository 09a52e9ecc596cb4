#!/usr/bin/python3
"""rostest node: sim_node in realtime mode.

~check = tracking (realtime.test, with controller_node running 2.1):
  /joint_states comes at about 1 kHz of wall clock, its stamps on the 1 ms
  grid, /clock follows them, and the arm tracks the 2.1 sine (RMS error
  below 20 mm; about 1.4 mm on an idle machine, 5 mm seen under load; the
  1.4 PD would give about 90 mm) although each command arrives one step late.

~check = watchdog (watchdog.test, sim_node alone): without any command the
  arm is held where it starts (gravity compensation + damping, q stays at
  q0); a burst of zero-torque commands lets it fall; when they stop, the
  watchdog (0.1 s) holds it again and the joints come to rest.
"""
import unittest

import rospy
import rostest
from geometry_msgs.msg import Vector3Stamped
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from tsc_rostest import JOINT_NAMES, Collector, norm, rms, stamp_step

Q0 = [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]


class TrackingTest(unittest.TestCase):
    def test_tracking(self):
        states = Collector("/joint_states", JointState)
        clock = Collector("/clock", Clock)
        errors = Collector("/tracking_error", Vector3Stamped)
        msgs = states.wait_until(lambda m: bool(m) and stamp_step(m[-1].header.stamp) >= 2500, 30.0)
        self.assertTrue(msgs and stamp_step(msgs[-1].header.stamp) >= 2500, "the run did not reach 2.5 s")
        steps = [stamp_step(m.header.stamp) for m in msgs]
        self.assertNotIn(None, steps, "stamps off the 1 ms grid")
        self.assertEqual(steps, sorted(steps))
        # Rate over the last 1.5 s received.
        arrivals = states.arrivals
        i0 = next(i for i, s in enumerate(steps) if s >= steps[-1] - 1500)
        rate = (steps[-1] - steps[i0]) / (arrivals[len(steps) - 1] - arrivals[i0])
        rospy.loginfo("realtime_check: /joint_states at %.0f Hz (simulated steps per wall-clock second)", rate)
        self.assertGreater(rate, 700.0)
        self.assertLess(rate, 1300.0)
        ticks = [c.clock.to_nsec() for c in clock.snapshot()]
        self.assertTrue(ticks and ticks == sorted(ticks) and ticks[-1] > 2e9, "/clock follows the simulation")
        e = [norm((m.vector.x, m.vector.y, m.vector.z)) for m in errors.snapshot() if 0.5 <= m.header.stamp.to_sec() < 2.5]
        self.assertGreater(len(e), 50)
        rospy.loginfo("realtime_check: 2.1 RMS tracking error %.3f mm", rms(e) * 1e3)
        self.assertLess(rms(e), 20e-3)

class WatchdogTest(unittest.TestCase):
    def test_watchdog(self):
        states = Collector("/joint_states", JointState)
        msgs = states.wait_until(lambda m: bool(m) and m[-1].header.stamp.to_sec() >= 0.5, 20.0)
        self.assertTrue(msgs)
        drift = max(abs(a - b) for m in msgs for a, b in zip(m.position, Q0))
        self.assertLess(drift, 1e-6, "no command yet: the arm is held at q0 (drift %g rad)" % drift)
        pub = rospy.Publisher("/command", JointState, queue_size=10)
        deadline = rospy.Time.now() + rospy.Duration(10.0)
        while pub.get_num_connections() < 1 and rospy.Time.now() < deadline:
            rospy.sleep(0.01)
        cmd = JointState(name=JOINT_NAMES, effort=[0.0] * 6)
        rate = rospy.Rate(200)
        for _ in range(20):
            pub.publish(cmd)
            rate.sleep()
        rospy.sleep(0.3)
        n = len(states.snapshot())
        fell = max(abs(a - b) for a, b in zip(states.snapshot()[-1].position, Q0))
        self.assertGreater(fell, 1e-3, "zero torque lets the arm fall (moved %g rad)" % fell)
        peak = max(norm(m.velocity) for m in states.snapshot()[n - 300:])
        rospy.sleep(1.5)
        last = states.snapshot()[-1]
        rospy.loginfo("realtime_check: fell %.3f rad; joint speed %.3f rad/s after the watchdog tripped, %.4f rad/s 1.5 s later",
                      fell, peak, norm(last.velocity))
        self.assertLess(norm(last.velocity), 0.2 * peak, "the watchdog hold brings the arm to rest")


if __name__ == "__main__":
    rospy.init_node("realtime_check")
    check = rospy.get_param("~check", "tracking")
    case = WatchdogTest if check == "watchdog" else TrackingTest
    rostest.rosrun("task_space_control", "realtime_" + check, case)
