#!/usr/bin/env python3
"""System benchmark, one run on localhost, one thread per process (the same thread budget):
  1. learner alone (first and again last; the better run is the baseline): bench_learner_alone, SolverTrainer updates in-process on batches of the real
     shape (no DDS, nothing else running) -> learner frames/s;
  2. actors alone: actors with their own fixed parameters and no learner -> env frames/s;
  3. full system: solver_learner + 1, 2, 4, 8 actors -> learner frames/s and policy lag;
  4. the same with goals from the setter and a setter_learner on the same cores, alternated with
     a run without it -> the frames/s ratio (target >= 0.85), setter updates/s and setter lag.
Prints one JSON line with every figure and ratio = best full system / min(learner alone,
actors alone) (target >= 0.9). The learner and the actors share the machine's cores in the full
system but had them to themselves when measured alone, so the JSON also gives shared_core_bound:
the throughput if the learner's and one actor's per-frame CPU costs (measured alone, one thread
each) were split perfectly over the cores, capped by the single-threaded learner,
min(L, A_max, cores / (1/L + 1/A_1)), and ratio_vs_shared_core_bound.

  tests/bench/system/run_system_bench.py [--bin build/release/bin] [--config deploy/experiments/location/oracle.yaml]
      [--updates 300] [--actor-frames 400000] [--counts 1,2,4,8]
"""
import argparse
import json
import statistics
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from system_runs import SystemRuns  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--bin", default=os.environ.get("SSC_BIN", "build/release/bin"))
ap.add_argument("--config", default="deploy/experiments/location/oracle.yaml")
ap.add_argument("--updates", type=int, default=300, help="learner updates per measured phase")
ap.add_argument("--actor-frames", type=int, default=400000, help="frames per actor in the actors-alone phase")
ap.add_argument("--counts", default="1,2,4,8")
ap.add_argument("--setter-actors", type=int, default=2, help="actors in the with/without setter learner phase")
ap.add_argument("--setter-rounds", type=int, default=3, help="alternating with/without setter learner rounds")
ap.add_argument("--setter-set", action="append", default=[], metavar="KEY=VALUE",
                help="config override of the with-setter rounds only (e.g. the curriculum remedy's keys)")
args = ap.parse_args()
os.chdir(os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "..")))
runs = SystemRuns(args.bin, args.config, "run_system_bench")
sets, spawn, stop, records, learner_figures = runs.sets, runs.spawn, runs.stop, runs.records, runs.learner_figures
root = runs.root


# --- 1. learner alone on synthetic trajectories ------------------------------------------------
T, B = runs.config_ints("actor.unroll_length", "learner.batch_size")
results = {"bench": "system", "config": args.config, "unroll_length": T, "batch_size": B, "threads_per_process": 1}

# Measured first and again last (these machines are noisy): the baseline is the better of the two.
learner_alone_runs = [runs.learner_alone(args.updates)]

# --- 2. actors alone with a fixed parameter set ------------------------------------------------
best_actor_fps, actors_alone = 0.0, {}
for n in (1, 2):
    name = f"actors_alone_{n}"
    ps = [spawn([os.path.join(args.bin, "actor"), "--config", args.config] +
                sets(name, 92 + n, ["actor.wait_for_params=false", "actor.wait_for_credits=false",
                                     f"actor.max_frames={args.actor_frames}"]) +
                ["--id", str(i)], os.path.join(root, f"{name}_{i}.log")) for i in range(n)]
    for p in ps:
        p.wait(timeout=3600)
    total = 0.0
    for i in range(n):
        rs = [r for r in records(name, f"actor_{i}") if "frames" in r]
        first, last = rs[0], rs[-1]
        total += (last["frames"] - first["frames"]) / max(1e-9, last["elapsed_s"] - first["elapsed_s"])
    actors_alone[str(n)] = round(total, 1)
    best_actor_fps = max(best_actor_fps, total)
results["actors_alone_fps"] = actors_alone

# --- 3. the full system --------------------------------------------------------------------------
full = {}
for n in [int(c) for c in args.counts.split(",")]:
    name = f"full_{n}"
    learner_log = os.path.join(root, f"{name}.log")
    learner = spawn([os.path.join(args.bin, "solver_learner"), "--config", args.config] +
                    sets(name, 100 + n, [f"learner.max_updates={args.updates}"]), learner_log)
    ps = [spawn([os.path.join(args.bin, "actor"), "--config", args.config] + sets(name, 100 + n) + ["--id", str(i)],
                os.path.join(root, f"{name}_actor_{i}.log")) for i in range(n)]
    runs.wait_learner(learner, learner_log, name)
    stop(ps)
    fps, lag = learner_figures(name)
    full[str(n)] = {"fps": round(fps, 1), "policy_lag_mean": round(lag["mean"], 2), "policy_lag_max": lag["max"]}
results["full_system"] = full


# --- 4. the full system with the setter learner ----------------------------------------------------
# The same solver learner and actor count with goals from the setter (actor.goal_source=setter)
# and a setter_learner sharing the cores, against the same run with oracle goals and no setter
# learner; alternated `--setter-rounds` times (the machine drifts within minutes), the ratio is
# the median of the per-round ratios. Target: >= 0.85.
def setter_round(n, r, with_setter):
    name = f"setter_{'on' if with_setter else 'off'}_{n}_{r}"
    domain = 110 + 2 * r + (1 if with_setter else 0)
    extra = ["actor.goal_source=setter"] + args.setter_set if with_setter else []
    learner_log = os.path.join(root, f"{name}.log")
    learner = spawn([os.path.join(args.bin, "solver_learner"), "--config", args.config] +
                    sets(name, domain, [f"learner.max_updates={args.updates}"] + extra), learner_log)
    ps = []
    if with_setter:
        ps.append(spawn([os.path.join(args.bin, "setter_learner"), "--config", args.config] +
                        sets(name, domain, extra), os.path.join(root, f"{name}_setter.log")))
    ps += [spawn([os.path.join(args.bin, "actor"), "--config", args.config] + sets(name, domain, extra) +
                 ["--id", str(i)], os.path.join(root, f"{name}_actor_{i}.log")) for i in range(n)]
    runs.wait_learner(learner, learner_log, name)
    stop(ps)
    fps, lag = learner_figures(name)
    out = {"fps": round(fps, 1), "policy_lag_mean": round(lag["mean"], 2)}
    if with_setter:
        srs = [x for x in records(name, "setter_learner") if "updates" in x]
        first, last = srs[0], srs[-1]
        dt = last["elapsed_s"] - first["elapsed_s"]
        out["setter_updates_per_s"] = round((last["updates"] - first["updates"]) / dt, 2) if dt > 0 else 0.0
        lags = [x["setter_lag"]["mean"] for x in srs if x.get("setter_lag", {}).get("max", 0) > 0]
        out["setter_lag_mean"] = round(sum(lags) / len(lags), 2) if lags else None
        # On the actors: setter learner version minus the version an actor's newest episode used.
        actor_v = [x.get("setter_version", -1) for i in range(n) for x in records(name, f"actor_{i}")[-1:]]
        out["actor_setter_versions"] = actor_v
        out["setter_learner_version"] = last.get("version")
    return out


setter_rounds = []
for r in range(args.setter_rounds):
    on = setter_round(args.setter_actors, r, True)
    off = setter_round(args.setter_actors, r, False)
    setter_rounds.append({"with_setter": on, "without": off, "ratio": round(on["fps"] / off["fps"], 3) if off["fps"] else None})
ratios = [x["ratio"] for x in setter_rounds if x["ratio"] is not None]
results["setter_system"] = {"actors": args.setter_actors, "setter_sets": args.setter_set, "rounds": setter_rounds,
                            "ratio": round(statistics.median(ratios), 3) if ratios else None,
                            "target": "solver frames/s with the setter learner >= 0.85 of without"}
learner_alone_runs.append(runs.learner_alone(args.updates))
results["learner_alone_runs_fps"] = [round(x, 1) for x in learner_alone_runs]
results["learner_alone_fps"] = max(learner_alone_runs)
best_n = max(full, key=lambda k: full[k]["fps"])
bound = min(results["learner_alone_fps"], best_actor_fps)
cores = os.cpu_count() or 1
shared = min(results["learner_alone_fps"], best_actor_fps,
             cores / (1.0 / results["learner_alone_fps"] + 1.0 / actors_alone["1"]))
results["cores"] = cores
results["shared_core_bound_fps"] = round(shared, 1)
results["ratio_vs_shared_core_bound"] = round(full[best_n]["fps"] / shared, 3)
results["best_actor_count"] = int(best_n)
results["ratio"] = round(full[best_n]["fps"] / bound, 3) if bound > 0 else None
results["learner_alone_fps"] = round(results["learner_alone_fps"], 1)
results["learner_exit_hangs"] = runs.exit_hangs
results["target"] = "ratio >= 0.9 at the best actor count"
print(json.dumps(results))
runs.cleanup()
