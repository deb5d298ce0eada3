"""Machinery of the system-level benchmarks (run_system_bench.py, ../scaling/run_scaling_bench.py):
real learner and actor processes on localhost, each phase in its own experiment and domain under
one temporary run root, their metrics files read back into frames/s and policy lag.

    runs = SystemRuns(bin_dir, config, "run_scaling_bench")
    learner = runs.spawn(runs.cmd("solver_learner", name, domain, ["learner.max_updates=300"]), log)
    runs.wait_learner(learner, log, name); runs.stop(actors)
    fps, lag = runs.learner_figures(name)
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from children import stop_on_signals, track  # noqa: E402
from config_query import config_values  # noqa: E402


class SystemRuns:
    def __init__(self, bin_dir, config, who):
        self.bin, self.config, self.who = bin_dir, config, who
        stop_on_signals(who)
        self.root = tempfile.mkdtemp(prefix=f"ssc_{who}_")
        self.procs = []
        self.exit_hangs = []

    def sets(self, name, domain, extra=()):
        """--set pairs of a phase: its experiment (partition, run directory) and domain, one
        thread per process, frequent metrics, no periodic checkpoints."""
        out = []
        for kv in [f"experiment.name={name}", f"experiment.run_root={self.root}", f"transport.domain_id={domain}",
                   "learner.threads=1", "actor.threads=1", "metrics.report_interval_s=2",
                   "learner.checkpoint_interval_s=100000"] + list(extra):
            out += ["--set", kv]
        return out

    def cmd(self, exe, name, domain, extra=(), args=()):
        return [os.path.join(self.bin, exe), "--config", self.config] + self.sets(name, domain, extra) + list(args)

    def log_path(self, name):
        return os.path.join(self.root, f"{name}.log")

    def spawn(self, cmd, log):
        p = track(subprocess.Popen(cmd, stdout=open(log, "w"), stderr=subprocess.STDOUT))
        self.procs.append(p)
        return p

    @staticmethod
    def stop(ps):
        for p in ps:
            if p.poll() is None:
                p.terminate()
        for p in ps:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()

    def wait_learner(self, p, log, name):
        """Waits for the learner to exit; if it has logged its stop but still hangs 15 s later (a
        known DDS teardown hang), stops it and records the phase in exit_hangs: its metrics file is
        complete by then, so the figures stand."""
        stopped_at = None
        while p.poll() is None:
            time.sleep(0.5)
            if stopped_at is None and "stopping at update" in open(log).read():
                stopped_at = time.time()
            if stopped_at is not None and time.time() - stopped_at > 15:
                self.exit_hangs.append(name)
                self.stop([p])
                return

    def records(self, name, process):
        path = os.path.join(self.root, name, f"{process}.metrics.jsonl")
        out = []
        if not os.path.exists(path):
            return out
        for line in open(path):
            try:
                out.append(json.loads(line))
            except json.JSONDecodeError:
                pass
        return out

    def learner_figures(self, name, since_s=None, until_s=None):
        """Steady-state learner frames/s (between the first and the last record, optionally only
        those with elapsed_s in [since_s, until_s]) and policy lag (mean of the windows' means,
        max of their maxima)."""
        rs = [r for r in self.records(name, "solver_learner") if "frames" in r]
        if since_s is not None:
            rs = [r for r in rs if since_s <= r["elapsed_s"] <= until_s]
        if len(rs) < 2:
            return 0.0, {"mean": 0.0, "max": 0.0}
        first, last = rs[0], rs[-1]
        dt = last["elapsed_s"] - first["elapsed_s"]
        fps = (last["frames"] - first["frames"]) / dt if dt > 0 else 0.0
        lags = [r["policy_lag"] for r in rs[1:] if r["policy_lag"]["max"] > 0 or r["policy_lag"]["mean"] > 0]
        lag = {"mean": sum(l["mean"] for l in lags) / len(lags) if lags else 0.0,
               "max": max((l["max"] for l in lags), default=0.0)}
        return fps, lag

    def config_ints(self, *keys):
        return [int(v) for v in config_values(self.bin, self.config, keys, (), self.who)]

    def learner_alone(self, updates):
        """In-process (bench_learner_alone): SolverTrainer updates on batches of the config's shape
        made from real env frames, no DDS, no feeder process competing for the cores (a dds_probe
        feeder took CPU from the learner it measured: the baseline came out below the full
        system). Returns frames/s."""
        la = subprocess.run([os.path.join(self.bin, "bench_learner_alone"), "--config", self.config,
                             "--updates", str(updates), "--set", "learner.threads=1"],
                            check=True, capture_output=True, text=True)
        return json.loads(next(l for l in la.stdout.splitlines() if l.startswith("{")))["frames_per_s"]

    def full_system(self, name, domain, actors, updates, extra=()):
        """solver_learner (until `updates`) + `actors` actors; returns (fps, lag)."""
        log = self.log_path(name)
        learner = self.spawn(self.cmd("solver_learner", name, domain, [f"learner.max_updates={updates}"] + list(extra)),
                             log)
        ps = [self.spawn(self.cmd("actor", name, domain, extra, ["--id", str(i)]), self.log_path(f"{name}_actor_{i}"))
              for i in range(actors)]
        self.wait_learner(learner, log, name)
        self.stop(ps)
        return self.learner_figures(name)

    def cleanup(self):
        shutil.rmtree(self.root, ignore_errors=True)
