#!/usr/bin/env python3
"""Scaling across hosts: solver_learner in one network namespace, the actors split evenly over two
others (tests/integration/multihost/netns.py: real UDP between separate network stacks joined by a
bridge), once plain and once with DDS Security on (deploy/security.sh: authenticated participants,
encrypted payloads, signed submessages). Each round runs the learner to --updates; rounds alternate
plain / secure --rounds times (this machine's speed drifts within minutes) and the cost of
encryption is the median of the per-round frames/s ratios secure / plain.
Prints one JSON line: per mode the learner's steady frames/s (first to final record) and the
policy lag (mean of the reports' means, max of their maxima), and the ratio. Needs root (namespaces).

  tests/bench/scaling/run_split_bench.py [--bin build/release/bin] [--config deploy/experiments/location/oracle.yaml]
      [--actors 4] [--updates 300] [--rounds 3]
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
sys.path.insert(0, os.path.join(REPO, "tests", "integration", "multihost"))
import netns  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--bin", default=os.environ.get("SSC_BIN", "build/release/bin"))
ap.add_argument("--config", default="deploy/experiments/location/oracle.yaml")
ap.add_argument("--actors", type=int, default=4, help="actors in all, half on each actor host")
ap.add_argument("--updates", type=int, default=300, help="learner updates per measured run")
ap.add_argument("--rounds", type=int, default=3, help="alternating plain / secure rounds")
args = ap.parse_args()
os.chdir(REPO)
binary = os.path.abspath(args.bin)
config = os.path.abspath(args.config)
why = netns.check()
if why:
    print(f"run_split_bench: {why}", file=sys.stderr)
    sys.exit(netns.SKIP)
root = tempfile.mkdtemp(prefix="ssc_split_bench_")


def records(name, process):
    out = []
    with open(os.path.join(root, name, f"{process}.metrics.jsonl")) as f:
        for line in f:
            try:
                out.append(json.loads(line))
            except json.JSONDecodeError:
                pass
    return out


def learner_figures(name):
    """As tests/bench/system: steady frames/s between the first and the final record, and lag."""
    rs = [r for r in records(name, "solver_learner") if "frames" in r]
    first, last = rs[0], rs[-1]
    dt = last["elapsed_s"] - first["elapsed_s"]
    fps = (last["frames"] - first["frames"]) / dt if dt > 0 else 0.0
    lags = [r["policy_lag"] for r in rs[1:] if r["policy_lag"]["max"] > 0 or r["policy_lag"]["mean"] > 0]
    return {"fps": round(fps, 1),
            "policy_lag_mean": round(sum(l["mean"] for l in lags) / len(lags), 2) if lags else 0.0,
            "policy_lag_max": max((l["max"] for l in lags), default=0.0)}


def run(cluster, name, secure):
    sets = [f"experiment.name={name}", f"experiment.run_root={root}", "transport.domain_id=0",
            "transport.interface=eth0", f"transport.hosts_file={cluster.hosts_file}", "learner.threads=1",
            "actor.threads=1", "metrics.report_interval_s=2", "learner.checkpoint_interval_s=100000"]
    sec = {}
    if secure:
        hosts = os.path.join(root, f"{name}.hosts")
        with open(hosts, "w") as f:
            f.write("a\nb\nc\n")
        subprocess.run([os.path.join(REPO, "deploy", "security.sh"), name, "--hosts", hosts, "--out",
                        os.path.join(root, f"{name}.security")], check=True, stdout=subprocess.DEVNULL)
        sec = {h: [f"transport.security_dir={root}/{name}.security/hosts/{h}"] for h in "abc"}

    def argv(exe, host, extra):
        return [os.path.join(binary, exe), "--config", config] + sum(
            [["--set", kv] for kv in sets + sec.get(host, []) + extra], [])

    log = open(os.path.join(root, f"{name}.learner.log"), "w")
    learner = cluster.popen("a", argv("solver_learner", "a", [f"learner.max_updates={args.updates}"]), stdout=log,
                            stderr=log)
    actors = []
    for i in range(args.actors):
        host = "b" if i % 2 == 0 else "c"
        alog = open(os.path.join(root, f"{name}.actor_{i}.log"), "w")
        actors.append(cluster.popen(host, argv("actor", host, []) + ["--id", str(i)], stdout=alog, stderr=alog))
    t0 = time.time()
    learner.wait(timeout=3600)
    seconds = time.time() - t0
    for p in actors:
        p.terminate()
    for p in actors:
        try:
            p.wait(timeout=15)
        except subprocess.TimeoutExpired:
            p.kill()
    if learner.returncode != 0:
        raise RuntimeError(f"{name}: solver_learner exited with {learner.returncode} (logs in {root})")
    out = learner_figures(name)
    out["seconds"] = round(seconds, 1)
    return out


results = {"bench": "scaling_split", "config": args.config, "actors": args.actors,
           "placement": {"learner": "a", "actors": {"b": (args.actors + 1) // 2, "c": args.actors // 2}},
           "updates": args.updates, "rounds": args.rounds, "threads_per_process": 1}
runs = {"plain": [], "security": []}
try:
    with netns.Cluster(["a", "b", "c"]) as cluster:
        for r in range(args.rounds):
            for mode in ("plain", "security"):
                runs[mode].append(run(cluster, f"split_{mode}_{r}", mode == "security"))
except Exception as e:  # one line, the logs stay for a look
    print(f"run_split_bench: {e}", file=sys.stderr)
    sys.exit(1)
for mode, rs in runs.items():
    best = max(rs, key=lambda x: x["fps"])
    results[mode] = {"fps": best["fps"], "policy_lag_mean": best["policy_lag_mean"],
                     "policy_lag_max": best["policy_lag_max"], "rounds": rs}
results["security_fps_ratio"] = round(statistics.median(
    s["fps"] / p["fps"] for p, s in zip(runs["plain"], runs["security"]) if p["fps"] > 0), 3)
print(json.dumps(results))
shutil.rmtree(root, ignore_errors=True)
