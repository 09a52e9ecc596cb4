#!/usr/bin/env bash
# Soak: the realtime pair at 1 kHz for a long run, limits on (the nodes'
# defaults in realtime: the URDF efforts).
#
#   scripts/soak.sh                 10 minutes
#   DURATION=60 scripts/soak.sh     the CI version (scripts/test.sh)
#
# Environment: DURATION (s, 600), EXERCISE (2.1: its sine starts at full
# speed from rest, which saturates the UR5's efforts for a few steps, then
# the arm tracks and holds; 3.6's law saturates all the time, and in a
# 20 s realtime run spun the wrist past its URDF limits most of the time),
# KEEP=1 keeps the work folder (logs, JSON), REALTIME_PRIORITY=N (1-99)
# gives both nodes ~realtime_priority N (SCHED_FIFO for their loop threads
# only, memory locked; docs/benchmarks.md#real-time-scheduling), CHRT=N runs
# both nodes, every thread, under `chrt -f N` instead (the comparison).
#
# Runs sim_node (~mode realtime, ~duration, ~stats_file) and controller_node
# on a master of their own (scripts/ros_procs.sh, as scripts/bench_ros.sh),
# and reports as a Markdown table:
#   missed cycles, late cycles, missed commands (definitions in
#     scripts/bench_ros.sh and node::cycle_stats::CycleStats), latency p50/p99/max
#     of state k published -> command k received;
#   resident memory (VmRSS) of both nodes 5 s after the start and just
#     before the end;
#   torque saturations: steps where the controller's limiter changed a
#     joint's torque (its ~status), and where the simulated actuators did
#     (sim_node's stats), per joint;
#   non-finite values: in the simulated state, and commands refused as
#     non-finite by sim_node, states refused as such by the controller;
#     all must be zero;
#   the load average (uptime) at the start and the end;
#   the nodes' threads by scheduling policy (ps -L, 5 s in), and their loop
#     threads' scheduling from 5 s in to the end (/proc/PID/task/PID:
#     run-queue wait, i.e. time runnable but not running, per time slice;
#     involuntary context switches).
# Exits non-zero if a node died, the stats are missing, or any non-finite
# value was seen.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
duration="${DURATION:-600}"
exercise="${EXERCISE:-2.1}"

tsc_script=soak.sh
# shellcheck source=ros_procs.sh
source "$repo/scripts/ros_procs.sh"
load_start="$(uptime)"

rss_kb() {
  awk '/^VmRSS:/ { print $2 }' "/proc/$1/status" 2>/dev/null || echo 0
}

# The threads of process $1 by policy and priority: "1 FF 50, 9 TS -".
thread_classes() {
  ps -L -o cls=,rtprio= -p "$1" 2>/dev/null | sort | uniq -c | awk '{ printf "%s%s %s %s", (NR > 1 ? ", " : ""), $1, $2, $3 }'
}
# The loop thread (the main thread) of process $1: its run time, run-queue
# wait (ns), time slices, involuntary context switches; nothing once gone.
loop_sched() {
  local t="/proc/$1/task/$1"
  [ -r "$t/schedstat" ] || return 0
  echo "$(cat "$t/schedstat" 2>/dev/null) $(awk '/^nonvoluntary_ctxt_switches:/ { print $2 }' "$t/status" 2>/dev/null)"
}

urdf="$repo/urdf/ur5.urdf"
common=("_exercise:=$exercise" "_urdf_file:=$urdf")
scheduling="normal (default)"
if [ -n "${REALTIME_PRIORITY:-}" ]; then
  common+=("_realtime_priority:=$REALTIME_PRIORITY")
  scheduling="~realtime_priority $REALTIME_PRIORITY"
fi
if [ -n "${CHRT:-}" ]; then
  node_prefix=(chrt -f "$CHRT")
  scheduling="every thread under chrt -f $CHRT"
fi
echo "soak.sh: realtime pair, exercise $exercise, $duration s at 1 kHz, scheduling: $scheduling" >&2
start_realtime_pair soak "$duration" "$work/sim.json"

sleep 5
kill -0 "$sim" 2>/dev/null || fail "sim_node exited at the start"
rss_sim_start=$(rss_kb "$sim")
rss_ctl_start=$(rss_kb "$controller")
rss_sim_end=$rss_sim_start
rss_ctl_end=$rss_ctl_start
thread_classes "$sim" >"$work/threads_sim.txt"
thread_classes "$controller" >"$work/threads_controller.txt"
loop_sched "$sim" >"$work/loop_sim_start.txt"
loop_sched "$controller" >"$work/loop_controller_start.txt"
t0=$SECONDS
# Sample until sim_node ends; the last sample is the end's.
while kill -0 "$sim" 2>/dev/null; do
  r=$(rss_kb "$sim")
  [ "${r:-0}" -gt 0 ] && rss_sim_end=$r
  rss_ctl_end=$(rss_kb "$controller")
  l=$(loop_sched "$sim")
  [ -n "$l" ] && echo "$l" >"$work/loop_sim_end.txt"
  loop_sched "$controller" >"$work/loop_controller_end.txt"
  if [ $((SECONDS - t0)) -gt $((${duration%.*} + 120)) ]; then
    fail "sim_node did not end"
  fi
  sleep 2
done
rc=0
wait "$sim" || rc=$?
[ "$rc" -eq 0 ] || fail "sim_node exited with status $rc"
kill -0 "$controller" 2>/dev/null || fail "controller_node died"
[ -s "$work/sim.json" ] || fail "sim_node wrote no stats"

# The controller's last ~status (latched).
"$py" - "$work/controller_status.json" <<'EOF' || fail "no ~status from controller_node"
import json, sys
import rospy
from std_msgs.msg import String
rospy.init_node("soak_status", anonymous=True, disable_signals=True)
msg = rospy.wait_for_message("/controller_soak/status", String, timeout=10.0)
open(sys.argv[1], "w").write(msg.data)
EOF
stop "$controller"

"$py" - "$work" "$load_start" "$(uptime)" "$(nproc)" "$exercise" \
  "$rss_sim_start" "$rss_sim_end" "$rss_ctl_start" "$rss_ctl_end" "$scheduling" <<'EOF'
import json, os, sys, time
work, load_start, load_end, cores, exercise = sys.argv[1:6]
rss = [int(x) / 1024 for x in sys.argv[6:10]]
scheduling = sys.argv[10]
def text(name):
    try:
        return open(os.path.join(work, name)).read().strip()
    except OSError:
        return ""
def loop(node):
    """The loop thread from 5 s in to the end: run-queue wait per slice (µs), total (ms), involuntary switches."""
    a, b = text(f"loop_{node}_start.txt").split(), text(f"loop_{node}_end.txt").split()
    if len(a) < 4 or len(b) < 4:
        return "–"
    run, wait, slices, invol = (int(y) - int(x) for x, y in zip(a[:4], b[:4]))
    sp = lambda x: f"{x:,}".replace(",", " ")
    return (f"run-queue wait {wait / max(slices, 1) / 1e3:.1f} µs per slice ({sp(round(wait / 1e6))} ms in {sp(slices)} slices), "
            f"{sp(invol)} involuntary switches, on CPU {sp(round(run / 1e6))} ms")
sim = json.load(open(os.path.join(work, "sim.json")))
ctl = json.load(open(os.path.join(work, "controller_status.json")))
h = ctl["health"]
c = sim["cycles"]
def avg(text):
    return text.split("load average:")[-1].strip()
def n(x, d=0):
    return "–" if x is None else f"{x:,.{d}f}".replace(",", " ")
steps = max(c["steps"], 1)
non_finite = {
    "simulated state entries": sim["non_finite_states"],
    "commands refused by sim_node as non-finite": sim["commands_refused"]["by_class"].get("non_finite", 0),
    "states refused by the controller as non-finite": h["states_refused"]["by_class"].get("non_finite", 0),
    "steps refused by the simulator (non-finite result)": sim["refused_steps"],
}
sat_ctl = h["torque_limit_stats"]["saturated_steps"]
sat_sim = sim["actuators"]["saturated_steps"]
print(f"Soak, {time.strftime('%Y-%m-%d %H:%M')}, {cores} cores, exercise {exercise}, realtime 1 kHz, scheduling {scheduling}, "
      f"torque limits {h['torque_limits']} (controller) / {sim['torque_limits']} (simulator); "
      f"load average (1, 5, 15 min) at the start {avg(load_start)}, at the end {avg(load_end)}.")
print()
print("| figure | value |")
print("|---|---|")
print(f"| run | {n(sim['steps'])} steps in {sim['wall_s']:.1f} s ({sim['steps'] / sim['wall_s']:.1f} Hz) |")
print(f"| **missed cycles** (late, missed command, or both) | **{n(c['missed_cycles'])}** ({100 * c['missed_cycles'] / steps:.3f} %) of {n(c['steps'])} |")
print(f"| late cycles (latest {n(c['max_lateness_us'])} µs) / missed commands | {n(c['late_cycles'])} / {n(c['missed_commands'])} |")
print(f"| latency state k → command k, p50 / p99 / max | {n(c['latency_p50_us'])} / {n(c['latency_p99_us'])} / {n(c['latency_max_us'])} µs |")
print(f"| resident memory, sim_node, 5 s in → end | {rss[0]:.1f} → {rss[1]:.1f} MiB |")
print(f"| resident memory, controller_node, 5 s in → end | {rss[2]:.1f} → {rss[3]:.1f} MiB |")
print(f"| torque saturations by the controller's limiter, steps per joint | {sat_ctl} of {n(h['torque_limit_stats']['ticks'])} ticks |")
print(f"| worst τ_law / URDF effort per joint | {[round(x, 2) for x in h['torque_limit_stats']['worst_effort_ratio']]} |")
print(f"| torque saturations by the simulated actuators, steps per joint | {sat_sim} |")
print(f"| URDF position / velocity limits passed, states per joint | {h['joint_limits']['position_limit_steps']} / {h['joint_limits']['velocity_limit_steps']} |")
print(f"| realtime_priority / memory_locked, sim_node · controller_node | {sim.get('realtime_priority', '–')} / {sim.get('memory_locked', '–')} · "
      f"{h.get('realtime_priority', '–')} / {h.get('memory_locked', '–')} |")
print(f"| threads by policy (count, class, priority), sim_node · controller_node | {text('threads_sim.txt') or '–'} · {text('threads_controller.txt') or '–'} |")
print(f"| sim_node's loop thread, 5 s in → end | {loop('sim')} |")
print(f"| controller_node's loop thread, 5 s in → end | {loop('controller')} |")
print(f"| non-finite values | **{sum(non_finite.values())}** ({', '.join(f'{k} {v}' for k, v in non_finite.items())}) |")
if sum(non_finite.values()) != 0:
    sys.exit(1)
EOF
