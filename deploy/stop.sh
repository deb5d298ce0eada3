#!/usr/bin/env bash
# Stops an experiment started by deploy/launch.sh on every host at once: SIGTERM to every
# process (the learners write their final checkpoint), SIGKILL to what is left after the grace
# period. Keepers do not restart a stopped process.
#
#   deploy/stop.sh NAME|RUN_DIR [--hosts FILE] [--grace S]
#
# NAME: runs/NAME; RUN_DIR: the run folder when experiment.run_root is not runs. --hosts: these
# hosts instead of the ones recorded at launch. --grace: seconds to SIGKILL (default: launch's,
# 20).
set -euo pipefail
SSC_TOOL=stop
source "$(dirname "$0")/lib/common.sh"
cd "$SSC_REPO"
[[ $# -ge 1 ]] || { echo "usage: $0 NAME|RUN_DIR [--hosts FILE] [--grace S]" >&2; exit 2; }
find_run "$1"
shift
while [[ $# -gt 0 ]]; do
  case "$1" in
    --hosts) [[ $# -ge 2 ]] || die "--hosts needs a file"; parse_hosts "$2" 1; shift 2 ;;
    --grace) [[ $# -ge 2 && "$2" =~ ^[0-9]+$ ]] || die "--grace needs whole seconds"; S_GRACE=$2; shift 2 ;;
    *) die "unknown argument '$1'" ;;
  esac
done
echo "stop: $S_NAME on ${#H_ADDR[@]} host(s) (SIGTERM, SIGKILL after ${S_GRACE} s)"
stop_hosts "$S_GRACE"
