#!/usr/bin/env bash
# Speed over ROS: sim_node and controller_node over loopback TCPROS.
#
#   scripts/bench_ros.sh              lockstep, then realtime
#   scripts/bench_ros.sh lockstep     only the lockstep runs
#   scripts/bench_ros.sh realtime     only the realtime runs
#
# Each run is made both ways in the same bench: with the nodes' own
# transport (`~lanes true`, the default) and with `~lanes false` (plain
# rosrust subscribers and publishers, docs/transport.md); the lockstep runs
# alternate between the two, and the table puts them side by side with
# their ratio.
#
# Environment: STEPS (lockstep steps, 20000), RUNS (lockstep runs per
# placement and transport, 3: the table gives the median and the range),
# PIN_CPU (the CPU of the pinned lockstep runs, default the last one; `none`
# skips them), DURATION (realtime seconds per transport, 60), BASELINE
# (seconds of the bare sleep loop, 10; 0 skips it), EXERCISE (2.1), LANES
# (the `~lanes` values to run, "true false"; one value runs one way only),
# KEEP=1 keeps the work folder (logs, JSON).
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
#            Per transport, twice: threads where the scheduler puts them, and both nodes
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
read -r -a lanes_values <<<"${LANES:-true false}"
for l in "${lanes_values[@]}"; do
  case "$l" in
    true | false) ;;
    *)
      echo "bench_ros.sh: LANES takes true and/or false, got \`$l'" >&2
      exit 2
      ;;
  esac
done
[ "${#lanes_values[@]}" -gt 0 ] || {
  echo "bench_ros.sh: LANES is empty" >&2
  exit 2
}
# The runs' names and files: lanes (the default transport) or rosrust.
tag() { if [ "$1" = true ]; then echo lanes; else echo rosrust; fi; }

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
      for l in "${lanes_values[@]}"; do
        run="${placement}_$(tag "$l")_$i"
        echo "bench_ros.sh: lockstep, $steps steps over TCPROS, $placement, ~lanes $l (run $i of $runs)" >&2
        start "controller_$run.log" "${pfx[@]}" "$bin/controller_node" "__name:=controller_$run" "${common[@]}" "_lanes:=$l"
        controller=$started
        start "sim_$run.log" "${pfx[@]}" "$bin/sim_node" "__name:=sim_$run" "${common[@]}" "_lanes:=$l" _mode:=lockstep \
          _real_time_factor:=0 "_steps:=$steps" "_stats_file:=$work/lockstep_$run.json"
        wait_for "$started" 600 || fail "sim_node (lockstep, ~lanes $l) failed or timed out"
        stop "$controller"
        [ -s "$work/lockstep_$run.json" ] || fail "sim_node wrote no stats"
      done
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
  node_params=("${common[@]}")
  for l in "${lanes_values[@]}"; do
    echo "bench_ros.sh: realtime, 1 kHz for $duration s, ~lanes $l" >&2
    common=("${node_params[@]}" "_lanes:=$l")
    start_realtime_pair "realtime_$(tag "$l")" "$duration" "$work/realtime_$(tag "$l").json"
    wait_for "$sim" $((${duration%.*} + 60)) || fail "sim_node (realtime, ~lanes $l) failed or timed out"
    stop "$controller"
    [ -s "$work/realtime_$(tag "$l").json" ] || fail "sim_node wrote no stats"
  done
  common=("${node_params[@]}")
fi

tags=()
for l in "${lanes_values[@]}"; do tags+=("$(tag "$l")"); done
"$py" - "$work" "$load_start" "$(uptime)" "$(nproc)" "$exercise" "$pin_cpu" "${tags[*]}" <<'EOF'
import glob, json, os, sys, time
work, load_start, load_end, cores, exercise, pin_cpu, tags = sys.argv[1:8]
tags = tags.split()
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
heads = {"lanes": "`~lanes true` (default)", "rosrust": "`~lanes false` (rosrust)"}
both = len(tags) == 2
print("| run | " + " | ".join(heads[t] for t in tags) + (" | ratio lanes ÷ rosrust |" if both else " |"))
print("|---|" + "---|" * (len(tags) + both))
def ratio(a, b, digits=2):
    return "–" if a is None or b is None or b == 0 else f"{a / b:.{digits}f}"
def row(label, cells, ratios=None):
    r = f" | {ratios}" if both else ""
    print(f"| {label} | " + " | ".join(cells) + r + " |")
where = {"free": "threads placed by the scheduler", "pinned": f"both nodes on CPU {pin_cpu} (taskset)"}
for placement in ("free", "pinned"):
    med = {}
    for t in tags:
        runs = sorted((json.load(open(p)) for p in glob.glob(os.path.join(work, f"lockstep_{placement}_{t}_*.json"))),
                      key=lambda r: r["steps_per_s"])
        if runs:
            med[t] = (runs[(len(runs) - 1) // 2], runs)
    if not med:
        continue
    cells, lats = [], []
    for t in tags:
        if t not in med:
            cells.append("–")
            lats.append("–")
            continue
        ls, runs = med[t]
        rate = ls["steps_per_s"]
        spread = f"; {len(runs)} runs: {n(runs[0]['steps_per_s'])} – {n(runs[-1]['steps_per_s'])}" if len(runs) > 1 else ""
        cells.append(f"**{n(rate)} steps/s** ({rate * ls['dt']:.1f}× real time{spread})")
        lats.append(lat(ls["cycles"]))
    get = lambda t, f: med[t][0][f] if t in med else None
    cyc = lambda t, k: med[t][0]["cycles"][k] if t in med else None
    steps_any = next(iter(med.values()))[0]["steps"]
    row(f"lockstep over TCPROS, {where[placement]}, {n(steps_any)} steps (median run)", cells,
        ratio(get("lanes", "steps_per_s"), get("rosrust", "steps_per_s")) + " (steps/s)")
    row("… its round trip, state k out → command k in, p50 / p99 / max", lats,
        " / ".join(ratio(cyc("lanes", k), cyc("rosrust", k)) for k in ("latency_p50_us", "latency_p99_us", "latency_max_us")))
rts = {t: load(f"realtime_{t}.json") for t in tags}
rts = {t: r for t, r in rts.items() if r}
if rts:
    c = {t: r["cycles"] for t, r in rts.items()}
    def cells(f):
        return [f(t) if t in rts else "–" for t in tags]
    def val(t, k):
        return c[t][k] if t in c else None
    def pct(t, k):
        return 100 * c[t][k] / max(c[t]["steps"], 1)
    wall = max(r["wall_s"] for r in rts.values())
    row(f"realtime 1 kHz, {wall:.0f} s: loop rate", cells(lambda t: f"{rts[t]['steps'] / rts[t]['wall_s']:.1f} Hz"), "")
    row("realtime: state k published → command k received, p50 / p99 / max", cells(lambda t: f"**{lat(c[t])}**"),
        " / ".join(ratio(val("lanes", k), val("rosrust", k)) for k in ("latency_p50_us", "latency_p99_us", "latency_max_us")))
    row("realtime: cycles counted (after the warm-up)", cells(lambda t: f"{n(c[t]['steps'])} (warm-up {n(c[t]['warmup_steps'])})"), "")
    row("realtime: late cycles (started > 1 period after the deadline; latest)",
        cells(lambda t: f"{n(c[t]['late_cycles'])} ({pct(t, 'late_cycles'):.3f} %; {n(c[t]['max_lateness_us'])} µs)"),
        ratio(val("lanes", "late_cycles"), val("rosrust", "late_cycles")))
    row("realtime: missed commands (command k not in when step k started)",
        cells(lambda t: f"{n(c[t]['missed_commands'])} ({pct(t, 'missed_commands'):.3f} %)"),
        ratio(val("lanes", "missed_commands"), val("rosrust", "missed_commands")))
    row("realtime: **missed cycles** (late, missed command, or both)",
        cells(lambda t: f"**{n(c[t]['missed_cycles'])}** ({pct(t, 'missed_cycles'):.3f} %)"),
        ratio(val("lanes", "missed_cycles"), val("rosrust", "missed_cycles")))
    if any(c[t]["unmatched"] or c[t]["not_kept"] for t in c):
        row("realtime: answers not matched / not kept", cells(lambda t: f"{c[t]['unmatched']} / {c[t]['not_kept']}"), "")
ip, base = load("in_process.json"), load("baseline.json")
if ip or base:
    print()
    print("| without the transport | figure |")
    print("|---|---|")
if ip:
    print(f"| lockstep in-process, controller_node `~sim:=in_process` (no transport) "
          f"| {n(ip['steps_per_s'])} steps/s ({ip['steps_per_s'] * ip['dt']:.1f}× real time) |")
if base:
    print(f"| baseline: a bare 1 kHz sleep loop, no ROS, {base['cycles'] / 1000:.0f} s: wake-ups > 1 period late "
          f"(latest {n(base['max_lateness_us'])} µs) | {n(base['late_cycles'])} "
          f"({100 * base['late_cycles'] / max(base['cycles'], 1):.3f} %) |")
EOF
