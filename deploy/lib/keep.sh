#!/usr/bin/env bash
# The keeper of one process of an experiment (started detached by deploy/lib/host.sh):
#
#   keep.sh RUN_DIR PROC MODEL RESUME HOST -- COMMAND...
#
# Runs COMMAND, its pid in RUN_DIR/pids/HOST/PROC.pid (its own in PROC.keeper). A process that
# exits 0 (its budget reached) or is stopped (SIGTERM to the keeper, which passes it on, or the
# PROC.stop marker of deploy/stop.sh and scale.sh) is not started again; one that dies otherwise
# (a signal such as SIGKILL, a crash, an error exit) is, after 1, 2, 4, 8, 8 s; after 5 restarts
# in a row that each ended within 30 s it stays down (PROC.exit holds its exit code). A learner
# (MODEL solver or setter) restarts with --resume when it has written a checkpoint in
# RUN_DIR/checkpoints/MODEL/ since this keeper started (or when RESUME is 1: the run was
# resumed), so its version counter continues; without one it starts fresh, and says so. Each
# decision is a line in RUN_DIR/launcher.log and in the process's own log.
set -uo pipefail
[[ $# -ge 7 && "$6" == -- ]] || { echo "usage: keep.sh RUN_DIR PROC MODEL RESUME HOST -- COMMAND..." >&2; exit 2; }
run_dir=$1 proc=$2 model=$3 resume=$4 host=$5
shift 6
cmd=("$@")
pids=$run_dir/pids/$host
mkdir -p "$pids"
echo $$ >"$pids/$proc.keeper"
marker=$pids/$proc.started
touch "$marker"
ckpt_dir=$run_dir/checkpoints/$model
log=$run_dir/$proc.log

say() {  # say MESSAGE [quiet]: a line in launcher.log and, unless quiet, in the process's own
          # log (written only while the process is down), in the processes' log format
  local now
  now=$(date -u +%H:%M:%S.%3N)
  echo "$(date -u +%Y-%m-%d) $now I launcher] $proc on $host: $1" >>"$run_dir/launcher.log"
  [[ "${2:-}" == quiet ]] || echo "$now I launcher] $proc on $host: $1" >>"$log"
}

child=0
stopping=0
on_stop() {
  stopping=1
  if [[ $child -gt 0 ]]; then kill -TERM "$child" 2>/dev/null || true; fi
}
trap on_stop TERM INT HUP

describe() {  # describe RC: how a process ended
  local rc=$1
  if [[ $rc -gt 128 ]]; then
    echo "exit $rc = $(kill -l $((rc - 128)) 2>/dev/null | sed 's/^/SIG/')"
  else
    echo "exit $rc"
  fi
}

# What the process printed to stderr that its log does not hold (a config error before the log
# opened, its exit error, a failed check, a crash report) goes to RUN_DIR/PROC.stderr, one block
# per run that has such a line.
keep_unlogged_stderr() {
  local offset=$1 run=$run_dir/$proc.stderr.run slice=$run_dir/$proc.stderr.slice left=$run_dir/$proc.stderr.left
  [[ -f "$run" ]] || return 0
  tail -c +$((offset + 1)) "$log" >"$slice" 2>/dev/null || : >"$slice"
  awk -v log_slice="$slice" 'FILENAME == log_slice { seen[$0] = 1; next } !($0 in seen)' "$slice" "$run" >"$left"
  if [[ -s "$left" ]]; then
    { echo "=== launcher $(date -u +%Y-%m-%dT%H:%M:%SZ): stderr lines not in $proc.log"; cat "$left"; } >>"$run_dir/$proc.stderr"
    say "printed to stderr what its log does not hold: $run_dir/$proc.stderr" quiet
  fi
  rm -f "$run" "$slice" "$left"
}

extra=()
[[ "$model" != - && "$resume" == 1 ]] && extra=(--resume)
quick=0
restarts=0
while :; do
  offset=$(stat -c %s "$log" 2>/dev/null || echo 0)
  started=$SECONDS
  "${cmd[@]}" "${extra[@]}" >"$run_dir/$proc.stderr.run" 2>&1 </dev/null &
  child=$!
  echo "$child" >"$pids/$proc.pid"
  [[ $stopping -eq 1 ]] && kill -TERM "$child" 2>/dev/null
  # wait returns early when a trapped signal arrives; wait until the process is gone, then once
  # more for its status.
  while kill -0 "$child" 2>/dev/null; do wait "$child" 2>/dev/null; done
  wait "$child" 2>/dev/null
  rc=$?
  keep_unlogged_stderr "$offset"
  if [[ $stopping -eq 1 || -f "$pids/$proc.stop" ]]; then
    say "stopped ($(describe "$rc"))" quiet
    echo "$rc" >"$pids/$proc.exit"
    exit 0
  fi
  if [[ $rc -eq 0 ]]; then
    say "finished (exit 0): not restarted" quiet
    echo 0 >"$pids/$proc.exit"
    exit 0
  fi
  if [[ $((SECONDS - started)) -lt 30 ]]; then quick=$((quick + 1)); else quick=1; fi
  if [[ $quick -gt 5 ]]; then
    say "died again ($(describe "$rc")) after 5 restarts in a row that each ended within 30 s: not restarted again"
    echo "$rc" >"$pids/$proc.exit"
    exit 1
  fi
  why="died ($(describe "$rc"))"
  if [[ "$model" != - ]]; then
    if [[ "$resume" == 1 || -n "$(find "$ckpt_dir" -maxdepth 1 -name 'ckpt-*.ssc' -newer "$marker" 2>/dev/null | head -n 1)" ]]; then
      resume=1
      extra=(--resume)
      newest=$(find "$ckpt_dir" -maxdepth 1 -name 'ckpt-*.ssc' 2>/dev/null | sort | tail -n 1)
      why="$why: restarting from its last checkpoint ($(basename "${newest:-none}"), --resume)"
    else
      extra=()
      why="$why before its first checkpoint: restarting fresh (no checkpoint of this run in $ckpt_dir)"
    fi
  else
    why="$why: restarting"
  fi
  delay=$((1 << (quick - 1)))
  [[ $delay -gt 8 ]] && delay=8
  say "$why in $delay s"
  restarts=$((restarts + 1))
  echo "$restarts" >"$pids/$proc.restarts"
  sleep "$delay" &
  wait $! 2>/dev/null
  kill $! 2>/dev/null
  if [[ $stopping -eq 1 || -f "$pids/$proc.stop" ]]; then
    say "stopped while waiting to restart" quiet
    echo "$rc" >"$pids/$proc.exit"
    exit 0
  fi
done
