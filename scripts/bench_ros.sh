#!/usr/bin/env bash
# Speed over ROS: sim_node and controller_node over loopback TCPROS.
#
#   scripts/bench_ros.sh              lockstep, then realtime
#   scripts/bench_ros.sh lockstep     only the lockstep runs
#   scripts/bench_ros.sh realtime     only the realtime run
#
# Environment: STEPS (lockstep steps, 20000), RUNS (lockstep runs per
# placement, 3: the table gives the median and the range), PIN_CPU (the CPU
# of the pinned lockstep runs, default the last one; `none` skips them),
# DURATION (realtime seconds, 60), BASELINE (seconds of the bare sleep loop,
# 10; 0 skips it), EXERCISE (2.1), KEEP=1 keeps the work folder (logs, JSON).
#
# Build the nodes first (scripts/build_ros.sh). The bench starts its own
# rosmaster on a free port, with its own ROS_HOME in a temporary folder, runs
# the node binaries directly (no roslaunch) and stops everything it started
# when it ends, however it ends.
#
# lockstep   sim_node (mode lockstep, real_time_factor 0: as fast as it goes)
#            and controller_node (standalone), exercise 2.1, STEPS steps.
#            steps/s = steps / wall time of sim_node's loop, from the first
#            state published after both sides connected to the last one.
#            Twice: threads where the scheduler puts them, and both nodes
#            pinned to one CPU (taskset; the nodes then block at once instead
#            of spinning, see ~spin_us). For comparison, the same steps in
#            controller_node ~sim:=in_process (the simulator in the
#            controller's loop: no transport at all).
# realtime   sim_node at 1 kHz on the wall clock for DURATION s, the
#            controller answering each state. sim_node (~stats_file) records:
#            latency   wall time from publishing state k to receiving the
#                      /command stamped like state k (timed when sim_node's
#                      loop reads it: between steps the loop waits in ppoll
#                      on the command socket); p50 / p99 nearest rank, and
#                      the max;
#            missed command  step k started (the step that applies the
#                      answer to state k, one period after state k went
#                      out) before that answer arrived, so it ran on the
#                      previous command;
#            late cycle      step k started more than one period (1 ms) after
#                      its deadline;
#            missed cycle    a step with a missed command, a late start, or
#                      both.
#            Counting starts at the first answered state (before it the
#            controller is still connecting: warm-up).
# baseline   the machine's own timer jitter: a bare 1 kHz sleep loop (Python,
#            no ROS, same deadline scheme) for BASELINE s, counting wake-ups
#            more than one period late. Late cycles at that rate are the
#            platform's, not ROS's.
# The figures are printed as a Markdown table, with the load average
# (uptime) at the start: on a shared machine they depend on it.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
parts="${1:-all}"
case "$parts" in
  all | lockstep | realtime) ;;
  *)
    echo "usage: $0 [all|lockstep|realtime]" >&2
    exit 2
    ;;
esac
steps="${STEPS:-20000}"
runs="${RUNS:-3}"
duration="${DURATION:-60}"
baseline="${BASELINE:-10}"
pin_cpu="${PIN_CPU:-$(($(nproc) - 1))}"
exercise="${EXERCISE:-2.1}"

tsc_script=bench_ros.sh
# shellcheck source=ros_procs.sh
source "$repo/scripts/ros_procs.sh"
# The figures are the release build's: scripts/test.sh links its `ci`
# build instead (scripts/build_ros.sh --profile ci).
if [ "$(readlink -f "$bin/sim_node")" != "$(readlink -f "$target/release/sim_node")" ]; then
  fail "$bin/sim_node is not the release build ($(readlink -f "$bin/sim_node")); run scripts/build_ros.sh"
fi
load_start="$(uptime)"
urdf="$repo/urdf/ur5.urdf"
# Private parameters stay on the master after a node ends: each run has its
# own node names, so no run inherits another's settings.
common=("_exercise:=$exercise" "_urdf_file:=$urdf")

if [ "$parts" != realtime ]; then
  placements=(free)
  [ "$pin_cpu" != none ] && placements+=(pinned)
  for placement in "${placements[@]}"; do
    pfx=()
    [ "$placement" = pinned ] && pfx=(taskset -c "$pin_cpu")
    for i in $(seq "$runs"); do
      run="${placement}_$i"
      echo "bench_ros.sh: lockstep, $steps steps over TCPROS, $placement (run $i of $runs)" >&2
      start "controller_$run.log" "${pfx[@]}" "$bin/controller_node" "__name:=controller_$run" "${common[@]}"
      controller=$started
      start "sim_$run.log" "${pfx[@]}" "$bin/sim_node" "__name:=sim_$run" "${common[@]}" _mode:=lockstep \
        _real_time_factor:=0 "_steps:=$steps" "_stats_file:=$work/lockstep_$run.json"
      wait_for "$started" 600 || fail "sim_node (lockstep) failed or timed out"
      stop "$controller"
      [ -s "$work/lockstep_$run.json" ] || fail "sim_node wrote no stats"
    done
  done

  echo "bench_ros.sh: lockstep, $steps steps in-process (no transport)" >&2
  start in_process.log "$bin/controller_node" __name:=controller_in_process "${common[@]}" _sim:=in_process \
    _mode:=lockstep _real_time_factor:=0 "_steps:=$steps" \
    "_stats_file:=$work/in_process.json"
  wait_for "$started" 600 || fail "controller_node (in_process) failed or timed out"
  [ -s "$work/in_process.json" ] || fail "controller_node wrote no stats"
fi

if [ "$parts" != lockstep ] && [ "${baseline%.*}" -gt 0 ]; then
  echo "bench_ros.sh: baseline, a bare 1 kHz sleep loop for $baseline s" >&2
  "$py" - "$baseline" "$work/baseline.json" <<'EOF'
import json, sys, time
seconds, out = float(sys.argv[1]), sys.argv[2]
period = 1e-3
n = int(seconds / period)
late = 0
worst = 0.0
t0 = time.perf_counter()
for k in range(1, n + 1):
    deadline = t0 + k * period
    while (left := deadline - time.perf_counter()) > 0:
        time.sleep(left)
    lateness = time.perf_counter() - deadline
    late += lateness > period
    worst = max(worst, lateness)
json.dump({"cycles": n, "late_cycles": late, "max_lateness_us": worst * 1e6}, open(out, "w"))
EOF
fi

if [ "$parts" != lockstep ]; then
  echo "bench_ros.sh: realtime, 1 kHz for $duration s" >&2
  start_realtime_pair realtime "$duration" "$work/realtime.json"
  wait_for "$sim" $((${duration%.*} + 60)) || fail "sim_node (realtime) failed or timed out"
  stop "$controller"
  [ -s "$work/realtime.json" ] || fail "sim_node wrote no stats"
fi

"$py" - "$work" "$load_start" "$(uptime)" "$(nproc)" "$exercise" "$pin_cpu" <<'EOF'
import glob, json, os, sys, time
work, load_start, load_end, cores, exercise, pin_cpu = sys.argv[1:7]
def load(name):
    p = os.path.join(work, name)
    return json.load(open(p)) if os.path.exists(p) else None
def n(x, digits=0):
    return "–" if x is None else f"{x:,.{digits}f}".replace(",", " ")
def lat(c):
    return " / ".join(n(c[k]) for k in ("latency_p50_us", "latency_p99_us", "latency_max_us")) + " µs"
def avg(text):
    return text.split("load average:")[-1].strip()
print(f"Speed over ROS, {time.strftime('%Y-%m-%d %H:%M')}, {cores} cores, "
      f"exercise {exercise}; load average (1, 5, 15 min) at the start {avg(load_start)}, "
      f"at the end {avg(load_end)}.")
print()
print("| run | figure |")
print("|---|---|")
ip, rt, base = load("in_process.json"), load("realtime.json"), load("baseline.json")
where = {"free": "threads placed by the scheduler", "pinned": f"both nodes on CPU {pin_cpu} (taskset)"}
for placement in ("free", "pinned"):
    runs = sorted((json.load(open(p)) for p in glob.glob(os.path.join(work, f"lockstep_{placement}_*.json"))),
                  key=lambda r: r["steps_per_s"])
    if not runs:
        continue
    ls = runs[(len(runs) - 1) // 2]
    rate = ls["steps_per_s"]
    spread = f"; {len(runs)} runs: {n(runs[0]['steps_per_s'])} – {n(runs[-1]['steps_per_s'])}" if len(runs) > 1 else ""
    print(f"| lockstep over TCPROS, {where[placement]}, {n(ls['steps'])} steps{' (median run)' if len(runs) > 1 else ''} "
          f"| **{n(rate)} steps/s** ({rate * ls['dt']:.1f}× real time{spread}) |")
    print(f"| … its round trip, state k out → command k in, p50 / p99 / max | {lat(ls['cycles'])} |")
if ip:
    print(f"| lockstep in-process, controller_node `~sim:=in_process` (no transport) "
          f"| {n(ip['steps_per_s'])} steps/s ({ip['steps_per_s'] * ip['dt']:.1f}× real time) |")
if rt:
    c = rt["cycles"]
    steps = max(c["steps"], 1)
    hz = rt["steps"] / rt["wall_s"]
    print(f"| realtime 1 kHz, {rt['wall_s']:.0f} s: loop rate | {hz:.1f} Hz |")
    print(f"| realtime: state k published → command k received, p50 / p99 / max | **{lat(c)}** |")
    print(f"| realtime: cycles counted (after {n(c['warmup_steps'])} warm-up) | {n(c['steps'])} |")
    print(f"| realtime: late cycles (started > 1 period after the deadline; latest {n(c['max_lateness_us'])} µs) "
          f"| {n(c['late_cycles'])} |")
    print(f"| realtime: missed commands (command k not in when step k started) | {n(c['missed_commands'])} |")
    print(f"| realtime: **missed cycles** (late, missed command, or both) "
          f"| **{n(c['missed_cycles'])}** ({100 * c['missed_cycles'] / steps:.3f} %) |")
    if c["unmatched"] or c["not_kept"]:
        print(f"| realtime: answers not matched / not kept | {c['unmatched']} / {c['not_kept']} |")
if base:
    print(f"| baseline: a bare 1 kHz sleep loop, no ROS, {base['cycles'] / 1000:.0f} s: wake-ups > 1 period late "
          f"(latest {n(base['max_lateness_us'])} µs) | {n(base['late_cycles'])} "
          f"({100 * base['late_cycles'] / max(base['cycles'], 1):.3f} %) |")
EOF
