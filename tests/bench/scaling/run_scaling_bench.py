#!/usr/bin/env python3
"""Scaling benchmark on localhost, one thread per process: how the solver learner's frames/s and
the policy lag (learner version at the update minus the version the trajectory was acted with)
behave as actors are added, and what a stuck third-party reader of the trajectory topic costs.

  1. the learner alone (bench_learner_alone, in-process, no DDS; first and again last, the
     better run is the learner's best);
  2. solver_learner + 1, 2, 4, 8 actors: learner frames/s, mean / max policy lag;
  3. stuck reader: solver_learner + --stuck-actors actors for 3 windows of --stuck-s seconds,
     the middle one with `dds_probe sub --take-max 1 --take-delay-ms 1e6` subscribed (a
     reliable reader that takes one sample and never another; killed at the end of its
     window): ratio = frames/s during / mean of before and after.

Targets: frames/s >= 0.9 of the learner alone at every count, mean lag at 8 actors <= 2x the
1-actor value, stuck-reader ratio >= 0.9. Prints ONE JSON line.

  tests/bench/scaling/run_scaling_bench.py [--bin build/release/bin] [--config deploy/experiments/location/oracle.yaml]
      [--updates 2000] [--counts 1,2,4,8] [--stuck-actors 2] [--stuck-s 20] [--set KEY=VALUE ...]
"""
import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "system"))
from system_runs import SystemRuns  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--bin", default=os.environ.get("SSC_BIN", "build/release/bin"))
ap.add_argument("--config", default="deploy/experiments/location/oracle.yaml")
ap.add_argument("--updates", type=int, default=2000,
                help="learner updates per actor count (400, about 3 s at 8 actors, left the figures +-5%% apart run to run)")
ap.add_argument("--counts", default="1,2,4,8")
ap.add_argument("--stuck-actors", type=int, default=2)
ap.add_argument("--stuck-s", type=float, default=20.0, help="seconds of each stuck-reader window")
ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override of every phase")
args = ap.parse_args()
os.chdir(os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "..")))
runs = SystemRuns(args.bin, args.config, "run_scaling_bench")
T, B, K = runs.config_ints("actor.unroll_length", "learner.batch_size", "actor.num_envs")
results = {"bench": "scaling", "config": args.config, "sets": args.set, "unroll_length": T, "batch_size": B,
           "envs_per_actor": K, "threads_per_process": 1, "cores": os.cpu_count()}

alone = [runs.learner_alone(args.updates)]

# --- 2. actor counts ---------------------------------------------------------------------------
counts = {}
for n in [int(c) for c in args.counts.split(",")]:
    fps, lag = runs.full_system(f"scale_{n}", 130 + n, n, args.updates, args.set)
    counts[str(n)] = {"fps": round(fps, 1), "policy_lag_mean": round(lag["mean"], 2), "policy_lag_max": lag["max"]}


# --- 3. a stuck reliable reader on the trajectory topic --------------------------------------------
def last_elapsed(name):
    rs = [r for r in runs.records(name, "solver_learner") if "frames" in r]
    return rs[-1]["elapsed_s"] if rs else None


def wait_records(name, n, timeout):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if len([r for r in runs.records(name, "solver_learner") if "frames" in r]) >= n:
            return
        time.sleep(0.5)
    raise SystemExit(f"run_scaling_bench: the learner of {name} wrote fewer than {n} records in {timeout} s")


name, domain = "stuck", 140
learner = runs.spawn(runs.cmd("solver_learner", name, domain, ["learner.max_updates=0"] + args.set),
                     runs.log_path(name))
actors = [runs.spawn(runs.cmd("actor", name, domain, args.set, ["--id", str(i)]), runs.log_path(f"{name}_actor_{i}"))
          for i in range(args.stuck_actors)]
wait_records(name, 3, 120)  # running steadily
time.sleep(args.stuck_s)
t_on = last_elapsed(name)
probe = runs.spawn([os.path.join(args.bin, "dds_probe"), "sub", "--config", args.config] +
                   runs.sets(name, domain, args.set) + ["--take-max", "1", "--take-delay-ms", "1000000",
                                                        "--seconds", "100000"], runs.log_path(f"{name}_probe"))
time.sleep(args.stuck_s)
t_off = last_elapsed(name)
probe.kill()
probe.wait()
time.sleep(args.stuck_s)
t_end = last_elapsed(name)
runs.stop(actors + [learner])
before, _ = runs.learner_figures(name, t_on - args.stuck_s, t_on)
during, lag_during = runs.learner_figures(name, t_on, t_off)
after, _ = runs.learner_figures(name, t_off, t_end)
baseline = (before + after) / 2
stuck = {"actors": args.stuck_actors, "window_s": args.stuck_s, "fps_before": round(before, 1),
         "fps_during": round(during, 1), "fps_after": round(after, 1),
         "policy_lag_mean_during": round(lag_during["mean"], 2),
         "ratio": round(during / baseline, 3) if baseline > 0 else None}

alone.append(runs.learner_alone(args.updates))
best = max(alone)
for c in counts.values():
    c["fps_vs_learner_alone"] = round(c["fps"] / best, 3)
results["learner_alone_runs_fps"] = [round(x, 1) for x in alone]
results["learner_alone_fps"] = round(best, 1)
results["actors"] = counts
lag1 = counts.get("1", {}).get("policy_lag_mean")
lag8 = counts.get("8", {}).get("policy_lag_mean")
results["lag_ratio_8_vs_1"] = round(lag8 / lag1, 2) if lag1 and lag8 is not None else None
results["min_fps_vs_learner_alone"] = min(c["fps_vs_learner_alone"] for c in counts.values())
results["stuck_reader"] = stuck
results["stuck_reader_ratio"] = stuck["ratio"]
results["learner_exit_hangs"] = runs.exit_hangs
results["targets"] = ("fps >= 0.9 x learner alone at every count; mean lag at 8 actors <= 2 x at 1; "
                      "stuck_reader_ratio >= 0.9")
print(json.dumps(results))
runs.cleanup()
