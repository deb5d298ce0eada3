#!/usr/bin/env bash
# One of the paper's studies, end to end: every condition on seeds 1..N (the oracle twice, the noise
# floor), each run trained over DDS on this machine and its checkpoints evaluated, then the figure,
# the table, the paired comparisons and the verdict written into deploy/experiments/STUDY/RESULTS.md.
# Runs go to runs/study-STUDY/<group>-<condition>-seed<N>[-run2]/; running a study again reuses the
# finished runs, continues a stopped one from its newest checkpoint and redoes only the runs whose
# config, overrides or budget changed (deploy/lib/study.py says how).
#
#   deploy/reproduce.sh STUDY [--seeds N] [--first-seed K] [--budget-minutes M] [--bin DIR] [--conditions a,b]
#                       [--eval-episodes N] [--set key=value ...] [--report-only] [--dry-run]
#   studies: losses, conditioning, desirability, goal_gan, location, stability
#
# Binaries: --bin, else build/release/bin, else build/ci/bin; with none, it installs the
# dependencies and builds the release preset first (as run_local.sh does).
set -euo pipefail
SSC_TOOL=reproduce
source "$(dirname "$0")/lib/common.sh"
cd "$SSC_REPO"
has_bin=0
for a in "$@"; do [[ "$a" == --bin || "$a" == --bin=* || "$a" == -h || "$a" == --help ]] && has_bin=1; done
extra=()
if [[ $has_bin == 0 ]]; then
  extra=(--bin "$(find_bin "${SSC_BIN:-}")")
fi
# Debian's python3-scipy and python3-yaml are installed for the system python; another python3
# first on PATH (a version manager's) does not see them.
exec /usr/bin/python3 "$SSC_REPO/deploy/lib/study.py" "$@" "${extra[@]}"
