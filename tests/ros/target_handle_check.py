#!/usr/bin/python3
"""rostest node: the target handle (interactive marker) moves the reference.

controller_node simulates exercise 2.1 in-process (a sine reference,
lockstep at real time) and serves the handle on
/controller_node/target_handle. The test

* finds the handle `ee_target` in the latched update_full (server_id the
  node's name, frame `world`, move and rotate rings on x, y, z), and sees
  it follow the moving reference: pose UPDATEs with consecutive seq_num,
  each on the desired path of /ee_ref;
* sends a POSE_UPDATE feedback 10 cm above the handle: the desired
  position on /ee_ref goes there without a jump, its distance to the goal
  never growing, arriving after about ~target_duration (1 s); the
  end-effector error is under 5 mm once the move's duration has passed;
  the handle is sent to the goal and then stays (only keep-alives, every
  0.5 s, with the last update's seq_num);
* drags: MOUSE_DOWN and a POSE_UPDATE leave the reference where it is,
  MOUSE_UP moves it to the pose released;
* sends bad feedback (an unknown marker, another frame, a NaN pose): each
  refused by class in ~status, the reference unchanged.
"""
import math
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import Vector3Stamped
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import JointState
from visualization_msgs.msg import InteractiveMarkerFeedback, InteractiveMarkerInit, InteractiveMarkerUpdate, MarkerArray

from tsc_rostest import Collector, Status, norm

NS = "/controller_node/target_handle"
NAME = "ee_target"
DURATION = 1.0
CLIENT = "/target_handle_check/client"


def desired(arrays):
    out = []
    for a in arrays:
        for m in a.markers:
            if m.ns == "ee" and m.id == 1:
                out.append((m.header.stamp.to_sec(), [m.pose.position.x, m.pose.position.y, m.pose.position.z]))
    return out


def pos(pose):
    return [pose.position.x, pose.position.y, pose.position.z]


def dist(a, b):
    return norm([x - y for x, y in zip(a, b)])


def to_path(h, path):
    """Distance from h to the polyline through `path` (the markers come at
    30 Hz, up to 3 cm apart on the 2.1 sine)."""
    best = float("inf")
    for a, b in zip(path, path[1:]):
        ab = [y - x for x, y in zip(a, b)]
        ah = [y - x for x, y in zip(a, h)]
        L = sum(x * x for x in ab)
        s = 0.0 if L == 0.0 else max(0.0, min(1.0, sum(x * y for x, y in zip(ab, ah)) / L))
        best = min(best, dist(h, [x + s * y for x, y in zip(a, ab)]))
    return best


def moves_logged(logs):
    """Times t of the node's `t = T s: target handle: moving to` lines."""
    out = []
    for m in logs:
        if "target handle: moving to" in m.msg:
            out.append(float(m.msg.split("t = ")[1].split(" s")[0]))
    return out


class TargetHandleTest(unittest.TestCase):
    def feedback(self, event, position, orientation, name=NAME, frame="world"):
        fb = InteractiveMarkerFeedback()
        fb.header.frame_id = frame
        fb.client_id = CLIENT
        fb.marker_name = name
        fb.control_name = "move_z"
        fb.event_type = event
        fb.pose.position.x, fb.pose.position.y, fb.pose.position.z = position
        fb.pose.orientation = orientation
        self.pub.publish(fb)

    def check_move(self, ee, errors, t_move, goal, label):
        """The desired position from t_move on goes to `goal` smoothly and
        the end effector follows it."""
        def reached(arrays):
            d = [p for t, p in desired(arrays) if t >= t_move]
            return bool(d) and dist(d[-1], goal) < 1e-9
        arrays = ee.wait_until(reached, 10.0)
        self.assertTrue(reached(arrays), "%s: the desired position did not reach the goal" % label)
        path = [(t, p) for t, p in desired(arrays) if t >= t_move]
        t_reach = next(t for t, p in path if dist(p, goal) < 1e-9)
        on_the_way = [t for t, p in path if t < t_reach]
        self.assertGreater(len(on_the_way), 10, "%s: the desired position passes through several /ee_ref samples on its way (a jump does not); it reached the goal at t = %.3f s, %.3f s after the move began" % (label, t_reach, t_reach - t_move))
        d = [dist(p, goal) for t, p in path]
        steps = [norm([x - y for x, y in zip(a[1], b[1])]) for a, b in zip(path, path[1:])]
        speeds = [s / max(b[0] - a[0], 1e-9) for s, a, b in zip(steps, path, path[1:])]
        rospy.loginfo("target_handle_check: %s: from %.3f m away at t = %.3f s to the goal at t = %.3f s; largest step %.2f mm, top speed %.3f m/s, %d samples",
                      label, d[0], t_move, t_reach, max(steps) * 1e3, max(speeds), len(path))
        self.assertGreater(d[0], 0.09, "%s: the goal is about 10 cm from where the move starts" % label)
        self.assertGreater(t_reach - t_move, 0.8 * DURATION, "%s: the move takes about ~target_duration" % label)
        self.assertLess(t_reach - t_move, DURATION + 0.1, "%s: and no longer" % label)
        for a, b in zip(d, d[1:]):
            self.assertLessEqual(b, a + 1e-12, "%s: the distance to the goal never grows" % label)
        # Peak speed of a 10 cm minimum-jerk move over 1 s: 0.1875 m/s (the
        # markers come at 30 Hz, about 6 mm apart; a jump is a step between
        # two of them far faster than that).
        self.assertLess(max(speeds), 0.22, "%s: no jump in the desired position" % label)
        settle = errors.wait_until(lambda m: bool(m) and m[-1].header.stamp.to_sec() >= t_move + DURATION + 0.5, 10.0)
        late = [norm((e.vector.x, e.vector.y, e.vector.z)) for e in settle if e.header.stamp.to_sec() >= t_move + DURATION]
        self.assertTrue(late, "%s: tracking errors after the move" % label)
        rospy.loginfo("target_handle_check: %s: largest error %.3f mm after the move's duration", label, max(late) * 1e3)
        self.assertLess(max(late), 5e-3, "%s: the end effector follows to the goal" % label)
        return t_reach

    def test_target_handle(self):
        inits = Collector(NS + "/update_full", InteractiveMarkerInit)
        updates = Collector(NS + "/update", InteractiveMarkerUpdate)
        ee = Collector("/ee_ref", MarkerArray)
        errors = Collector("/tracking_error", Vector3Stamped)
        rosout = Collector("/rosout", Log)
        status = Status("/controller_node/status")
        # Last: the simulation starts when /joint_states has a subscriber
        # (~min_subscribers), and the sine reference stops at t = 4 s.
        states = Collector("/joint_states", JointState)
        self.pub = rospy.Publisher(NS + "/feedback", InteractiveMarkerFeedback, queue_size=10)
        deadline = time.time() + 10.0
        while self.pub.get_num_connections() < 1 and time.time() < deadline:
            rospy.sleep(0.01)
        self.assertGreaterEqual(self.pub.get_num_connections(), 1, "controller_node subscribes to feedback")

        # The handle, in the latched init.
        got = inits.wait_until(lambda m: bool(m), 10.0)
        self.assertTrue(got, "a latched update_full")
        init = got[0]
        self.assertEqual(init.server_id, "/controller_node")
        self.assertEqual([m.name for m in init.markers], [NAME])
        handle = init.markers[0]
        self.assertEqual(handle.header.frame_id, "world")
        names = sorted(c.name for c in handle.controls)
        self.assertEqual(names, sorted(["move_x", "move_y", "move_z", "rotate_x", "rotate_y", "rotate_z", "move_3d"]))
        modes = {c.name: c.interaction_mode for c in handle.controls}
        self.assertEqual(modes["move_x"], 3)
        self.assertEqual(modes["rotate_z"], 5)

        # It follows the sine reference: UPDATEs with consecutive seq_num,
        # each pose on the desired path.
        ups = updates.wait_until(lambda m: len([u for u in m if u.type == u.UPDATE]) >= 20, 10.0)
        poses = [u for u in ups if u.type == u.UPDATE]
        self.assertGreaterEqual(len(poses), 20, "pose updates while the exercise moves the reference")
        for a, b in zip(poses, poses[1:]):
            self.assertEqual(b.seq_num, a.seq_num + 1, "UPDATE seq_num one above the last")
        for u in poses:
            self.assertEqual(u.server_id, "/controller_node")
            self.assertEqual([p.name for p in u.poses], [NAME])
        path = [p for t, p in desired(ee.snapshot())]
        handle_path = [pos(u.poses[0].pose) for u in poses]
        spread = max(dist(p, handle_path[0]) for p in handle_path)
        off = max(to_path(h, path) for h in handle_path[2:-2])
        rospy.loginfo("target_handle_check: %d pose updates spread over %.1f mm, at most %.2f mm from /ee_ref's desired path", len(poses), spread * 1e3, off * 1e3)
        self.assertGreater(spread, 0.01, "the handle moves with the reference")
        self.assertLess(off, 0.005, "the handle is on the desired path")

        # A POSE_UPDATE 10 cm above where the handle is now.
        now = inits.snapshot()[-1].markers[0]
        goal = [now.pose.position.x, now.pose.position.y, now.pose.position.z + 0.1]
        n_log = len(rosout.snapshot())
        self.feedback(InteractiveMarkerFeedback.POSE_UPDATE, goal, now.pose.orientation)
        logs = rosout.wait_until(lambda m: bool(moves_logged(m[n_log:])), 5.0)
        moved = moves_logged(logs[n_log:])
        self.assertTrue(moved, "the node logs the move")
        t_reach = self.check_move(ee, errors, moved[0], goal, "POSE_UPDATE")

        # The handle was sent to the goal, then stays; keep-alives go on.
        def at_goal(m):
            return any(u.type == u.UPDATE and dist(pos(u.poses[0].pose), goal) < 1e-9 for u in m)
        ups = updates.wait_until(at_goal, 5.0)
        self.assertTrue(at_goal(ups), "an UPDATE puts the handle at the goal")
        self.assertTrue(dist(pos(inits.snapshot()[-1].markers[0].pose), goal) < 1e-9, "update_full has the handle at the goal")
        self.assertEqual(inits.snapshot()[-1].seq_num, [u for u in ups if u.type == u.UPDATE][-1].seq_num, "the init has the last update's seq_num")
        n = len(updates.snapshot())
        t0 = time.time()
        later = updates.wait_until(lambda m: time.time() - t0 > 2.1, 3.0)[n:]
        last_seq = [u for u in ups if u.type == u.UPDATE][-1].seq_num
        self.assertEqual([u for u in later if u.type == u.UPDATE], [], "the handle at rest: no pose updates")
        alive = [u for u in later if u.type == u.KEEP_ALIVE]
        arrivals = updates.arrivals[n:n + len(later)]
        alive_at = [t for t, u in zip(arrivals, later) if u.type == u.KEEP_ALIVE]
        gaps = [b - a for a, b in zip(alive_at, alive_at[1:])]
        rospy.loginfo("target_handle_check: %d keep-alives in 2.1 s, gaps %s s", len(alive), ["%.2f" % g for g in gaps])
        self.assertGreaterEqual(len(alive), 3, "keep-alives every 0.5 s")
        for g in gaps:
            self.assertTrue(0.25 < g < 0.9, "keep-alive gap %.2f s (0.5 s expected)" % g)
        for u in alive:
            self.assertEqual(u.seq_num, last_seq, "a keep-alive carries the last update's seq_num")
            self.assertEqual(u.server_id, "/controller_node")

        # A drag: nothing moves until MOUSE_UP.
        goal2 = [goal[0] + 0.1, goal[1], goal[2]]
        n_log = len(rosout.snapshot())
        self.feedback(InteractiveMarkerFeedback.MOUSE_DOWN, goal, now.pose.orientation)
        self.feedback(InteractiveMarkerFeedback.POSE_UPDATE, [goal[0] + 0.05, goal[1], goal[2]], now.pose.orientation)
        self.feedback(InteractiveMarkerFeedback.POSE_UPDATE, goal2, now.pose.orientation)
        n_ee = len(ee.snapshot())
        held = desired(ee.wait_until(lambda a: len(a) > n_ee + 10, 5.0)[n_ee:])
        self.assertTrue(held)
        for t, p in held:
            self.assertLess(dist(p, goal), 1e-9, "the reference stays while the handle is dragged")
        self.assertEqual(moves_logged(rosout.snapshot()[n_log:]), [], "no move before MOUSE_UP")
        self.feedback(InteractiveMarkerFeedback.MOUSE_UP, goal2, now.pose.orientation)
        logs = rosout.wait_until(lambda m: bool(moves_logged(m[n_log:])), 5.0)
        moved = moves_logged(logs[n_log:])
        self.assertEqual(len(moved), 1, "one move, at MOUSE_UP")
        self.check_move(ee, errors, moved[0], goal2, "drag")

        # Bad feedback: refused by class, the reference unchanged.
        since = len(status.events)
        nan = float("nan")
        self.feedback(InteractiveMarkerFeedback.POSE_UPDATE, goal, now.pose.orientation, name="not_a_handle")
        self.feedback(InteractiveMarkerFeedback.POSE_UPDATE, goal, now.pose.orientation, frame="tool0")
        self.feedback(InteractiveMarkerFeedback.POSE_UPDATE, [nan, goal[1], goal[2]], now.pose.orientation)

        def refused(e):
            c = e.get("health", {}).get("inputs_refused", {}).get("by_class", {})
            return all(c.get(k, 0) >= 1 for k in ("handle_unknown_marker", "handle_wrong_frame", "handle_non_finite"))
        ev = status.wait(refused, 6.0, since)
        self.assertIsNotNone(ev, "~status counts the three refusals by class; last: %s" % (status.last() or {}).get("health"))
        rospy.loginfo("target_handle_check: ~status: %s", ev["health"]["inputs_refused"])
        n_ee = len(ee.snapshot())
        after = desired(ee.wait_until(lambda a: len(a) > n_ee + 10, 5.0)[n_ee:])
        self.assertTrue(after)
        for t, p in after:
            self.assertTrue(all(math.isfinite(x) for x in p))
            self.assertLess(dist(p, goal2), 1e-9, "refused feedback changes nothing")
        states.close()


if __name__ == "__main__":
    rospy.init_node("target_handle_check")
    rostest.rosrun("task_space_control", "target_handle", TargetHandleTest)
