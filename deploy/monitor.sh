#!/usr/bin/env bash
# Every process of experiment NAME, live, from any host of it: role, host, pid, uptime, state,
# frames/s, parameter version, policy lag, queue, rejected samples, last error, and the
# learners' headline figures (eval success; judge loss, AUC and calibration). A process that
# stops reporting stays in the table as lost. Redraws every second until Ctrl-C; --once listens
# 3 heartbeat periods and prints the table once (fixed columns, one process per line; --json:
# one JSON object) for scripts and tests.
#
#   deploy/monitor.sh NAME [--config FILE] [--once] [--json] [--set key=value ...]
#
# The experiment's domain and transport (interface, hosts file) come from --config FILE, else
# from the effective config a process of NAME left on this host (runs/NAME/config.<process>.txt,
# under $SSC_RUN_ROOT, default runs), else the defaults (localhost, domain 0).
# Binaries: $SSC_BIN (default: build/release/bin, else build/ci/bin).
set -euo pipefail
cd "$(dirname "$0")/.."

usage() { echo "usage: $0 NAME [--config FILE] [--once] [--json] [--set key=value ...]" >&2; exit 2; }
[[ $# -ge 1 && "$1" != -* ]] || usage
name=$1; shift
config=
args=()
sets=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --config) [[ $# -ge 2 ]] || usage; config=$2; shift 2 ;;
    --config=*) config=${1#--config=}; shift ;;
    --once|--json) args+=("$1"); shift ;;
    --wait-s) [[ $# -ge 2 ]] || usage; args+=(--wait-s "$2"); shift 2 ;;
    --set) [[ $# -ge 2 ]] || usage; sets+=(--set "$2"); shift 2 ;;
    --set=*) sets+=(--set "${1#--set=}"); shift ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "monitor: unknown argument '$1'" >&2; usage ;;
  esac
done

bin=${SSC_BIN:-}
if [[ -z "$bin" ]]; then
  for d in build/release/bin build/ci/bin; do [[ -x "$d/ssc_monitor" ]] && { bin=$d; break; }; done
fi
[[ -n "$bin" && -x "$bin/ssc_monitor" ]] || {
  echo "monitor: ssc_monitor not found: build first (cmake --preset release && cmake --build --preset release --target ssc_monitor) or set SSC_BIN" >&2
  exit 2
}

if [[ -z "$config" ]]; then
  for f in "${SSC_RUN_ROOT:-runs}/$name"/config.{solver_learner,setter_learner}.txt "${SSC_RUN_ROOT:-runs}/$name"/config.*.txt; do
    [[ -f "$f" ]] && { config=$f; break; }
  done
fi
cfg=()
if [[ -n "$config" ]]; then
  [[ -f "$config" ]] || { echo "monitor: config '$config' not found" >&2; exit 2; }
  cfg=(--config "$config")
fi
exec "$bin/ssc_monitor" "${cfg[@]}" --set "experiment.name=$name" "${sets[@]}" "${args[@]}"
