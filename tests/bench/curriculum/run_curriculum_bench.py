#!/usr/bin/env python3
"""Curriculum benchmark: 2D location finding, the solver trained by the real system
(solver_learner, setter_learner when the goals come from the setter, and actors over DDS on
localhost) under each condition of deploy/experiments/location/, one config file a condition:
  paper     the setter with the paper's losses exactly (section 3.3)
  remedy    the setter with the measured remedy against their collapse after mastery
  uniform   uniform goals over the goal box
  oracle    the env's valid goals (uniform over the room), the reference every run is paired with
per seed, to --frames env steps (the solver's learning rate anneals to 0 there). Every solver
checkpoint (one per --every env steps) is evaluated by solver_eval on the env's fixed eval
distribution (>= 500 episodes, the same for every checkpoint). For the setter conditions it also
reads, over training, the setter's mass on the room and the room cells holding more than 0.2% of
it (plot_curriculum --stats on the density snapshots), and the solver's success on setter goals
per f bucket after --calib-after env steps. Prints one JSON line per run (condition, seed,
budget, run number) as it ends, then the summary of the runs made; deploy/experiments/location/
runs.jsonl holds the runs RESULTS.md beside it reports.

--merge FILE... runs nothing: it reads the run lines of the files (only --seeds if given) and
prints their summary (paired_stats.py): each source paired with the oracle's run of the same
seed and budget (the count reaching eval 0.95 no later, the lag of the first eval >= 0.95 and
the difference of the mean eval to --early steps, each with its 95% interval), and per
condition and budget what the curriculum does after mastery. --plot PNG draws every source's
eval curve over its seeds (mean, worst seed, mean paired difference from the oracle);
--plot-coverage PNG the setter conditions' covered room cells at f = 0.5 over training.

  tests/bench/curriculum/run_curriculum_bench.py [--bin build/release/bin] [--seeds 3,4]
      [--frames 3000000] [--conditions paper,remedy,uniform,oracle] [--run 1] [--actors 2] >> runs.jsonl
  tests/bench/curriculum/run_curriculum_bench.py --merge deploy/experiments/location/runs.jsonl
      [--seeds 23-36] [--plot curves.png [--plot-sources oracle,remedy]] [--plot-coverage coverage.png]
"""
import argparse
import bisect
import glob
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SYSTEM_PYTHON = "/usr/bin/python3"
try:
    import scipy  # noqa: F401
except ImportError:
    # Debian's python3-scipy is installed for the system python; another python3 first on PATH
    # (a version manager's) does not see it.
    if os.path.realpath(sys.executable) != os.path.realpath(SYSTEM_PYTHON) and os.access(SYSTEM_PYTHON, os.X_OK):
        os.execv(SYSTEM_PYTHON, [SYSTEM_PYTHON, os.path.abspath(__file__)] + sys.argv[1:])
    sys.exit("run_curriculum_bench: needs scipy (deploy/install_deps.sh installs python3-scipy)")
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, HERE)
from children import stop_on_signals, track  # noqa: E402
from config_query import config_values  # noqa: E402
import paired_stats as ps  # noqa: E402

LOCATION = "deploy/experiments/location"


def seed_list(text):
    """'3,4' or '23-36' or '3,5-7' -> [3, 4] ..."""
    out = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    return out


ap = argparse.ArgumentParser()
ap.add_argument("--bin", default=os.environ.get("SSC_BIN", "build/release/bin"))
ap.add_argument("--conditions", default="paper,remedy,uniform,oracle",
                help=f"config names in {LOCATION}/ (or paths to configs), comma-separated")
ap.add_argument("--seeds", default=None, help="seeds to run (default 3,4), or with --merge those to read: 3,4 or 23-36")
ap.add_argument("--frames", type=int, default=3_000_000)
ap.add_argument("--every", type=int, default=200_000, help="solver checkpoint every N env steps")
ap.add_argument("--run", type=int, default=1, help="run number of these runs: 2 for a second run of a condition, "
                                                     "seed and budget already in a data file")
ap.add_argument("--episodes", type=int, default=500)
ap.add_argument("--actors", type=int, default=2)
ap.add_argument("--calib-after", type=int, default=500_000)
ap.add_argument("--early", type=int, default=1_000_000,
                help="summary: mean eval over the checkpoints to this many env steps")
ap.add_argument("--set", action="append", default=[], help="extra override for every run, key=value")
ap.add_argument("--keep", default="", help="keep run directories (and the heat maps) under this folder")
ap.add_argument("--merge", nargs="+", default=[], metavar="FILE",
                help="run nothing: summarise the run lines of these files")
ap.add_argument("--plot", default="", metavar="PNG",
                help="also draw every source's eval curve over its seeds with plot_metrics from --bin")
ap.add_argument("--plot-sources", default="", metavar="NAME,...",
                help="--plot: only these sources (condition, or condition_runN for a rerun); default every one")
ap.add_argument("--plot-coverage", default="", metavar="PNG",
                help="also draw the setter conditions' covered room cells at f = 0.5 over training")
args = ap.parse_args()
stop_on_signals("run_curriculum_bench")
repo = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
os.chdir(repo)
if args.episodes < 500:
    sys.exit("run_curriculum_bench: --episodes must be >= 500")
seeds = seed_list(args.seeds) if args.seeds else None
needed = ["plot_metrics"] if args.plot or args.plot_coverage else []
if not args.merge:
    needed += ["solver_learner", "setter_learner", "actor", "solver_eval", "plot_curriculum"]
for exe in needed:
    if not os.path.exists(os.path.join(args.bin, exe)):
        sys.exit(f"run_curriculum_bench: {os.path.join(args.bin, exe)} is missing (build the release preset)")


def condition_config(name):
    path = name if name.endswith(".yaml") else os.path.join(LOCATION, f"{name}.yaml")
    if not os.path.exists(path):
        known = sorted(f[:-5] for f in os.listdir(LOCATION) if f.endswith(".yaml"))
        sys.exit(f"run_curriculum_bench: no config {path} (known conditions: {', '.join(known)})")
    return os.path.splitext(os.path.basename(path))[0], path


def records(path):
    out = []
    if os.path.exists(path):
        for line in open(path):
            try:
                out.append(json.loads(line))
            except json.JSONDecodeError:
                pass
    return out


def frames_at(t, learner):
    """Solver env steps at unix time t (interpolated from the solver learner's records)."""
    ts = [r["t"] for r in learner]
    i = bisect.bisect_left(ts, t)
    if i == 0:
        return learner[0]["frames"] if learner else 0
    if i >= len(ts):
        return learner[-1]["frames"]
    a, b = learner[i - 1], learner[i]
    w = (t - a["t"]) / max(1e-9, b["t"] - a["t"])
    return int(a["frames"] + w * (b["frames"] - a["frames"]))


def run(cond, config, seed, domain, root):
    unroll, batch, goal_source = config_values(
        args.bin, config, ["actor.unroll_length", "learner.batch_size", "actor.goal_source"], args.set,
        "run_curriculum_bench")
    updates = -(-args.frames // (int(unroll) * int(batch)))
    every_updates = max(1, args.every // (int(unroll) * int(batch)))
    setter = goal_source == "setter"
    name = f"curriculum_{cond}_seed{seed}_run{args.run}"
    sets = [f"experiment.name={name}", f"experiment.run_root={root}", f"experiment.seed={seed}",
            f"transport.domain_id={domain}", f"learner.max_updates={updates}",
            f"learner.lr_anneal_updates={updates}", f"learner.checkpoint_every_updates={every_updates}",
            "learner.keep_checkpoints=100000", "setter.checkpoint_interval_s=100000",
            # Only the --every checkpoints: on a slow or shared machine the learner's 60 s
            # interval would add checkpoints between them, and the first eval >= 0.95 would be
            # read on a finer grid than the runs it is paired with.
            "learner.checkpoint_interval_s=100000",
            "metrics.report_interval_s=5",
            # 8 x 8 density points per room cell: with 2 x 2 the point nearest a wall of the
            # box sits where the atan squashing needs |x| ~ 20, and the cells along the walls
            # read as nearly empty even when the setter's goals land there.
            "setter.density_grid=128",
            # Every run in runs.jsonl was measured with a snapshot every 200 setter steps; the
            # counts of covering snapshots depend on it.
            "setter.density_every_updates=200"] + args.set
    flat = sum([["--set", kv] for kv in sets], [])
    run_dir = os.path.join(root, name)
    # A run directory holds one run: metrics and density files are appended to and the
    # checkpoints are globbed, so an earlier run's would be read as this one's.
    if os.path.isdir(run_dir) and os.listdir(run_dir):
        sys.exit(f"run_curriculum_bench: {run_dir} already holds a run; remove it or pass another --keep")
    os.makedirs(run_dir, exist_ok=True)
    procs = []

    def spawn(exe, extra=()):
        log = open(os.path.join(run_dir, f"{exe}_{len(procs)}.stdout"), "w")
        procs.append(track(subprocess.Popen([os.path.join(args.bin, exe), "--config", config] + flat + list(extra),
                                            stdout=log, stderr=subprocess.STDOUT)))
        return procs[-1]

    t0 = time.time()
    learner = spawn("solver_learner")
    if setter:
        spawn("setter_learner")
    for i in range(args.actors):
        spawn("actor", ["--id", str(i)])
    while learner.poll() is None:
        for p in procs[1:]:
            if p.poll() not in (None, 0):
                for q in procs:
                    if q.poll() is None:
                        q.kill()
                sys.exit(f"run_curriculum_bench: {p.args[0]} exited with {p.returncode} in {run_dir}")
        time.sleep(1)
    train_s = time.time() - t0
    for p in procs[1:]:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    for p in procs[1:]:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
    if learner.returncode != 0:
        sys.exit(f"run_curriculum_bench: solver_learner exited with {learner.returncode} in {run_dir}")

    ckpts = sorted(glob.glob(os.path.join(run_dir, "checkpoints", "solver", "ckpt-*.ssc")))
    ev = subprocess.run([os.path.join(args.bin, "solver_eval"), "--config", config, "--episodes",
                         str(args.episodes)] + flat + ["--set", "actor.num_envs=100"] + ckpts,
                        check=True, capture_output=True, text=True)
    curve = sorted((json.loads(l) for l in ev.stdout.splitlines() if l.startswith("{")), key=lambda r: r["frames"])
    reached = next((r["frames"] for r in curve if r["success"] >= 0.95), None)
    out = {"bench": "curriculum", "condition": cond, "config": config, "seed": seed, "budget": args.frames,
           "run": args.run, "every": args.every, "eval_episodes": args.episodes, "actors": args.actors,
           "set": args.set, "train_s": round(train_s, 1),
           "curve": [[r["frames"], round(r["success"], 4)] for r in curve], "frames_to_0.95": reached,
           "min_success_after_0.95": (min(r["success"] for r in curve if r["frames"] >= reached)
                                      if reached is not None else None)}
    if setter:
        learner_recs = [r for r in records(os.path.join(run_dir, "solver_learner.metrics.jsonl")) if "frames" in r]
        dens = os.path.join(run_dir, "setter_density.jsonl")
        st = subprocess.run([os.path.join(args.bin, "plot_curriculum"), "--config", config] + flat +
                            [dens, "--stats", "--out", os.path.join(run_dir, "curriculum.png")],
                            check=True, capture_output=True, text=True)
        snaps = [json.loads(l) for l in st.stdout.splitlines() if l.startswith("{")]
        out["room"] = [{"frames": frames_at(y["t"], learner_recs) if "t" in y else None, "step": s["step"],
                        "valid_fraction": {k: round(v, 4) for k, v in s["valid_fraction"].items()},
                        "covered_cells": s["covered_cells"], "room_cells": s["valid_cells"]}
                       for s, y in zip(snaps, records(dens))]
        # Calibration after calib_after env steps: episodes and successes summed per f bucket.
        sums = {}
        for r in records(os.path.join(run_dir, "setter_learner.metrics.jsonl")):
            if "calibration" not in r or frames_at(r["t"], learner_recs) < args.calib_after:
                continue
            for b, v in r["calibration"].items():
                if v["episodes"] and v["success"] is not None:
                    e, s = sums.get(b, (0, 0.0))
                    sums[b] = (e + v["episodes"], s + v["success"] * v["episodes"])
        out["calibration"] = {b: {"episodes": e, "success": round(s / e, 4)} for b, (e, s) in sorted(sums.items())}
        if args.keep:
            out["heat_map"] = os.path.join(run_dir, "curriculum.png")
    return out


def smallest_budget_per_seed(runs):
    """{seed: run}: per seed the run of the smallest budget, so a source's mean curve counts each
    seed once."""
    out = {}
    for r in sorted(runs, key=lambda r: -r["budget"]):
        out[r["seed"]] = r
    return out


def draw(png, files, panels, title):
    subprocess.run([os.path.join(args.bin, "plot_metrics"), "--out", png, "--x", "frames", "--title", title,
                    "--panel", panels] + files, check=True)


def plot_curves(runs, png):
    """Every source's eval curve at the checkpoints all its seeds have: the mean over seeds, the
    worst seed, and the mean of its per-seed difference from the oracle's run of that seed and
    budget (the oracle's own line is the zero the others are read against)."""
    tmp = tempfile.mkdtemp(prefix="ssc_curriculum_plot_")
    oracle = {(r["seed"], r["budget"]): dict(r["curve"]) for r in runs if ps.source(r) == ps.ORACLE}
    files = []
    names = {ps.source(r) for r in runs}
    if args.plot_sources:
        unknown = set(args.plot_sources.split(",")) - names
        if unknown:
            sys.exit(f"run_curriculum_bench: --plot-sources: no runs of {', '.join(sorted(unknown))}")
        names = set(args.plot_sources.split(","))
    for name in sorted(names, key=lambda n: (n != ps.ORACLE, n)):
        chosen = smallest_budget_per_seed([r for r in runs if ps.source(r) == name])
        curves = {seed: dict(r["curve"]) for seed, r in chosen.items()}
        xs = sorted(set.intersection(*(set(c) for c in curves.values())))
        path = os.path.join(tmp, f"{name}.jsonl")
        with open(path, "w") as fh:
            for x in xs:
                vals = [c[x] for c in curves.values()]
                rec = {"frames": x, "mean_eval": sum(vals) / len(vals), "worst_seed_eval": min(vals)}
                diffs = [c[x] - oracle[(s, chosen[s]["budget"])][x] for s, c in curves.items()
                         if x in oracle.get((s, chosen[s]["budget"]), {})]
                if diffs:
                    rec["mean_eval_minus_oracle"] = sum(diffs) / len(diffs)
                fh.write(json.dumps(rec) + "\n")
        budgets = "/".join(f"{b / 1e6:g}M" for b in sorted({r["budget"] for r in chosen.values()}))
        files.append(f"{path}={name} ({len(curves)} seeds, {budgets})")
    draw(png, files, "mean_eval;worst_seed_eval;mean_eval_minus_oracle", "curriculum bench, eval success")
    shutil.rmtree(tmp)


def interpolate(points, x):
    """Linear interpolation of sorted (x, y) points at x (inside their range)."""
    i = bisect.bisect_left([p[0] for p in points], x)
    if points[i][0] == x or i == 0:
        return points[i][1]
    (xa, ya), (xb, yb) = points[i - 1], points[i]
    return ya + (yb - ya) * (x - xa) / (xb - xa)


def plot_coverage(runs, png, step=100_000):
    """The setter conditions' room cells holding > 0.2% of the setter's mass at f = 0.5 over
    training, per condition and budget: the mean over runs and the run with the fewest, each
    run's snapshots (taken at its own env steps) interpolated onto a grid of `step` env steps
    over the span every run covers."""
    tmp = tempfile.mkdtemp(prefix="ssc_curriculum_plot_")
    files = []
    for cond, budget in sorted({(r["condition"], r["budget"]) for r in runs if "room" in r}):
        rs = [r for r in runs if r["condition"] == cond and r["budget"] == budget]
        series = [sorted({s["frames"]: s["covered_cells"]["f050"] for s in r["room"] if s["frames"] is not None}.items())
                  for r in rs]
        series = [p for p in series if p]
        lo = -(-max(p[0][0] for p in series) // step) * step
        hi = min(p[-1][0] for p in series)
        path = os.path.join(tmp, f"{cond}_{budget}.jsonl")
        with open(path, "w") as fh:
            for x in range(lo, hi + 1, step):
                vals = [interpolate(p, x) for p in series]
                fh.write(json.dumps({"frames": x, "mean_covered_cells_f050": sum(vals) / len(vals),
                                     "fewest_covered_cells_f050": min(vals)}) + "\n")
        files.append(f"{path}={cond} ({len(series)} runs, {budget / 1e6:g}M)")
    draw(png, files, "mean_covered_cells_f050;fewest_covered_cells_f050",
         "curriculum bench, room cells (of 75) with setter mass at f = 0.5")
    shutil.rmtree(tmp)


t_start = time.time()
if args.merge:
    runs = ps.read_runs(args.merge, seeds)
    if not runs:
        sys.exit(f"run_curriculum_bench: no run lines in {' '.join(args.merge)}")
else:
    root = args.keep or tempfile.mkdtemp(prefix="ssc_curriculum_bench_")
    os.makedirs(root, exist_ok=True)
    runs, domain = [], 80
    for cond, config in (condition_config(c) for c in args.conditions.split(",")):
        for seed in seeds or [3, 4]:
            domain += 1
            runs.append(run(cond, config, seed, domain, root))
            print(json.dumps(runs[-1]), flush=True)
            print(f"run_curriculum_bench: {cond} seed {seed} done ({time.time() - t_start:.0f} s)", file=sys.stderr)
summary = {"bench": "curriculum", "summary_of": args.merge or "the runs above", "seeds": args.seeds,
           "runs": len(runs), "early": args.early, "by_condition_and_budget": ps.by_budget(runs, args.early),
           "against_oracle": ps.against_oracle(runs, args.early)}
if args.plot:
    plot_curves(runs, args.plot)
    summary["plot"] = args.plot
if args.plot_coverage:
    plot_coverage(runs, args.plot_coverage)
    summary["plot_coverage"] = args.plot_coverage
summary["wall_s"] = round(time.time() - t_start, 1)
print(json.dumps(summary))
if not args.merge and not args.keep:
    shutil.rmtree(root, ignore_errors=True)  # the JSON lines hold what was measured; --keep keeps the runs
