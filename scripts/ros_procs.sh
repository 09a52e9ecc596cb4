# Shared by the scripts that run the nodes without roslaunch
# (bench_ros.sh, soak.sh): sourced, not run. Before sourcing, set repo (the
# repository) and tsc_script (the script's name, for messages and the work
# folder).
#
# Gives: setup.bash sourced, $bin (the built nodes, checked), $py (Debian's
# python3, with rospy), $work (a temporary folder, removed at exit unless KEEP=1), its
# ROS_HOME, a rosmaster of its own on a free port ($ROS_MASTER_URI,
# $master_pid), start LOG CMD... (background, output to $work/LOG, pid in
# $started, stopped in reverse order at exit), stop PID, wait_for PID
# SECONDS, wait_for_publisher TOPIC, fail MESSAGE, start_realtime_pair NAME
# SECONDS STATS (controller_node, then sim_node in realtime mode for SECONDS
# writing ~stats_file STATS, both named NAME; pids in $controller, $sim;
# "${common[@]}" are the params of both, "${node_prefix[@]}", if set, a
# command both run under, e.g. (chrt -f 50)).

# shellcheck source=../setup.bash
source "$repo/setup.bash"
target="${CARGO_TARGET_DIR:-$repo/build}"
case "$target" in
  /*) ;;
  *) target="$PWD/$target" ;;
esac
bin="$repo/devel/lib/task_space_control"
for b in sim_node controller_node; do
  if [ ! -x "$bin/$b" ]; then
    echo "${tsc_script:-ros}: $bin/$b missing; run scripts/build_ros.sh" >&2
    exit 1
  fi
done
py=/usr/bin/python3

work="$(mktemp -d "${TMPDIR:-/tmp}/${tsc_script:-ros}.XXXXXX")"
export ROS_HOME="$work/ros_home"
mkdir -p "$ROS_HOME"
unset ROS_IP
export ROS_HOSTNAME=localhost

# Every process started here, stopped in reverse order on exit.
pids=()
stop() {
  local pid=$1 i
  kill -0 "$pid" 2>/dev/null || return 0
  kill -INT "$pid" 2>/dev/null || true
  for i in $(seq 50); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  if kill -0 "$pid" 2>/dev/null; then
    kill -KILL "$pid" 2>/dev/null || true
  fi
  wait "$pid" 2>/dev/null || true
}
cleanup() {
  local i
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    stop "${pids[i]}"
  done
  pids=()
  if [ "${KEEP:-0}" = 1 ]; then
    echo "${tsc_script:-ros}: logs and JSON kept in $work" >&2
  else
    rm -rf "$work"
  fi
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# Starts "$@" in the background, output to the log $1 (in $work); the pid
# goes to $started.
started=
start() {
  local log="$work/$1"
  shift
  "$@" >"$log" 2>&1 &
  started=$!
  pids+=("$started")
}

# Waits up to $2 s for process $1 to end; its exit status, or 124 on timeout.
wait_for() {
  local pid=$1 limit=$2 t0=$SECONDS
  while kill -0 "$pid" 2>/dev/null; do
    if [ $((SECONDS - t0)) -ge "$limit" ]; then
      return 124
    fi
    sleep 0.2
  done
  local rc=0
  wait "$pid" || rc=$?
  return "$rc"
}

# Waits up to 10 s until the master lists a publisher of topic $1.
wait_for_publisher() {
  "$py" - "$ROS_MASTER_URI" "$1" <<'EOF'
import sys, time, xmlrpc.client
master = xmlrpc.client.ServerProxy(sys.argv[1])
for _ in range(100):
    try:
        code, _, (pubs, _, _) = master.getSystemState("/tsc_script")
        if code == 1 and any(t == sys.argv[2] and nodes for t, nodes in pubs):
            sys.exit(0)
    except OSError:
        pass
    time.sleep(0.1)
sys.exit(1)
EOF
}

fail() {
  echo "${tsc_script:-ros}: $1; logs:" >&2
  tail -n 20 "$work"/*.log >&2 || true
  exit 1
}

port="$("$py" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://localhost:$port"
start master.log rosmaster --core -p "$port"
master_pid=$started
"$py" - "$ROS_MASTER_URI" <<'EOF' || fail "rosmaster did not come up"
import sys, time, xmlrpc.client
for _ in range(100):
    try:
        xmlrpc.client.ServerProxy(sys.argv[1]).getPid("/tsc_script")
        sys.exit(0)
    except OSError:
        time.sleep(0.1)
sys.exit(1)
EOF
kill -0 "$master_pid" || fail "rosmaster exited"


start_realtime_pair() {
  local name=$1 seconds=$2 stats=$3
  # ${node_prefix[@]}, if set: a command the nodes run under (chrt -f 50).
  start "controller_$name.log" ${node_prefix[@]+"${node_prefix[@]}"} "$bin/controller_node" "__name:=controller_$name" "${common[@]}"
  controller=$started
  wait_for_publisher /command || fail "controller_node did not advertise /command"
  start "sim_$name.log" ${node_prefix[@]+"${node_prefix[@]}"} "$bin/sim_node" "__name:=sim_$name" "${common[@]}" _mode:=realtime \
    "_duration:=$seconds" "_stats_file:=$stats"
  sim=$started
}
