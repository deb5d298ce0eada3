#!/usr/bin/env python3
"""Soak benchmark: the setter-solver main job (deploy/experiments/location/remedy.yaml, with no
update or frame budget so it runs the whole time) with 4 actors and the setter learner,
launched by deploy/run_local.sh, for --minutes (30). Every minute it samples the resident memory
(VmRSS, /proc/PID/status) of every process of the run; at the end it stops the run as Ctrl-C
would and prints ONE JSON line:

  t_min         the minutes since the start at which memory was sampled
  rss_series_mb per process: its resident memory at each of those times (null: not running)
  rss_mb        per process: first sample, the sample after the warm-up, the last
  slope_kb_min  per process: the Theil-Sen slope (the median of the slopes between every pair
                of post-warm-up samples, so one step or spike does not move it) over the whole
                post-warm-up period, and over its first and second halves: a plateau has a
                second-half slope near 0, a leak keeps its slope
  growth        per process: the fitted growth, slope x post-warm-up minutes / the fitted level
                at the end of the warm-up
  growth_last   per process: (last - after warm-up) / after warm-up, shown but not judged: with
                the periodic malloc_trim every process's memory is a sawtooth (a climb of
                ~0.1 MB/min, a drop of ~1 MB every 7-14 min, measured on actors), so a
                difference of two samples measures where they fall in it, not growth
  max_growth    the largest fitted growth of any process
  rejected      DDS samples each process dropped (its last metrics record's "rejected")
  crashes       processes that went missing during the run, or exited without their final
                metrics record (what a clean SIGTERM exit writes)
  ok            max_growth < 5%, nothing rejected, no crash (exit code 0, else 1)

Processes are told apart by their executable (/proc/PID/exe), not their command line: the
keepers of deploy/lib/keep.sh carry the actor's command line too (a 3 MB bash each).

The warm-up is 5 minutes (--warmup-minutes), at most half the run: replay buffers, the goal
memory and Cyclone's pools fill in that time, and growth after it is a leak.

  tests/bench/soak/run_soak.py [--minutes 30] [--actors 4] [--bin build/release/bin] [--config ...]
      [--domain 190] [--set key=value ...]
"""
import argparse
import json
import os
import statistics
import shutil
import signal
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
ROLES = ("solver_learner", "setter_learner", "actor")
# Its own DDS domain: the integration tests use 61..64, 101..124, the other benchmarks 70..169.
DOMAIN = 190


def run_processes(name):
    """{process name: pid} of every process of experiment `name`, found by the
    experiment.name=NAME every process is started with: whatever launched them (run_local.sh
    itself, or launch.sh's keepers in their own sessions)."""
    out = {}
    marker = f"experiment.name={name}".encode()
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        comm = exe_name(int(d))
        if comm not in ROLES or marker not in cmdline(int(d)):
            continue
        n = process_name(int(d), comm)
        if n:
            out[n] = int(d)
    return out


def interrupt_group(pgid):
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as fh:
                stat = fh.read()
        except OSError:
            continue
        comm = stat[stat.index("(") + 1:stat.rindex(")")]
        if int(stat[stat.rindex(")") + 2:].split()[2]) == pgid and comm != "tee":
            try:
                os.kill(int(d), signal.SIGINT)
            except OSError:
                pass


def rss_kb(pid):
    try:
        with open(f"/proc/{pid}/status") as fh:
            for line in fh:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def exe_name(pid):
    """The file name of the executable PID runs (a keeper's is bash), or None."""
    try:
        return os.path.basename(os.readlink(f"/proc/{pid}/exe")).removesuffix(" (deleted)")
    except OSError:
        return None


def theil_sen(points):
    """The median of the pairwise slopes of [(t, y)], with the median intercept: (slope, a) for
    y ~ a + slope * t, or None with fewer than 2 distinct times."""
    slopes = [(y2 - y1) / (t2 - t1) for i, (t1, y1) in enumerate(points) for t2, y2 in points[i + 1:] if t2 > t1]
    if not slopes:
        return None
    b = statistics.median(slopes)
    return b, statistics.median(y - b * t for t, y in points)


def fit_growth(series, warmup):
    """{slope_kb_min: {all, first_half, second_half}, growth} of one process's [(t_min, mb)]
    after the warm-up, or None."""
    post = [(t, mb) for t, mb in series if t >= warmup - 1e-6]
    fit = theil_sen(post)
    if fit is None:
        return None
    b, a = fit
    t0, t1 = post[0][0], post[-1][0]
    mid = (t0 + t1) / 2
    halves = [theil_sen([p for p in post if p[0] <= mid + 1e-6]), theil_sen([p for p in post if p[0] >= mid - 1e-6])]
    level = a + b * t0
    return {"slope_kb_min": {"all": round(b * 1024, 1),
                             "first_half": round(halves[0][0] * 1024, 1) if halves[0] else None,
                             "second_half": round(halves[1][0] * 1024, 1) if halves[1] else None},
            "growth": round(b * (t1 - t0) / level, 4) if level > 0 else None}


def cmdline(pid):
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as fh:
            return fh.read().split(b"\0")
    except OSError:
        return []


def process_name(pid, comm):
    """solver_learner, setter_learner or actor_<id> (the metrics file's name), or None."""
    if comm not in ROLES:
        return None
    if comm != "actor":
        return comm
    args = [a.decode() for a in cmdline(pid)]
    return f"actor_{args[args.index('--id') + 1]}" if "--id" in args else None


def last_record(run_dir, name):
    path = os.path.join(run_dir, f"{name}.metrics.jsonl")
    last, final = None, False
    if os.path.exists(path):
        with open(path) as fh:
            for line in fh:
                try:
                    r = json.loads(line)
                except json.JSONDecodeError:
                    continue
                last = r
                final = final or bool(r.get("final"))
    return last, final


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--minutes", type=float, default=30)
    ap.add_argument("--warmup-minutes", type=float, default=5)
    ap.add_argument("--actors", type=int, default=4)
    ap.add_argument("--sample-s", type=float, default=60)
    ap.add_argument("--config", default=os.path.join(ROOT, "deploy/experiments/location/remedy.yaml"))
    ap.add_argument("--bin", default=None, help="binaries (default: run_local.sh's choice)")
    ap.add_argument("--keep", action="store_true", help="keep the run directory")
    ap.add_argument("--domain", type=int, default=DOMAIN, help="DDS domain (two soaks at once need two)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override")
    a = ap.parse_args()
    warmup = min(a.warmup_minutes, a.minutes / 2)
    root = tempfile.mkdtemp(prefix="ssc_soak_")
    name = f"soak_{os.getpid()}"
    run_dir = os.path.join(root, name)
    sets = [f"experiment.name={name}", f"experiment.run_root={root}", f"transport.domain_id={a.domain}",
            "learner.max_updates=0", "learner.lr_anneal_updates=0", "setter.max_updates=0", "actor.max_frames=0"] + a.set
    env = dict(os.environ)
    if a.bin:
        env["SSC_BIN"] = os.path.abspath(a.bin)
    cmd = [os.path.join(ROOT, "deploy/run_local.sh"), a.config, "--actors", str(a.actors)]
    for s in sets:
        cmd += ["--set", s]
    log = open(os.path.join(root, "run_local.out"), "w")
    # SIGINT back to its default in run_local.sh: a soak started in the background (`nohup ... &`)
    # inherits SIGINT ignored, and bash cannot trap a signal ignored on entry, so launch.sh's
    # Ctrl-C handler would never run and the run would go on after the SIGINT below.
    launcher = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=log, stderr=subprocess.STDOUT,
                                start_new_session=True,
                                preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    expected = {"solver_learner", "setter_learner"} | {f"actor_{i}" for i in range(a.actors)}
    pids = {}  # name -> pid
    samples = {}  # name -> [(t_min, rss_mb)]
    times = []  # t_min of each sampling round
    series = {n: [] for n in expected}  # name -> rss_mb or None, one per sampling round
    crashes = []
    t0 = time.time()
    while time.time() - t0 < 60 and set(pids) != expected and launcher.poll() is None:
        for n, pid in run_processes(name).items():
            pids.setdefault(n, pid)
        time.sleep(0.5)
    for n in sorted(expected - set(pids)):
        crashes.append({"process": n, "why": "never started"})
    next_sample = time.time()
    end = t0 + a.minutes * 60
    while time.time() < end + 1 and launcher.poll() is None:
        if time.time() >= next_sample:
            t_min = (time.time() - t0) / 60
            now_running = run_processes(name)
            times.append(round(t_min, 2))
            for n in expected:
                series[n].append(None)
            for n, pid in pids.items():
                kb = rss_kb(pid) if now_running.get(n) == pid else None
                if kb is not None:
                    series[n][-1] = round(kb / 1024, 2)
                if kb is None:
                    # Gone, or restarted under a new pid by a keeper: a crash either way.
                    if not any(c["process"] == n for c in crashes):
                        why = f"pid {pid} gone after {t_min:.1f} min"
                        if n in now_running:
                            why += f", restarted as pid {now_running[n]}"
                        crashes.append({"process": n, "why": why})
                    continue
                samples.setdefault(n, []).append((t_min, kb / 1024))
            next_sample += a.sample_s
            if next_sample > end and time.time() < end:
                next_sample = end
        time.sleep(min(1.0, max(0.0, next_sample - time.time())))
    if launcher.poll() is not None:
        crashes.append({"process": "run_local.sh", "why": f"ended early with exit {launcher.returncode}"})
    # Stop as Ctrl-C does, SIGINT to run_local.sh's process group (whichever of its processes
    # handles it stops the others: SIGTERM, 10 s grace, SIGKILL), but not to the `tee`s that
    # copy the learners' stderr: a learner whose stderr reader died first would die of SIGPIPE
    # before its final record.
    else:
        # 180 s: at load ~40 (other builds and benchmarks on the 2 cores) run_local.sh's stop
        # took longer than 60 s. If it still runs then, deploy/stop.sh stops the processes: the
        # keepers live in sessions of their own, which killing run_local.sh's group leaves running.
        interrupt_group(launcher.pid)
        try:
            launcher.wait(timeout=180)
        except subprocess.TimeoutExpired:
            os.killpg(launcher.pid, signal.SIGKILL)
            launcher.wait()
            subprocess.run([os.path.join(ROOT, "deploy/stop.sh"), run_dir, "--grace", "20"], cwd=ROOT,
                           stdout=log, stderr=subprocess.STDOUT)
            crashes.append({"process": "run_local.sh", "why": "did not stop within 180 s of SIGINT"})
    rejected, rss, growth, growth_last, slopes = {}, {}, {}, {}, {}
    for n in sorted(expected):
        rec, final = last_record(run_dir, n)
        bad = {k: v for k, v in ((rec or {}).get("rejected") or {}).items() if v}
        if bad:
            rejected[n] = bad
        if n in pids and not final and not any(c["process"] == n for c in crashes):
            crashes.append({"process": n, "why": "exited without its final metrics record"})
        s = samples.get(n, [])
        if not s:
            continue
        base = next((mb for t, mb in s if t >= warmup - 1e-6), s[-1][1])
        rss[n] = {"first": round(s[0][1], 1), "after_warmup": round(base, 1), "last": round(s[-1][1], 1)}
        growth_last[n] = round((s[-1][1] - base) / base, 4) if base > 0 else None
        fit = fit_growth(s, warmup)
        if fit:
            slopes[n] = fit["slope_kb_min"]
            growth[n] = fit["growth"]
    max_growth = max((g for g in growth.values() if g is not None), default=None)
    out = {"bench": "soak", "config": os.path.relpath(a.config, ROOT), "sets": a.set, "minutes": a.minutes,
           "warmup_minutes": warmup, "actors": a.actors,
           "samples": max((len(s) for s in samples.values()), default=0),
           "t_min": times, "rss_series_mb": {n: series[n] for n in sorted(expected)},
           "rss_mb": rss, "slope_kb_min": slopes, "growth": growth, "growth_last": growth_last,
           "max_growth": max_growth,
           "rejected": rejected, "rejected_total": sum(sum(v.values()) for v in rejected.values()),
           "crashes": crashes}
    out["ok"] = max_growth is not None and max_growth < 0.05 and not rejected and not crashes
    print(json.dumps(out))
    log.close()
    if a.keep or not out["ok"]:
        print(f"run_soak: run directory kept in {root}", file=sys.stderr)
    else:
        shutil.rmtree(root, ignore_errors=True)
    return 0 if out["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
