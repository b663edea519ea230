#!/usr/bin/env bash
# The main job (README's run command): fly the default scenario (non-rolling frame, 1 Hz spin) with
# sim_node and record it with recorder_node; shows the progress once a second (sim time, phase,
# height, speed, Mach, messages recorded), then where the results are and the summary.
#
#   bash scripts/run.sh                 real time (about 5 minutes of wall time)
#   bash scripts/run.sh --fast          as fast as possible (same as RTF=0)
#   RTF=5 bash scripts/run.sh           any real_time_factor
#   bash scripts/run.sh --output DIR    results under DIR (default: runs/ of this checkout, or $OUTPUT_DIR)
#   bash scripts/run.sh -- -p publish_rate_hz:=50    extra sim_node parameters after --
#
# No ROS installation needed (the venv holds the ROS 2 wheels); DDS discovery stays on loopback
# with a domain id of this run's own (scripts/ros_env.sh). Exit status: 0 when the flight reached
# impact and both nodes ended cleanly; non-zero if either node failed or the flight did not end in
# an impact.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

rtf="${RTF:-1.0}"
output_dir="${OUTPUT_DIR:-$root/runs}"
sim_extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --fast) rtf=0 ;;
    --rtf) shift; rtf="${1:?--rtf needs a value}" ;;
    --output) shift; output_dir="${1:?--output needs a directory}" ;;
    --) shift; sim_extra=("$@"); break ;;
    -h|--help) sed -n '2,15p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "run.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

# ROS parameters are typed: real_time_factor is a double, so 0 must be passed as 0.0.
case "$rtf" in *.*|*e*|*E*) ;; *) rtf="$rtf.0" ;; esac

bash "$root/scripts/bootstrap.sh"
# shellcheck source=ros_env.sh
. "$root/scripts/ros_env.sh"
py="$root/.venv/bin/python"
logs="$(mktemp -d "${TMPDIR:-/tmp}/aerobee_run.XXXXXX")"
rec_pid=''
sim_pid=''

# SIGTERM, not SIGINT: a non-interactive shell starts background jobs with SIGINT ignored.
stop_pid() {  # stop_pid PID: SIGTERM, then SIGKILL after 10 s; returns the exit status
  kill -TERM "$1" 2>/dev/null || true
  for _ in $(seq 100); do kill -0 "$1" 2>/dev/null || break; sleep 0.1; done
  if kill -0 "$1" 2>/dev/null; then
    echo "run.sh: process $1 ignored SIGTERM for 10 s; killing it" >&2
    kill -KILL "$1" 2>/dev/null || true
  fi
  local status=0
  wait "$1" 2>/dev/null || status=$?
  return "$status"
}
stop_nodes() {
  for pid in $sim_pid $rec_pid; do stop_pid "$pid" || true; done
}
trap 'echo "run.sh: interrupted, stopping the nodes" >&2; stop_nodes; exit 130' INT TERM

# The recorder starts first, so its subscriptions exist before sim_node publishes the first sample.
# It paces sim_node (pace:=true / pace_subscribers:=1, aerobee_sim/interface/pacing.py): sim_node never
# runs more than 50 ticks ahead of what the recorder has taken, so nothing is lost at any speed.
"$py" -m aerobee_sim.ros.recorder_node --ros-args -p "output_dir:=$output_dir" \
  -p progress_period_s:=1.0 -p pace:=true \
  >"$logs/recorder.out" 2>"$logs/recorder.log" &
rec_pid=$!
run_dir=''
for _ in $(seq 300); do
  run_dir="$(sed -n 's/^recorder_node: recording to //p' "$logs/recorder.out")"
  [ -n "$run_dir" ] && break
  if ! kill -0 "$rec_pid" 2>/dev/null; then
    cat "$logs/recorder.log" >&2
    wait "$rec_pid" || exit $?
    exit 1
  fi
  sleep 0.1
done
[ -n "$run_dir" ] || { echo "run.sh: recorder_node did not start" >&2; stop_nodes; exit 1; }
echo "run.sh: recording to $run_dir (logs in $logs)"

echo "run.sh: sim_node on the default scenario, real_time_factor $rtf"
"$py" -m aerobee_sim.ros.sim_node --ros-args -p frame:=non_rolling -p "real_time_factor:=$rtf" \
  -p wait_for_subscribers:=1 -p pace_subscribers:=1 \
  "${sim_extra[@]}" >"$logs/sim_node.out" 2>"$logs/sim_node.log" &
sim_pid=$!

# The recorder ends by itself after the impact event; sim_node ending first is a failure.
# A watchdog bounds the wait (a flight takes about 290 s of sim time) so nothing hangs forever.
limit_s="$("$py" -c 'import sys; r = float(sys.argv[1]); print(int(600 if r == 0 else 1.5 * 300 / r + 120))' "$rtf")"
start_s=$SECONDS
sim_status=''
# Live progress, once a second (the recorder prints it): one line rewritten in place on a
# terminal, plain lines otherwise (a log file, CI).
last_progress=''
show_progress() {
  local line
  line="$(grep '^progress: ' "$logs/recorder.out" | tail -n 1 || true)"
  [ -n "$line" ] && [ "$line" != "$last_progress" ] || return 0
  last_progress="$line"
  if [ -t 1 ]; then printf '\r\033[K%s' "${line#progress: }"; else echo "${line#progress: }"; fi
}
end_progress() { if [ -t 1 ] && [ -n "$last_progress" ]; then echo; fi; }
while kill -0 "$rec_pid" 2>/dev/null; do
  show_progress
  if [ $((SECONDS - start_s)) -gt "$limit_s" ]; then
    end_progress
    echo "run.sh: no impact after $limit_s s of wall time; stopping both nodes" >&2
    tail -n 5 "$logs/sim_node.log" >&2
    stop_nodes
    exit 1
  fi
  if [ -z "$sim_status" ] && ! kill -0 "$sim_pid" 2>/dev/null; then
    set +e; wait "$sim_pid"; sim_status=$?; set -e
    end_progress
    echo "run.sh: sim_node exited early (status $sim_status):" >&2
    tail -n 20 "$logs/sim_node.log" >&2
    kill -TERM "$rec_pid" 2>/dev/null || true
  fi
  sleep 0.5
done
set +e; wait "$rec_pid"; rec_status=$?; set -e
show_progress
end_progress
if [ -z "$sim_status" ]; then
  sim_status=0
  stop_pid "$sim_pid" || sim_status=$?
fi
rec_pid=''; sim_pid=''

summary="$run_dir/summary.json"
if [ ! -f "$summary" ]; then
  echo "run.sh: no summary written (recorder status $rec_status):" >&2
  tail -n 20 "$logs/recorder.log" >&2
  exit 1
fi
"$py" - "$summary" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
def f(x, fmt):
    return 'n/a' if x is None else format(x, fmt)
print(f"\nresults: {s['run_dir']}")
print(f"  bag   {s['files']['bag']}\n  csv   {s['files']['csv']}")
for p in s['files']['plots']:
    print(f"  plot  {p}")
print(f"stopped by: {s['stopped_by']}")
for e in s['events']:
    print(f"  {e['event']:<12} t = {f(e['t_s'], '9.3f')} s")
print(f"apogee {f(s['apogee_m'], '.1f')} m above the WGS84 ellipsoid at t = {f(s['t_apogee_s'], '.2f')} s"
      f" ({f(s['apogee_height_above_launch_m'], '.1f')} m above the launch point)")
print(f"max Mach {f(s['max_mach'], '.3f')}, impact range {f(s['impact_range_m'], '.1f')} m")
print(f"samples written {s['samples_written']}, messages received {s['messages_received']}, "
      f"dropped {s['messages_dropped']}, gaps {s['gaps_detected']}")
PY

status=0
[ "$rec_status" -eq 0 ] || { echo "run.sh: recorder_node failed (status $rec_status)" >&2; status=1; }
[ "$sim_status" -eq 0 ] || { echo "run.sh: sim_node failed (status $sim_status)" >&2; status=1; }
stopped_by="$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["stopped_by"])' "$summary")"
[ "$stopped_by" = impact ] || { echo "run.sh: the flight did not end in an impact ($stopped_by)" >&2; status=1; }
exit "$status"
