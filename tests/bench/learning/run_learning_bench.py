#!/usr/bin/env python3
"""Learning benchmark: a solver config (default: 2D location finding with oracle goals, the small
solver of deploy/experiments/location/oracle.yaml; --config and --goal-source choose another env
or goal source, e.g. deploy/experiments/alchemy/oracle.yaml with --goal-source uniform), trained
by the real system (1 solver_learner + actors over DDS, deploy/run_local.sh) with a checkpoint
every --every updates (only those: the config's timed checkpoints are off, so the curve's points
do not depend on the machine's speed); every checkpoint is then evaluated by solver_eval on the env's fixed eval
distribution (>= 500 episodes, the same episodes for every checkpoint). Prints one JSON line:
per seed the curve (env steps, eval success) and the env steps to reach 0.9 and 0.95; the
location target is >= 0.95 within 1M env steps. --out FILE also appends one JSON line per seed
(the format of deploy/experiments/*/runs.jsonl); --run-root DIR keeps the runs' metrics there.

  tests/bench/learning/run_learning_bench.py [--bin build/release/bin] [--config CFG]
      [--goal-source oracle|uniform|desired] [--seeds 1,2] [--frames 1000000] [--every 400]
      [--episodes 500] [--actors 2] [--out runs.jsonl] [--run-root DIR] [--set key=value ...]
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
ap.add_argument("--goal-source", default=None,
                help="actor.goal_source for training (default: the config's); eval is always the eval distribution")
ap.add_argument("--out", default=None, help="append one JSON line per seed to this file")
ap.add_argument("--run-root", default=None, help="experiment.run_root of the runs (default: a temp dir)")
ap.add_argument("--domain-base", type=int, default=70, help="transport.domain_id = this + seed %% 100")
ap.add_argument("--set", action="append", default=[], help="extra config override key=value")
args = ap.parse_args()
if args.goal_source is not None:
    args.set = [f"actor.goal_source={args.goal_source}"] + args.set
repo = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
os.chdir(repo)
if args.episodes < 500:
    sys.exit("run_learning_bench: --episodes must be >= 500 (the benchmark's eval size)")


unroll_length, batch_size, env_name, goal_source = config_values(
    args.bin, args.config, ["actor.unroll_length", "learner.batch_size", "env.name", "actor.goal_source"], args.set,
    "run_learning_bench")
unroll_length, batch_size = int(unroll_length), int(batch_size)
frames_per_update = unroll_length * batch_size
updates = -(-args.frames // frames_per_update)
root = os.path.abspath(args.run_root) if args.run_root else tempfile.mkdtemp(prefix="ssc_learning_bench_")
os.makedirs(root, exist_ok=True)
result = {"bench": "learning", "env": env_name, "goal_source": goal_source, "config": args.config, "sets": args.set,
          "frames_budget": args.frames, "eval_episodes": args.episodes, "actors": args.actors, "seeds": []}
t_start = time.time()
for seed in [int(s) for s in args.seeds.split(",")]:
    name = f"learning_bench_{goal_source}_seed{seed}"
    sets = [f"experiment.name={name}", f"experiment.run_root={root}", f"experiment.seed={seed}",
            f"learner.max_updates={updates}", f"learner.checkpoint_every_updates={args.every}",
            "learner.keep_checkpoints=100000", "learner.checkpoint_interval_s=1000000000", "actor.eval_envs=0", f"transport.domain_id={args.domain_base + seed % 100}"]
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
    row = {
        "seed": seed, "train_s": round(train_s, 1),
        "curve": [[r["frames"], round(r["success"], 4)] for r in curve],
        "final_success": curve[-1]["success"], "best_success": max(r["success"] for r in curve),
        "frames_to_0.9": first(0.9), "frames_to_0.95": first(0.95)}
    result["seeds"].append(row)
    if args.out:
        line = {"bench": "learning", "env": env_name, "goal_source": goal_source, "config": args.config,
                "sets": args.set, "seed": seed, "budget": args.frames, "every": args.every,
                "eval_episodes": args.episodes, "actors": args.actors, "load1_at_end": round(os.getloadavg()[0], 2)}
        line.update(row)
        with open(args.out, "a") as f:
            f.write(json.dumps(line) + "\n")
reached = [s["frames_to_0.95"] for s in result["seeds"]]
result["target"] = ">= 0.95 eval success within 1M env steps"
result["target_met"] = all(r is not None and r <= 1_000_000 for r in reached)
result["wall_s"] = round(time.time() - t_start, 1)
print(json.dumps(result))
