#!/usr/bin/env python3
"""Curriculum benchmark: 2D location finding (deploy/experiments/location_setter.yaml), the
solver trained by the real system (solver_learner + setter_learner + actors over DDS on
localhost) under four goal sources:
  setter_paper    the setter with the paper's losses exactly (section 3.3)
  setter_remedy   the setter with the anti-collapse remedy (--remedy, see REMEDY below)
  uniform         uniform goals over the goal box
  oracle          the env's valid goals (uniform over the room)
per seed, to --frames env steps. Every solver checkpoint (one per --every env steps) is evaluated by
solver_eval on the env's fixed eval distribution (>= 500 episodes, the same for every
checkpoint): the whole curve is reported. For the setter conditions it also reports, over
training, the setter's mass on the room and the number of room cells holding more than 0.2% of
its mass (plot_curriculum --stats on the density snapshots), and the feasibility calibration
table (mean solver success of setter goals per f bucket) after --calib-after env steps; for
every condition, the share of the actors' training frames spent on invalid goals per checkpoint
window. Prints one JSON line; --merge FILE... joins earlier lines (by condition and seed) and
adds the reach over all their seeds (paired with the oracle per seed: the lag of the first eval
>= 0.95, the difference of the mean eval to --early steps and the difference at every checkpoint,
each with its mean, 95% interval and sign-flip p) and, for the remedy, the seeds meeting each
target and those meeting all of them (over many seeds, the chance that a two-seed line passes).
--plot PNG draws every condition's curve over its seeds (mean, worst seed, difference
from the oracle).
Targets: the setter reaches 0.95 eval no later than the oracle; with the remedy it stays >= 0.95
to the end and keeps mass on >= 90% of the room's cells at f = 0.5 and 0.75 once the solver has
first reached 0.95; calibration is ordered and each bucket within 0.15 of its f after
--calib-after steps.

  tests/bench/curriculum/run_curriculum_bench.py [--bin build/release/bin] [--seeds 3,4]
      [--frames 3000000] [--conditions setter_paper,setter_remedy,uniform,oracle] [--actors 2]
  tests/bench/curriculum/run_curriculum_bench.py --merge FILE[:COND[=AS],...] ... [--plot curves.png]
"""
import argparse
import bisect
import glob
import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from children import stop_on_signals, track  # noqa: E402
from config_query import config_values  # noqa: E402

# The remedy chosen by measurement (tests/bench/curriculum/README.md has every run): the blend
# form of the feasibility loss is the paper's per-goal form while the solver learns (goals on
# its frontier) and moves to the group form (goals sharing f feasible f on average) as the
# judge's mean success on achieved goals rises, so once the solver has mastered the room the
# setter meets low f with goals outside it instead of folding onto the room's edge. Bounded
# judge logits keep the judge's gradient alive where it is saturated; 8 setter steps per batch
# of new results and a coverage weight of 2 grow the flow's density on the room's cells along
# the box's walls. Each episode's f drawn with density 2f instead of U(0,1) (the setter's losses
# keep f ~ U(0,1)) gives the solver fewer goals it cannot reach: the setter's solver reached 0.95
# at 0.8M on both tuning seeds against 1.2M / 0.8M with U(0,1). A floor on the setter's entropy
# at the box's uniform entropy minus 1.2 nats (4.35, about that of the uniform law on the room's
# 75 cells) keeps it from spending the first ~0.7M steps on the room's corner block, where the
# calibrated setter puts 75-95% of its f = 0.75 mass, while the solver's eval failures are on the
# two arms: first 0.95 at 0.5M on both tuning seeds (100k checkpoints) against 0.6-0.7M without.
# A barrier on the region the solver has been (radius 0.04 of the box's range, 0.64 of a cell
# around each of the last 4096 achieved goals) keeps the low-f goals in the room while the solver
# still fails there, instead of past its walls: paired with the oracle at one budget over seeds
# 3-36 it reaches 0.95 65k steps earlier on average (95% interval [-128k, -1k]; L, without it:
# 44k later over seeds 5-22), no later on 29 of 34, and ties its mean eval to 1M (+0.005), at a
# cost in calibration at low f (success 0.21-0.29 in the f < 0.25 bucket, against ~0.15).
REMEDY = ["setter.feasibility_form=blend", "setter.feasibility_weight=3", "setter.coverage_weight=2",
          "judge.logit_bound=3", "setter.replay_ratio=8", "actor.feasibility_power=2",
          "setter.entropy_floor_weight=10", "setter.entropy_floor_gap=1.2",
          "setter.support_weight=1", "setter.support_radius=0.04"]

ap = argparse.ArgumentParser()
ap.add_argument("--bin", default=os.environ.get("SSC_BIN", "build/release/bin"))
ap.add_argument("--config", default="deploy/experiments/location_setter.yaml")
ap.add_argument("--seeds", default="3,4")
ap.add_argument("--frames", type=int, default=3_000_000)
ap.add_argument("--every", type=int, default=200_000, help="solver checkpoint every N env steps")
ap.add_argument("--episodes", type=int, default=500)
ap.add_argument("--actors", type=int, default=2)
ap.add_argument("--calib-after", type=int, default=500_000)
ap.add_argument("--early", type=int, default=1_000_000,
                help="reach summary: mean eval over the checkpoints to this many env steps")
ap.add_argument("--conditions", default="setter_paper,setter_remedy,uniform,oracle")
ap.add_argument("--remedy", default=",".join(REMEDY), help="config overrides of setter_remedy, comma-separated")
ap.add_argument("--set", action="append", default=[], help="extra override for every run, key=value")
ap.add_argument("--keep", default="", help="keep run directories under this folder")
ap.add_argument("--merge", nargs="+", default=[], metavar="FILE[:COND[=AS],...]",
                help="run nothing: merge the JSON lines of earlier runs (each file's last one, only the named "
                     "conditions if given, COND=AS to merge COND under the name AS; a later file's seed replaces an "
                     "earlier one's) and judge the targets on them")
ap.add_argument("--plot", default="", metavar="PNG",
                help="also draw every condition's eval curve over its seeds (mean, worst seed, mean paired "
                     "difference from the oracle) with plot_metrics from --bin")
args = ap.parse_args()
stop_on_signals("run_curriculum_bench")
repo = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
os.chdir(repo)
if args.episodes < 500:
    sys.exit("run_curriculum_bench: --episodes must be >= 500")
for exe in ("solver_learner", "setter_learner", "actor", "solver_eval", "plot_curriculum", "plot_metrics"):
    if (not args.merge or (exe == "plot_metrics" and args.plot)) and not os.path.exists(os.path.join(args.bin, exe)):
        sys.exit(f"run_curriculum_bench: {os.path.join(args.bin, exe)} is missing (build the release preset)")

# The conditions whose runs carry the setter's density snapshots and calibration table.
SETTERS = ("setter_paper", "setter_remedy")
CONDITIONS = {
    "setter_paper": ["actor.goal_source=setter"],
    "setter_remedy": ["actor.goal_source=setter"] + [kv for kv in args.remedy.split(",") if kv],
    "uniform": ["actor.goal_source=uniform"],
    "oracle": ["actor.goal_source=oracle"],
}


if not args.merge:
    unroll, batch = [int(v) for v in config_values(args.bin, args.config, ["actor.unroll_length", "learner.batch_size"],
                                                    args.set, "run_curriculum_bench")]
    updates = -(-args.frames // (unroll * batch))
    every_updates = max(1, args.every // (unroll * batch))
    root = args.keep or tempfile.mkdtemp(prefix="ssc_curriculum_bench_")
    os.makedirs(root, exist_ok=True)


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


def run(cond, seed, domain):
    name = f"curriculum_{cond}_seed{seed}"
    sets = [f"experiment.name={name}", f"experiment.run_root={root}", f"experiment.seed={seed}",
            f"transport.domain_id={domain}", f"learner.max_updates={updates}",
            f"learner.lr_anneal_updates={updates}", f"learner.checkpoint_every_updates={every_updates}",
            "learner.keep_checkpoints=100000", "setter.checkpoint_interval_s=100000",
            "metrics.report_interval_s=5",
            # 8 x 8 density points per room cell: with 2 x 2 the point nearest a wall of the
            # box sits where the atan squashing needs |x| ~ 20, and the cells along the walls
            # read as nearly empty even when the setter's goals land there.
            "setter.density_grid=128",
            # Every result in results/ was measured with a snapshot every 200 setter steps; the
            # counts of covering snapshots depend on it.
            "setter.density_every_updates=200"] + CONDITIONS[cond] + args.set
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
        procs.append(track(subprocess.Popen([os.path.join(args.bin, exe), "--config", args.config] + flat + list(extra),
                                            stdout=log, stderr=subprocess.STDOUT)))
        return procs[-1]

    t0 = time.time()
    learner = spawn("solver_learner")
    if cond.startswith("setter"):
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
    ev = subprocess.run([os.path.join(args.bin, "solver_eval"), "--config", args.config, "--episodes",
                         str(args.episodes)] + flat + ["--set", "actor.num_envs=100"] + ckpts,
                        check=True, capture_output=True, text=True)
    curve = sorted((json.loads(l) for l in ev.stdout.splitlines() if l.startswith("{")), key=lambda r: r["frames"])
    first = lambda thr: next((r["frames"] for r in curve if r["success"] >= thr), None)
    out = {"seed": seed, "train_s": round(train_s, 1),
           "curve": [[r["frames"], round(r["success"], 4)] for r in curve],
           "frames_to_0.95": first(0.95)}
    reached = out["frames_to_0.95"]
    out["min_success_after_0.95"] = (min(r["success"] for r in curve if r["frames"] >= reached)
                                     if reached is not None else None)
    # Stability once learnt: how many checkpoints from the first eval >= 0.9 on fall below 0.8.
    # With a dense --every (16k steps) this shows the solver's parameter-level oscillations,
    # which 200k-step checkpoints sample only now and then.
    i9 = next((i for i, r in enumerate(curve) if r["success"] >= 0.9), None)
    post = [r["success"] for r in curve[i9:]] if i9 is not None else []
    out["after_0.9"] = {"frames": curve[i9]["frames"] if i9 is not None else None, "checkpoints": len(post),
                        "below_0.8": sum(v < 0.8 for v in post),
                        "mean": round(sum(post) / len(post), 4) if post else None}
    learner_recs = [r for r in records(os.path.join(run_dir, "solver_learner.metrics.jsonl")) if "frames" in r]
    # The share of the actors' training frames spent on goals no expert could reach, per
    # checkpoint window (solver env steps at the window's end): such an episode always runs to
    # the step limit, so a setter asking for goals the solver fails on pays for it in frames.
    windows = {}
    for path in glob.glob(os.path.join(run_dir, "actor_*.metrics.jsonl")):
        prev = 0
        for r in records(path):
            if "frames" not in r:
                continue
            step, prev = r["frames"] - prev, r["frames"]
            by_source = r.get("invalid_goal_frame_fraction")
            if step > 0 and by_source:
                w = windows.setdefault(frames_at(r["t"], learner_recs) // args.every, [0.0, 0])
                w[0] += step * sum(by_source.values())
                w[1] += step
    out["invalid_goal_frame_share"] = [[(b + 1) * args.every, round(a / n, 3)] for b, (a, n) in sorted(windows.items())]
    if cond.startswith("setter"):
        dens = os.path.join(run_dir, "setter_density.jsonl")
        st = subprocess.run([os.path.join(args.bin, "plot_curriculum"), "--config", args.config] + flat +
                            [dens, "--stats", "--out", os.path.join(run_dir, "curriculum.png")],
                            check=True, capture_output=True, text=True)
        snaps = [json.loads(l) for l in st.stdout.splitlines() if l.startswith("{")]
        setter_recs = records(os.path.join(run_dir, "setter_learner.metrics.jsonl"))
        out["room"] = [{"frames": frames_at(s["t"], learner_recs) if "t" in s else None, "step": s["step"],
                        "valid_fraction": {k: round(v, 4) for k, v in s["valid_fraction"].items()},
                        "covered_cells": s["covered_cells"], "room_cells": s["valid_cells"]}
                       for s in (dict(x, t=y.get("t")) for x, y in zip(snaps, records(dens)))]
        # Calibration after calib_after env steps: episodes and successes summed per f bucket.
        sums = {}
        for r in setter_recs:
            if "calibration" not in r or frames_at(r["t"], learner_recs) < args.calib_after:
                continue
            for b, v in r["calibration"].items():
                if v["episodes"] and v["success"] is not None:
                    e, s = sums.get(b, (0, 0.0))
                    sums[b] = (e + v["episodes"], s + v["success"] * v["episodes"])
        out["calibration"] = {b: {"episodes": e, "success": round(s / e, 4)} for b, (e, s) in sorted(sums.items())}
        out["heat_map"] = os.path.join(run_dir, "curriculum.png")
    return out


result = {"bench": "curriculum", "env": "location2d", "config": args.config, "frames_budget": args.frames,
          "eval_episodes": args.episodes, "actors": args.actors, "remedy": args.remedy.split(","),
          "conditions": {}}
t_start = time.time()
domain = 80
for cond in [] if args.merge else args.conditions.split(","):
    if cond not in CONDITIONS:
        sys.exit(f"run_curriculum_bench: unknown condition '{cond}' (known: {', '.join(CONDITIONS)})")
    result["conditions"][cond] = []
    for seed in [int(s) for s in args.seeds.split(",")]:
        domain += 1
        result["conditions"][cond].append(run(cond, seed, domain))
        print(f"run_curriculum_bench: {cond} seed {seed} done ({time.time() - t_start:.0f} s)", file=sys.stderr)
# The env-step budget of each (condition, seed) run. The solver's learning rate anneals to 0 at the
# budget, so runs of different budgets are different learners and their pairing is flagged.
budget_of = {}
if args.merge:
    result.update(frames_budget=None, remedy=None, merged={})
    for spec in args.merge:
        path, _, only = spec.partition(":")
        try:
            line = [l for l in open(path) if l.startswith("{")][-1]
        except (OSError, IndexError):
            sys.exit(f"run_curriculum_bench: --merge {path}: no JSON line to read")
        part = json.loads(line)
        keep = only.split(",") if only else list(part["conditions"])
        for item in keep:
            # COND=AS merges the file's COND under the name AS: a second run of the oracle, say,
            # read as a source of its own and paired with the first like any other.
            cond, _, name = item.partition("=")
            name = name or cond
            if cond not in part["conditions"]:
                sys.exit(f"run_curriculum_bench: --merge {path} has no condition '{cond}'")
            if name in SETTERS and cond not in SETTERS:
                sys.exit(f"run_curriculum_bench: --merge {spec}: only a setter condition can be merged as '{name}'")
            runs = {s["seed"]: s for s in result["conditions"].get(name, [])}
            runs.update({s["seed"]: s for s in part["conditions"][cond]})
            result["conditions"][name] = [runs[k] for k in sorted(runs)]
            budget_of.update({(name, s["seed"]): part["frames_budget"] for s in part["conditions"][cond]})
            result["merged"].setdefault(name, []).append(
                {"from": path, "condition": cond, "seeds": [s["seed"] for s in part["conditions"][cond]],
                 "frames_budget": part["frames_budget"]} | ({"remedy": part["remedy"]} if cond == "setter_remedy" else {}))

C = result["conditions"]


def reach(cond):
    return {s["seed"]: s["frames_to_0.95"] for s in C.get(cond, [])}


def no_later_than_oracle(cond):
    """Per seed of cond: reached 0.95 no later than the oracle (None: the oracle did not reach)."""
    oracle = reach("oracle")
    return {seed: (None if oracle.get(seed) is None else s is not None and s <= oracle[seed])
            for seed, s in reach(cond).items()}


def count(flags):
    return f"{sum(flags)}/{len(flags)}"


targets = {}
if "oracle" in C:
    for cond in SETTERS:
        if cond in C:
            targets[f"{cond}_reaches_0.95_no_later_than_oracle"] = all(
                v is True for v in no_later_than_oracle(cond).values())
if "setter_remedy" in C:
    rem = C["setter_remedy"]
    stays = [(s["min_success_after_0.95"] or 0) >= 0.95 for s in rem]
    targets["remedy_stays_0.95_to_end"] = all(stays)
    # Coverage is asked of the curriculum after mastery (the solver's first eval >= 0.95): before
    # that, calibration itself keeps the f = 0.75 goals on the part of the room the solver can
    # already reach. The minimum from --calib-after on is reported too.
    def since(s, frames):
        return [r for r in s["room"] if r["frames"] and frames is not None and r["frames"] >= frames]

    def min_cells(snaps):
        return {f: min((r["covered_cells"][f] for r in snaps), default=None) for f in ("f050", "f075")}

    def covers(r):
        return all(r["covered_cells"][f] >= 0.9 * r["room_cells"] for f in ("f050", "f075"))

    for s in C.get("setter_paper", []) + rem:
        after = since(s, s["frames_to_0.95"])
        s["min_covered_cells_after_0.95"] = min_cells(after)
        s["min_covered_cells_after_calib"] = min_cells(since(s, args.calib_after))
        s["snapshots_covering_0.9_after_0.95"] = f"{sum(map(covers, after))}/{len(after)}"
    covered = [bool(after) and all(map(covers, after)) for after in (since(s, s["frames_to_0.95"]) for s in rem)]
    targets["remedy_covers_0.9_of_room_at_f>=0.5_after_0.95"] = all(covered)
    for s in C.get("setter_paper", []) + rem:
        cal = s["calibration"]
        keys = sorted(cal)
        rates = [cal[k]["success"] for k in keys]
        centres = [0.125 + 0.25 * i for i in range(len(keys))]
        full = len(rates) == 4  # a bucket without episodes after --calib-after is not calibrated
        s["calibration_ordered"] = full and all(a < b for a, b in zip(rates, rates[1:]))
        s["calibration_within_0.15"] = full and all(abs(r - c) <= 0.15 for r, c in zip(rates, centres))
    targets["remedy_calibration_ordered"] = all(s["calibration_ordered"] for s in rem)
    targets["remedy_calibration_within_0.15"] = all(s["calibration_within_0.15"] for s in rem)
    # The same per-seed targets, counted: which seeds a merged "false" comes from. Over many
    # seeds, "every_target" is the share of seeds on which the two-seed bench's line would pass.
    calibrated = [s["calibration_ordered"] and s["calibration_within_0.15"] for s in rem]
    meeting = {"stays_0.95_to_end": count(stays), "covers_0.9_of_room_after_0.95": count(covered),
               "calibration_ordered_and_within_0.15": count(calibrated)}
    if "oracle" in C:
        early = no_later_than_oracle("setter_remedy")
        in_time = [early.get(s["seed"]) is True for s in rem]
        meeting["reaches_0.95_no_later_than_oracle"] = count(in_time)
        every = [all(v) for v in zip(in_time, stays, covered, calibrated)]
        meeting["every_target"] = count(every)
        meeting["seeds_meeting_every_target"] = [s["seed"] for s, ok in zip(rem, every) if ok]
    result["remedy_seeds_meeting"] = meeting
result["targets"] = targets
# Two-sided 0.975 quantiles of Student's t for 1..30 degrees of freedom.
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042]


def sign_flip_extremes(d):
    """How many of the 2^n sign patterns of d give a sum at least as far from zero as d's own.
    The patterns are walked in Gray-code order, so each differs from the last in one sign."""
    target, total, signs, extreme = abs(sum(d)) - 1e-9, sum(d), [1] * len(d), 1
    for k in range(1, 2 ** len(d)):
        i = (k & -k).bit_length() - 1
        total -= 2 * signs[i] * d[i]
        signs[i] = -signs[i]
        extreme += abs(total) >= target
    return extreme


def paired(mine, oracle, digits):
    """mine[seed] - oracle[seed] over the seeds both have: per seed, the mean, its 95% t interval
    and the exact two-sided sign-flip permutation p of a zero mean (every one of the 2^n sign
    patterns; the seeds are paired, so each seed's own difficulty cancels)."""
    def rnd(x):
        return round(x, digits) if digits else round(x)

    diffs = {seed: rnd(mine[seed] - oracle[seed]) for seed in sorted(mine)
             if mine[seed] is not None and oracle.get(seed) is not None}
    d = list(diffs.values())
    n = len(d)
    out = {"per_seed": diffs, "below_tied_above": [sum(x < 0 for x in d), sum(x == 0 for x in d), sum(x > 0 for x in d)]}
    if n < 2:
        return out
    mean = sum(d) / n
    half = (T975[n - 2] if n - 1 <= len(T975) else 1.96) * statistics.stdev(d) / n ** 0.5
    if n <= 20:
        out["sign_flip_p"] = round(sign_flip_extremes(d) / 2 ** n, 3)
    out.update(mean=rnd(mean), ci95=[rnd(mean - half), rnd(mean + half)])
    return out


def early_mean_eval(cond):
    """Per seed: the mean eval success over the checkpoints to --early env steps, the area under
    the curve while the solver learns; unlike the first step at 0.95 it does not hinge on one
    checkpoint's side of the line."""
    out = {}
    for s in C.get(cond, []):
        early = [v for f, v in s["curve"] if f <= args.early]
        out[s["seed"]] = round(sum(early) / len(early), 4) if early else None
    return out


def curves_of(cond):
    """{seed: {env steps: eval success}} of cond's runs."""
    return {s["seed"]: dict(s["curve"]) for s in C.get(cond, [])}


def by_checkpoint_minus_oracle(cond):
    """At each checkpoint every seed of cond and of the oracle has: the eval difference from the
    oracle paired by seed (the whole curve, where the area to --early sums it up)."""
    curves = curves_of(cond)
    oracle = {seed: c for seed, c in curves_of("oracle").items() if seed in curves}
    if not oracle:
        return {}
    xs = sorted(set.intersection(*(set(c) for c in list(curves.values()) + list(oracle.values()))))
    out = {}
    for x in xs:
        p = paired({seed: c[x] for seed, c in curves.items()}, {seed: c[x] for seed, c in oracle.items()}, 4)
        out[str(x)] = {k: v for k, v in p.items() if k != "per_seed"}
    return out


# Reach over every seed of a merge: the targets above ask it of each seed, which on two seeds is
# near a coin flip when two sources reach 0.95 at about the same step; the count, the mean and
# the differences paired by seed over more seeds tell a tie from a lag. A run that never reached
# counts as not reaching.
summary = {}
oracle_reach, oracle_early = reach("oracle"), early_mean_eval("oracle")
for cond in C:
    frames = reach(cond)
    got = [v for v in frames.values() if v is not None]
    early = early_mean_eval(cond)
    early_got = [v for v in early.values() if v is not None]
    summary[cond] = {"seeds": sorted(frames), "reached": f"{len(got)}/{len(frames)}",
                     "mean_frames_to_0.95": round(sum(got) / len(got)) if got else None,
                     f"mean_eval_to_{args.early}": round(sum(early_got) / len(early_got), 4) if early_got else None}
    if cond != "oracle" and "oracle" in C:
        unmatched = sorted(seed for seed in frames if seed in oracle_reach
                           and budget_of.get((cond, seed), args.frames) != budget_of.get(("oracle", seed), args.frames))
        if unmatched:
            summary[cond]["paired_with_another_budget"] = unmatched
            print(f"run_curriculum_bench: warning: {cond} is paired with oracle runs of another --frames budget "
                  f"(the learning rate anneals to it) on seeds {','.join(map(str, unmatched))}", file=sys.stderr)
        summary[cond]["no_later_than_oracle"] = count([v for v in no_later_than_oracle(cond).values() if v is not None])
        summary[cond]["lag_behind_oracle"] = paired(frames, oracle_reach, 0)
        summary[cond][f"mean_eval_to_{args.early}_minus_oracle"] = paired(early, oracle_early, 4)
        summary[cond]["eval_minus_oracle_by_checkpoint"] = by_checkpoint_minus_oracle(cond)
result["reach_summary"] = summary


def plot_curves(png):
    """The whole eval curve of every condition, at the checkpoints every one of its seeds has:
    the mean over seeds, the worst seed, and the mean of its per-seed difference from the
    oracle's curve (seeds the oracle has too)."""
    tmp = tempfile.mkdtemp(prefix="ssc_curriculum_plot_")
    oracle = curves_of("oracle")
    files = []
    for cond in C:
        curves = curves_of(cond)
        xs = sorted(set.intersection(*(set(c) for c in curves.values())))
        path = os.path.join(tmp, f"{cond}.jsonl")
        with open(path, "w") as fh:
            for x in xs:
                vals = [c[x] for c in curves.values()]
                rec = {"frames": x, "mean_eval": sum(vals) / len(vals), "worst_seed_eval": min(vals)}
                diffs = [c[x] - oracle[s][x] for s, c in curves.items() if x in oracle.get(s, {})]
                if diffs:  # the oracle's own: the zero line the others are read against
                    rec["mean_eval_minus_oracle"] = sum(diffs) / len(diffs)
                fh.write(json.dumps(rec) + "\n")
        files.append(f"{path}={cond} ({len(curves)} seeds)")
    seeds = sorted({s["seed"] for runs in C.values() for s in runs})
    subprocess.run([os.path.join(args.bin, "plot_metrics"), "--out", png, "--x", "frames",
                    "--title", f"curriculum bench, seeds {','.join(map(str, seeds))}",
                    "--panel", "mean_eval;worst_seed_eval;mean_eval_minus_oracle"] + files, check=True)
    shutil.rmtree(tmp)


if args.plot:
    plot_curves(args.plot)
    result["plot"] = args.plot
result["wall_s"] = round(time.time() - t_start, 1)
print(json.dumps(result))
if not args.merge and not args.keep:
    shutil.rmtree(root, ignore_errors=True)  # the JSON line holds what was measured; --keep keeps the runs
