#!/usr/bin/env bash
# The fuzz job: builds the libFuzzer target over the in-place CDR view and the validators
# (cdr_fuzz_entry.h; the `fuzz` preset: clang-14, ASan + UBSan, build/fuzz), writes the seed
# corpus of valid samples (cdr_fuzz_seeds), fuzzes for M minutes on one core and prints one
# JSON line: executions, executions/s, coverage (libFuzzer's cov = edges, ft = features),
# corpus size, crashes (target 0) and where their reproducers are. A crash's input goes to
# tests/bench/fuzz/regressions/ once fixed (dds_cdr_fuzz_replay_test replays it).
# Measured (10 minutes under nice -n 10 on 2 shared cores): 7.1M executions, ~11.9k/s, cov 879,
# ft 1353, corpus 239 files from 14 seeds, 0 crashes.
#   usage: tests/bench/fuzz/run_fuzz.sh [--minutes M] [--keep]   (default 10; run it under nice)
#   needs: deploy/install_deps.sh --fuzz (clang-14, libclang-rt-14-dev: libFuzzer's runtime)
set -euo pipefail
minutes=10
keep=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --minutes) minutes="$2"; shift 2 ;;
    --keep) keep=1; shift ;;
    *) echo "usage: run_fuzz.sh [--minutes M] [--keep]" >&2; exit 2 ;;
  esac
done
root="$(cd "$(dirname "$0")/../../.." && pwd)"
cd "$root"
command -v clang++-14 >/dev/null || { echo "run_fuzz: clang++-14 missing (deploy/install_deps.sh --fuzz)" >&2; exit 2; }
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target cdr_fuzz cdr_fuzz_seeds >&2
bin="$root/build/fuzz/bin"
work="$root/build/fuzz/fuzz_run"
rm -rf "$work"
mkdir -p "$work/seeds" "$work/corpus" "$work/artifacts"
seeds=$("$bin/cdr_fuzz_seeds" "$work/seeds")
# The corpus directory comes first: libFuzzer writes what it finds there; the seeds are read.
set +e
"$bin/cdr_fuzz" "$work/corpus" "$work/seeds" -max_total_time=$((minutes * 60)) -max_len=4096 \
  -artifact_prefix="$work/artifacts/" -print_final_stats=1 >"$work/fuzz.log" 2>&1
rc=$?
set -e
status=0
python3 - "$work" "$rc" "$minutes" "$seeds" <<'PY' || status=$?
import json, os, re, sys
work, rc, minutes, seeds = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
log = open(os.path.join(work, "fuzz.log"), errors="replace").read()
stats = dict(re.findall(r"^stat::(\w+):\s+(\d+)", log, re.M))
# The last status line: "#N  DONE|pulse|NEW  cov: C ft: F corp: K/..."
cov = re.findall(r"cov: (\d+) ft: (\d+) corp: (\d+)", log)
arts = sorted(os.listdir(os.path.join(work, "artifacts")))
out = {
    "bench": "fuzz", "target": "cdr_fuzz", "minutes": minutes, "seeds": seeds,
    "executions": int(stats.get("number_of_executed_units", 0)),
    "exec_per_s": int(stats.get("average_exec_per_sec", 0)),
    "cov": int(cov[-1][0]) if cov else 0, "ft": int(cov[-1][1]) if cov else 0,
    "corpus_files": len(os.listdir(os.path.join(work, "corpus"))),
    "corpus_size": int(cov[-1][2]) if cov else 0,
    "peak_rss_mb": int(stats.get("peak_rss_mb", 0)),
    "crashes": len(arts), "artifacts": [os.path.join(work, "artifacts", a) for a in arts],
    "exit_code": rc,
}
print(json.dumps(out))
sys.exit(0 if rc == 0 and not arts else 1)
PY
[[ $keep -eq 1 || $status -ne 0 ]] || rm -rf "$work/corpus"
exit $status
