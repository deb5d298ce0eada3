#!/usr/bin/env bash
# The main job on one machine: 1 solver_learner + N actors on localhost (+ 1 setter_learner
# when actor.goal_source is setter or goal_gan), in the DDS partition of experiment.name: deploy/launch.sh
# on this machine (each process under a keeper that restarts it if it dies), then the plots. Shows the
# learners' progress, stops everything at the end (the solver learner reaching
# learner.max_updates, or every actor reaching actor.max_frames) or on Ctrl-C, and leaves
# metrics, logs and, in runs/<name>/, learning_curve.png (+ curriculum.png, the setter's density
# over training with the room outlined, and calibration.png, solver success per desired
# feasibility, for the setter; goal_gan.png, the share of intermediate goals and the GAN losses, for
# the Goal GAN).
#
#   deploy/run_local.sh CONFIG [--actors N] [--resume] [--set key=value ...]
#
# Binaries: $SSC_BIN (default: build/release/bin, else build/ci/bin; with neither, it installs
# the dependencies and builds the release preset first, one status line each, their full
# output in build/setup.log).
set -euo pipefail
SSC_TOOL=run_local
source "$(dirname "$0")/lib/common.sh"
cd "$SSC_REPO"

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

bin=$(find_bin "${SSC_BIN:-}")
for exe in plot_metrics plot_curriculum; do
  [[ -x "$bin/$exe" ]] || { echo "run_local: '$bin/$exe' missing: build first (cmake --preset release && cmake --build --preset release) or set SSC_BIN" >&2; exit 2; }
done
exp=$("$bin/solver_learner" --config "$config" "${sets[@]}" --get experiment.name --get experiment.run_root \
  --get actor.goal_source) || exit 2
{ read -r name; read -r root; read -r goal_source; } <<<"$exp"
run_dir="$root/$name"
with_setter=0
[[ "$goal_source" == setter || "$goal_source" == goal_gan ]] && with_setter=1

# launch.sh follows the run and stops it at its end or on Ctrl-C (the terminal's SIGINT reaches
# it too); the plots follow a run that ended by itself.
trap ':' INT
status=0
deploy/launch.sh "$config" --actors "$actors" "${resume[@]}" "${sets[@]}" --bin "$bin" --grace 10 || status=$?
trap - INT
[[ $status -eq 130 ]] && exit 130

"$bin/plot_metrics" --out "$run_dir/learning_curve.png" --x frames --title "$name" \
  --panel "success_eval,success_$goal_source;loss.total,loss.policy,loss.baseline;entropy;policy_lag.mean,policy_lag.max" \
  "$run_dir/solver_learner.metrics.jsonl" && echo "run_local: learning curve: $run_dir/learning_curve.png" \
  || echo "run_local: no learning curve (no learner metrics yet)"
if [[ "$goal_source" == goal_gan ]]; then
  "$bin/plot_metrics" --out "$run_dir/goal_gan.png" --title "$name: Goal GAN" \
    --panel "goal_gan.intermediate_fraction;gan.d_loss,gan.g_loss;gan.d_labelled,gan.d_generated" \
    "$run_dir/setter_learner.metrics.jsonl" && echo "run_local: Goal GAN: $run_dir/goal_gan.png" \
    || echo "run_local: no Goal GAN plot (no setter_learner metrics yet)"
elif [[ $with_setter == 1 ]]; then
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
