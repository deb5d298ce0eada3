#!/usr/bin/env python3
"""Learning benchmark: a solver config (default: 2D location finding with oracle goals, the small
solver of deploy/experiments/location/oracle.yaml; --config and --goal-source choose another env
or goal source, e.g. deploy/experiments/alchemy/oracle.yaml with --goal-source uniform), trained
by the real system (1 solver_learner + actors over DDS, deploy/run_local.sh) with a checkpoint
every --every updates (only those: the config's timed checkpoints are off, so the curve's points
do not depend on the machine's speed); every checkpoint is then evaluated by solver_eval on the env's fixed eval
distribution (>= 500 episodes, the same episodes for every checkpoint). Prints one JSON line:
per seed the curve (env steps, eval success) and the env steps to reach 0.9 and 0.95; the
location target is >= 0.95 within 1M env steps. --target-ratio R instead compares with the
uniform random policy on the same eval episodes (solver_eval --policy random): the target is
every seed's last checkpoint (the budget's end, not its best) at >= R x the random policy's
success; --valid-goals also evaluates the last checkpoint and the random policy on the env's
oracle goals (what the solver trained on), reported beside it. --out FILE also appends one JSON
line per seed (the format of deploy/experiments/*/runs.jsonl); --run-root DIR keeps the runs'
metrics there.

  tests/bench/learning/run_learning_bench.py [--bin build/release/bin] [--config CFG]
      [--goal-source oracle|uniform|desired] [--seeds 1,2] [--frames 1000000] [--every 400]
      [--episodes 500] [--actors 2] [--target-ratio R] [--valid-goals] [--out runs.jsonl]
      [--run-root DIR] [--set key=value ...]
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
ap.add_argument("--target-ratio", type=float, default=None,
                help="target: the last checkpoint's eval success >= this x the random policy's (every seed)")
ap.add_argument("--valid-goals", action="store_true",
                help="also evaluate the last checkpoint and the random policy on the oracle's goals")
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


def solver_eval(sets, extra):
    """solver_eval's JSON lines for `extra` (checkpoints or --policy random, --goals ...)."""
    ev = subprocess.run([os.path.join(args.bin, "solver_eval"), "--config", args.config, "--episodes",
                         str(args.episodes)] + sum([["--set", kv] for kv in sets + ["actor.num_envs=100"]], []) + extra,
                        check=True, capture_output=True, text=True)
    return [json.loads(l) for l in ev.stdout.splitlines() if l.startswith("{")]


if args.target_ratio is not None:
    # The eval episodes depend on solver_eval's seed only, so one random run serves every seed.
    result["random_success"] = solver_eval(args.set, ["--policy", "random"])[0]["success"]
    if args.valid_goals:
        result["random_success_valid"] = solver_eval(args.set, ["--policy", "random", "--goals", "valid"])[0]["success"]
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
    curve = solver_eval(sets, ckpts)
    curve.sort(key=lambda r: r["frames"])
    first = lambda thr: next((r["frames"] for r in curve if r["success"] >= thr), None)
    row = {
        "seed": seed, "train_s": round(train_s, 1),
        "curve": [[r["frames"], round(r["success"], 4)] for r in curve],
        "final_success": curve[-1]["success"], "best_success": max(r["success"] for r in curve),
        "frames_to_0.9": first(0.9), "frames_to_0.95": first(0.95)}
    if args.valid_goals:
        last = max(ckpts, key=lambda c: next(r["frames"] for r in curve if r["checkpoint"] == c))
        row["final_success_valid"] = solver_eval(sets, ["--goals", "valid", last])[0]["success"]
    result["seeds"].append(row)
    if args.out:
        line = {"bench": "learning", "env": env_name, "goal_source": goal_source, "config": args.config,
                "sets": args.set, "seed": seed, "budget": args.frames, "every": args.every,
                "eval_episodes": args.episodes, "actors": args.actors, "load1_at_end": round(os.getloadavg()[0], 2)}
        line.update(row)
        with open(args.out, "a") as f:
            f.write(json.dumps(line) + "\n")
if args.target_ratio is not None:
    result["target"] = f">= {args.target_ratio:g}x the random policy's eval success at the budget's end, every seed"
    result["target_met"] = all(s["final_success"] >= args.target_ratio * result["random_success"]
                               for s in result["seeds"])
else:
    reached = [s["frames_to_0.95"] for s in result["seeds"]]
    result["target"] = ">= 0.95 eval success within 1M env steps"
    result["target_met"] = all(r is not None and r <= 1_000_000 for r in reached)
result["wall_s"] = round(time.time() - t_start, 1)
print(json.dumps(result))
