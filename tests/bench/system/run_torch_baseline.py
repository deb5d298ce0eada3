#!/usr/bin/env python3
"""Ours against the baseline a user would write instead, on the same cores and env config.

  ours   the full system on localhost: solver_learner + N actors (one compute thread per process,
         as run_system_bench.py), for each N of --counts; its env steps/s is the solver
         learner's trained frames/s (steady state, between its first and last metrics records)
         at the best N. The actors' eval environments step too but are not counted.
  torch  torch_a2c.py: one synchronous PyTorch process, A2C on its own rollouts with the same
         solver net, our envs through env_pipe; env steps/s over --torch-seconds after its
         warm-up, once per thread count of --threads (torch.set_num_threads: 2, the cores, and
         1, which on these small layers can be faster).

Prints ONE JSON line: {"bench": "torch_baseline", "ours": {...}, "torch": {threads: {...}},
"ratio": ours / the best torch thread count, "ratio_vs_2_threads", "target"}. Run it on a quiet machine (the PyTorch process's two threads wait for each
other at every operation: on cores other processes also use it slows down many times more
than ours).

  tests/bench/system/run_torch_baseline.py --bin build/release/bin [--config deploy/experiments/location/oracle.yaml]
      [--updates 600] [--counts 1,2] [--torch-seconds 90] [--threads 2]
"""
import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from system_runs import SystemRuns  # noqa: E402

# DDS domains of this benchmark: 180 + the actor count (the soak uses 190, the other benchmarks
# 70..169).
DOMAIN_BASE = 180

ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
ap.add_argument("--bin", default=os.environ.get("SSC_BIN", "build/release/bin"))
ap.add_argument("--config", default="deploy/experiments/location/oracle.yaml")
ap.add_argument("--updates", type=int, default=600, help="solver learner updates per full-system run")
ap.add_argument("--counts", default="1,2", help="actor counts of the full system (the best counts)")
ap.add_argument("--torch-seconds", type=float, default=90.0)
ap.add_argument("--torch-warmup", type=int, default=10, help="untimed A2C updates first")
ap.add_argument("--threads", default="2,1", help="torch.set_num_threads of the PyTorch process, one run each")
args = ap.parse_args()
os.chdir(os.path.abspath(os.path.join(HERE, "..", "..", "..")))
bin_dir = os.path.abspath(args.bin)

runs = SystemRuns(bin_dir, args.config, "run_torch_baseline")
T, B, K = runs.config_ints("actor.unroll_length", "learner.batch_size", "actor.num_envs")
full = {}
for n in [int(c) for c in args.counts.split(",")]:
    fps, lag = runs.full_system(f"full_{n}", DOMAIN_BASE + n, n, args.updates)
    full[str(n)] = {"env_steps_per_s": round(fps, 1), "policy_lag_mean": round(lag["mean"], 2)}
best = max(full, key=lambda k: full[k]["env_steps_per_s"])
ours = {"processes": f"solver_learner + {best} actor(s), 1 thread each", "updates": args.updates,
        "by_actor_count": full, "best_actor_count": int(best), "env_steps_per_s": full[best]["env_steps_per_s"]}
runs.cleanup()

torch_runs = {}
for threads in [int(t) for t in args.threads.split(",")]:
    r = subprocess.run([sys.executable, os.path.join(HERE, "torch_a2c.py"), "--bin", bin_dir, "--config", args.config,
                        "--seconds", str(args.torch_seconds), "--warmup", str(args.torch_warmup),
                        "--threads", str(threads)], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"run_torch_baseline: torch_a2c.py --threads {threads} failed: {r.stderr.strip()[-2000:]}")
    torch_runs[str(threads)] = json.loads(next(l for l in reversed(r.stdout.splitlines()) if l.startswith("{")))
best_torch = max(x["env_steps_per_s"] for x in torch_runs.values())


def ratio(theirs):
    return round(ours["env_steps_per_s"] / theirs, 2) if theirs > 0 else None


out = {"bench": "torch_baseline", "config": args.config, "unroll_length": T, "batch_size": B, "num_envs": K,
       "cores": os.cpu_count(), "ours": ours, "torch": torch_runs, "torch_best_env_steps_per_s": best_torch,
       "ratio": ratio(best_torch),
       "ratio_vs_2_threads": ratio(torch_runs["2"]["env_steps_per_s"]) if "2" in torch_runs else None,
       "learner_exit_hangs": runs.exit_hangs,
       "target": "ours >= 2x the PyTorch process's env steps/s"}
print(json.dumps(out))
