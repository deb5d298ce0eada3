#!/usr/bin/env python3
"""Learning benchmark: the solver on 2D location finding with oracle goals (the small solver
of deploy/experiments/location/oracle.yaml), trained by the real system (1 solver_learner +
actors over DDS, deploy/run_local.sh) with a checkpoint every --every updates; every checkpoint
is then evaluated by solver_eval on the env's fixed eval distribution (>= 500 episodes, the
same episodes for every checkpoint). Prints one JSON line: per seed the curve (env steps,
eval success) and the env steps to reach 0.9 and 0.95; target >= 0.95 within 1M env steps.

  tests/bench/learning/run_learning_bench.py [--bin build/release/bin] [--seeds 1,2]
      [--frames 1000000] [--every 250] [--episodes 500] [--actors 2]
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from config_query import config_values  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--bin", default=os.environ.get("SSC_BIN", "build/release/bin"))
ap.add_argument("--config", default="deploy/experiments/location/oracle.yaml")
ap.add_argument("--seeds", default="1,2")
ap.add_argument("--frames", type=int, default=1_000_000)
ap.add_argument("--every", type=int, default=400)
ap.add_argument("--episodes", type=int, default=500)
ap.add_argument("--actors", type=int, default=2)
ap.add_argument("--set", action="append", default=[], help="extra config override key=value")
args = ap.parse_args()
repo = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
os.chdir(repo)
if args.episodes < 500:
    sys.exit("run_learning_bench: --episodes must be >= 500 (the benchmark's eval size)")


def config_ints(*keys):
    return [int(v) for v in config_values(args.bin, args.config, keys, args.set, "run_learning_bench")]


unroll_length, batch_size = config_ints("actor.unroll_length", "learner.batch_size")
frames_per_update = unroll_length * batch_size
updates = -(-args.frames // frames_per_update)
root = tempfile.mkdtemp(prefix="ssc_learning_bench_")
result = {"bench": "learning", "env": "location2d", "goal_source": "oracle", "config": args.config,
          "frames_budget": args.frames, "eval_episodes": args.episodes, "actors": args.actors, "seeds": []}
t_start = time.time()
for seed in [int(s) for s in args.seeds.split(",")]:
    name = f"learning_bench_seed{seed}"
    sets = [f"experiment.name={name}", f"experiment.run_root={root}", f"experiment.seed={seed}",
            f"learner.max_updates={updates}", f"learner.checkpoint_every_updates={args.every}",
            "learner.keep_checkpoints=100000", "actor.eval_envs=0", f"transport.domain_id={70 + seed % 100}"]
    sets += args.set
    cmd = ["deploy/run_local.sh", args.config, "--actors", str(args.actors)]
    for kv in sets:
        cmd += ["--set", kv]
    t0 = time.time()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   env=dict(os.environ, SSC_BIN=args.bin))
    train_s = time.time() - t0
    ckpts = sorted(glob.glob(os.path.join(root, name, "checkpoints", "solver", "ckpt-*.ssc")))
    if not ckpts:
        sys.exit(f"run_learning_bench: seed {seed} left no checkpoints in {root}/{name}")
    ev = subprocess.run([os.path.join(args.bin, "solver_eval"), "--config", args.config, "--episodes",
                         str(args.episodes)] + sum([["--set", kv] for kv in sets + ["actor.num_envs=100"]], []) + ckpts,
                        check=True, capture_output=True, text=True)
    curve = [json.loads(l) for l in ev.stdout.splitlines() if l.startswith("{")]
    curve.sort(key=lambda r: r["frames"])
    first = lambda thr: next((r["frames"] for r in curve if r["success"] >= thr), None)
    result["seeds"].append({
        "seed": seed, "train_s": round(train_s, 1),
        "curve": [[r["frames"], round(r["success"], 4)] for r in curve],
        "final_success": curve[-1]["success"], "best_success": max(r["success"] for r in curve),
        "frames_to_0.9": first(0.9), "frames_to_0.95": first(0.95)})
reached = [s["frames_to_0.95"] for s in result["seeds"]]
result["target"] = ">= 0.95 eval success within 1M env steps"
result["target_met"] = all(r is not None and r <= 1_000_000 for r in reached)
result["wall_s"] = round(time.time() - t_start, 1)
print(json.dumps(result))
