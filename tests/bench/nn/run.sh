#!/usr/bin/env bash
# Solver-net benchmark: ours (bench_nn) against PyTorch (torch_solver.py, Debian python3-torch
# with OpenBLAS) in the same run, same model and shapes. Prints ONE JSON line: frames/s of
# both, ratios ours/PyTorch for the training step (T=20 x B=16) and batch-16 inference on
# 72x96 and 22x22 with 1 and 2 threads, our GFLOP/s against the Eigen SGEMM peak, and where
# our training step's time goes, and which of our kernel paths ran ("kernels"; common/nn/kernels.h).
#   tests/bench/nn/run.sh [build_dir]      (default: build/release; needs target bench_nn)
#   SSC_KERNELS=avx2 tests/bench/nn/run.sh  (the AVX2 path on an AVX-512 machine; or plain)
# Extra arguments for both sides can go in BENCH_ARGS, e.g. BENCH_ARGS="--min_seconds 1".
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
build=${1:-$root/build/release}
bench=$build/bin/bench_nn
[[ -x $bench ]] || { echo "run.sh: $bench not found: build the bench_nn target first" >&2; exit 1; }
# The system python: Debian's python3-torch lives in /usr/lib/python3/dist-packages.
py=/usr/bin/python3
$py -c "import torch" 2>/dev/null || { echo "run.sh: PyTorch missing: deploy/install_deps.sh --bench" >&2; exit 1; }
args=${BENCH_ARGS:-}
ours=$("$bench" $args)
theirs=$($py "$here/torch_solver.py" $args)
$py - "$ours" "$theirs" <<'PY'
import json, sys
ours, torch = json.loads(sys.argv[1]), json.loads(sys.argv[2])
out = {"bench": "nn_solver", "kernels": ours["kernels"], "unroll": ours["unroll"], "batch": ours["batch"],
       "torch": torch["torch"], "torch_blas_loaded": torch["blas_loaded"], "torch_blas_info": torch["blas_info"],
       "torch_openblas": torch["openblas"]}
ratios = []
for key, v in ours.items():
    if key.endswith("_fps") and key in torch:
        name = key[:-4]
        out[f"{name}_fps_ours"] = round(v, 1)
        out[f"{name}_fps_torch"] = torch[key]
        out[f"{name}_ratio"] = round(v / torch[key], 3)
        ratios.append(v / torch[key])
    elif key.endswith("_gflops") or key.endswith("_ms") or key.startswith("forward_mflop"):
        out[key] = {k: round(x, 1) for k, x in v.items()} if isinstance(v, dict) else round(v, 2)
for key in [k for k in ours if k.startswith("train_") and k.endswith("_gflops")]:
    peak = ours["gemm1024_" + key.split("_")[2] + "_gflops"]
    out[key[:-7] + "_of_gemm_peak"] = round(ours[key] / peak, 3)
out["min_ratio"] = round(min(ratios), 3) if ratios else None
print(json.dumps(out))
PY
