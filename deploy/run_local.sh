#!/usr/bin/env bash
# The main job on one machine: 1 solver_learner + N actors on localhost (+ 1 setter_learner
# when actor.goal_source is setter), in the DDS partition of experiment.name. Shows the
# learners' progress, stops everything at the end (the solver learner reaching
# learner.max_updates, or every actor reaching actor.max_frames) or on Ctrl-C, and leaves
# metrics, logs and, in runs/<name>/, learning_curve.png (+ curriculum.png, the setter's density
# over training with the room outlined, and calibration.png, solver success per desired
# feasibility, for the setter).
#
#   deploy/run_local.sh CONFIG [--actors N] [--resume] [--set key=value ...]
#
# Binaries: $SSC_BIN (default: build/release/bin, else build/ci/bin; with neither, it installs
# the dependencies and builds the release preset first, one status line each, their full
# output in build/setup.log).
set -euo pipefail
cd "$(dirname "$0")/.."

usage() { echo "usage: $0 CONFIG [--actors N] [--resume] [--set key=value ...]" >&2; exit 2; }
[[ $# -ge 1 ]] || usage
config=$1; shift
[[ -f "$config" ]] || { echo "run_local: config '$config' not found" >&2; exit 2; }
actors=2
resume=()
sets=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --actors) [[ $# -ge 2 ]] || usage; actors=$2; shift 2 ;;
    --actors=*) actors=${1#--actors=}; shift ;;
    --resume) resume=(--resume); shift ;;
    --set) [[ $# -ge 2 ]] || usage; sets+=(--set "$2"); shift 2 ;;
    --set=*) sets+=(--set "${1#--set=}"); shift ;;
    *) echo "run_local: unknown argument '$1'" >&2; usage ;;
  esac
done
[[ "$actors" =~ ^[0-9]+$ && "$actors" -ge 1 && "$actors" -le 64 ]] || { echo "run_local: --actors must be 1..64, got '$actors'" >&2; exit 2; }

bin=${SSC_BIN:-}
if [[ -z "$bin" ]]; then
  for d in build/release/bin build/ci/bin; do [[ -x "$d/solver_learner" ]] && { bin=$d; break; }; done
fi
if [[ -z "$bin" ]]; then
  # A fresh clone: install what is missing and build the release preset once, quietly.
  mkdir -p build
  setup_log=$PWD/build/setup.log
  : >"$setup_log"
  step() {  # step MESSAGE COMMAND...: one status line; the command's output goes to $setup_log
    local message=$1 t0=$SECONDS
    shift
    printf 'run_local: %s... ' "$message"
    echo "=== $message: $*" >>"$setup_log"
    if "$@" >>"$setup_log" 2>&1; then
      echo "done ($((SECONDS - t0)) s)"
    else
      echo "failed"
      echo "run_local: the last lines of $setup_log:" >&2
      tail -n 25 "$setup_log" >&2
      echo "run_local: '$message' failed; the full output is in $setup_log" >&2
      exit 1
    fi
  }
  echo "run_local: no build found, setting up (output in $setup_log)"
  step "installing dependencies" deploy/install_deps.sh
  step "configuring release" cmake --preset release
  step "building release" cmake --build --preset release --target solver_learner setter_learner actor plot_metrics plot_curriculum
  bin=build/release/bin
fi
for exe in solver_learner setter_learner actor plot_metrics plot_curriculum; do
  [[ -x "$bin/$exe" ]] || { echo "run_local: '$bin/$exe' missing: build first (cmake --preset release && cmake --build --preset release) or set SSC_BIN" >&2; exit 2; }
done

# experiment.name / experiment.run_root of the effective config (YAML, --set, schema defaults),
# asked of a process: every process reads the same schema. A bad config fails here, naming it.
exp=$("$bin/solver_learner" --config "$config" "${sets[@]}" --get experiment.name --get experiment.run_root \
  --get actor.goal_source) || exit 2
{ read -r name; read -r root; read -r goal_source; } <<<"$exp"
run_dir="$root/$name"
mkdir -p "$run_dir"
with_setter=0
[[ "$goal_source" == setter ]] && with_setter=1
echo "run_local: experiment '$name' -> $run_dir, 1 solver_learner$([[ $with_setter == 1 ]] && echo " + 1 setter_learner") + $actors actors (goals: $goal_source)"

pids=()
stop_all() {
  local sig=$1
  for p in "${pids[@]}"; do kill -"$sig" "$p" 2>/dev/null || true; done
}
finish() {
  # SIGTERM everyone, wait up to 10 s, then SIGKILL what is left.
  stop_all TERM
  for _ in $(seq 100); do
    local alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [[ $alive -eq 0 ]] && break
    sleep 0.1
  done
  stop_all KILL
  wait 2>/dev/null || true
}
# Each process writes its own log, runs/<name>/<process>.log, and the same lines to stderr. Of
# its stderr the launcher keeps only what the log does not hold (what the process printed
# before its log opened, e.g. a config error, its exit error, a failed check or a crash report)
# in <process>.stderr, written only when there is such a line (keep_unlogged_stderr).
procs=()
declare -A log_offset
launch_prep() {  # launch_prep PROCESS: remembers where this run's lines start in its log
  procs+=("$1")
  log_offset[$1]=$(stat -c %s "$run_dir/$1.log" 2>/dev/null || echo 0)
  : >"$run_dir/$1.stderr.run"
}
keep_unlogged_stderr() {
  sleep 0.2  # the learners' tee writes what it still holds once their stderr closes
  local p run slice left
  for p in "${procs[@]}"; do
    run=$run_dir/$p.stderr.run
    [[ -f "$run" ]] || continue
    slice=$run_dir/$p.stderr.log_slice
    left=$run_dir/$p.stderr.left
    tail -c +$((${log_offset[$p]} + 1)) "$run_dir/$p.log" >"$slice" 2>/dev/null || : >"$slice"
    awk -v log_slice="$slice" 'FILENAME == log_slice { seen[$0] = 1; next } !($0 in seen)' "$slice" "$run" >"$left"
    if [[ -s "$left" ]]; then
      { echo "=== run_local $(date -u +%Y-%m-%dT%H:%M:%SZ): stderr lines not in $p.log"; cat "$left"; } >>"$run_dir/$p.stderr"
      echo "run_local: $p printed to stderr what its log does not hold: $run_dir/$p.stderr"
    fi
    rm -f "$run" "$slice" "$left"
  done
}
trap 'echo "run_local: interrupted, stopping"; finish; keep_unlogged_stderr; exit 130' INT TERM

launch_prep solver_learner
"$bin/solver_learner" --config "$config" "${sets[@]}" "${resume[@]}" 2> >(tee -a "$run_dir/solver_learner.stderr.run" >&2) &
learner=$!
pids+=("$learner")
if [[ $with_setter == 1 ]]; then
  launch_prep setter_learner
  "$bin/setter_learner" --config "$config" "${sets[@]}" "${resume[@]}" 2> >(tee -a "$run_dir/setter_learner.stderr.run" >&2) &
  pids+=($!)
fi
actor_pids=()
for ((i = 0; i < actors; i++)); do
  launch_prep "actor_$i"
  "$bin/actor" --config "$config" "${sets[@]}" --id "$i" 2>>"$run_dir/actor_$i.stderr.run" &
  actor_pids+=($!)
  pids+=($!)
done

# Ends when the learner exits (max_updates) or every actor has (max_frames).
status=0
while true; do
  if ! kill -0 "$learner" 2>/dev/null; then
    wait "$learner" || status=$?
    echo "run_local: solver_learner finished (exit $status), stopping the others"
    break
  fi
  alive=0
  for p in "${actor_pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=$((alive + 1)); done
  if [[ $alive -eq 0 ]]; then
    echo "run_local: every actor finished its frame budget, stopping the learner"
    break
  fi
  sleep 1
done
finish
keep_unlogged_stderr

"$bin/plot_metrics" --out "$run_dir/learning_curve.png" --x frames --title "$name" \
  --panel "success_eval,success_$goal_source;loss.total,loss.policy,loss.baseline;entropy;policy_lag.mean,policy_lag.max" \
  "$run_dir/solver_learner.metrics.jsonl" && echo "run_local: learning curve: $run_dir/learning_curve.png" \
  || echo "run_local: no learning curve (no learner metrics yet)"
if [[ $with_setter == 1 ]]; then
  if [[ -s "$run_dir/setter_density.jsonl" ]]; then
    "$bin/plot_curriculum" --config "$config" "${sets[@]}" "$run_dir/setter_density.jsonl" --out "$run_dir/curriculum.png" \
      2>/dev/null && echo "run_local: curriculum heat map: $run_dir/curriculum.png" \
      || echo "run_local: no curriculum heat map (plot_curriculum failed)"
  else
    echo "run_local: no curriculum heat map (setter.density_every_updates is 0 or no snapshot yet)"
  fi
  # x: env steps (frames) once the setter learner's lines carry them, else its updates.
  "$bin/plot_metrics" --out "$run_dir/calibration.png" --title "$name: solver success by desired feasibility f" \
    --panel "calibration.f000_025.success,calibration.f025_050.success,calibration.f050_075.success,calibration.f075_100.success;judge.loss;judge.auc;setter_entropy,uniform_entropy" \
    "$run_dir/setter_learner.metrics.jsonl" && echo "run_local: calibration: $run_dir/calibration.png" \
    || echo "run_local: no calibration plot (no setter metrics yet)"
fi
echo "run_local: metrics and logs in $run_dir/"
exit "$status"
