"""What the curriculum bench reports over many runs: each run (one JSON line of
run_curriculum_bench.py) paired with the oracle's run of the same seed and the same --frames
budget (the solver's learning rate anneals to 0 at the budget, so runs of two budgets are two
different learners), and the mean of the paired differences with its 95% Student t interval
and, for up to 20 pairs, the exact two-sided sign-flip p of a zero mean.

A run is named by its condition and its run number: the second run of the oracle on a seed and
budget is the source "oracle_run2", paired with the first like any other source, which gives
the oracle against itself, the noise floor of every comparison."""
import json
import statistics

from scipy import stats

ORACLE = "oracle"
# The sign-flip test walks all 2^n sign patterns.
MAX_SIGN_FLIP_PAIRS = 20


def read_runs(paths, seeds=None):
    """The run lines of the given files (lines naming a condition; a merge's summary line is
    skipped), only the given seeds if any; exits with a message on a repeated run."""
    runs, seen = [], {}
    for path in paths:
        with open(path) as fh:
            for n, line in enumerate(fh, 1):
                if not line.startswith("{"):
                    continue
                r = json.loads(line)
                if "condition" not in r:
                    continue
                if seeds is not None and r["seed"] not in seeds:
                    continue
                key = (r["condition"], r["seed"], r["budget"], r.get("run", 1))
                if key in seen:
                    raise SystemExit(f"curriculum: {path}:{n} repeats {key_text(key)} of {seen[key]}; "
                                     "give a rerun its own run number (--run)")
                seen[key] = f"{path}:{n}"
                runs.append(r)
    return runs


def key_text(key):
    cond, seed, budget, run = key
    return f"condition {cond}, seed {seed}, budget {budget}, run {run}"


def source(run):
    """The name a run is reported under: its condition, or condition_runN for a rerun."""
    n = run.get("run", 1)
    return run["condition"] if n == 1 else f"{run['condition']}_run{n}"


def t_interval(d, level=0.95):
    """Mean of d and its two-sided Student t interval (n - 1 degrees of freedom)."""
    n = len(d)
    mean = sum(d) / n
    half = stats.t.ppf(0.5 + level / 2, n - 1) * statistics.stdev(d) / n ** 0.5
    return mean, mean - half, mean + half


def sign_flip_p(d):
    """Exact two-sided sign-flip permutation p of a zero mean: the share of the 2^n sign patterns
    of d whose sum is at least as far from zero as d's own. The patterns are walked in Gray-code
    order, so each differs from the last in one sign."""
    target, total, signs, extreme = abs(sum(d)) - 1e-9, sum(d), [1] * len(d), 1
    for k in range(1, 2 ** len(d)):
        i = (k & -k).bit_length() - 1
        total -= 2 * signs[i] * d[i]
        signs[i] = -signs[i]
        extreme += abs(total) >= target
    return extreme / 2 ** len(d)


def paired(pairs, digits):
    """pairs: [(seed, budget, mine - oracle)] -> counts below / tied / above zero, the mean, its
    95% interval and (n <= 20) the sign-flip p; the seeds pair out each seed's own difficulty."""
    def rnd(x):
        return round(x, digits) if digits else round(x)

    d = [rnd(x) for _, _, x in pairs]
    out = {"pairs": len(d), "below_tied_above": [sum(x < 0 for x in d), sum(x == 0 for x in d), sum(x > 0 for x in d)],
           "per_seed": [[seed, budget, x] for (seed, budget, _), x in zip(pairs, d)]}
    if len(d) >= 2:
        mean, lo, hi = t_interval(d)
        out.update(mean=rnd(mean), ci95=[rnd(lo), rnd(hi)])
        if len(d) <= MAX_SIGN_FLIP_PAIRS:
            out["sign_flip_p"] = round(sign_flip_p(d), 3)
    return out


def early_mean_eval(run, early):
    """Mean eval success over the checkpoints to `early` env steps: the area under the curve while
    the solver learns, which, unlike the first step at 0.95, does not hinge on one checkpoint."""
    vals = [v for f, v in run["curve"] if f <= early]
    return round(sum(vals) / len(vals), 4) if vals else None


def against_oracle(runs, early):
    """Every source but the oracle's first runs, paired with them by seed and budget: how many
    reach eval 0.95 no later, the lag of the first eval >= 0.95 and the difference of the mean eval
    to `early` steps. A run that never reached 0.95 counts as later than a reaching oracle run and
    leaves the lag out; a pair whose oracle run never reached is left out of both."""
    oracle = {(r["seed"], r["budget"]): r for r in runs if source(r) == ORACLE}
    out = {}
    for name in sorted({source(r) for r in runs} - {ORACLE}):
        mine = sorted((r for r in runs if source(r) == name and (r["seed"], r["budget"]) in oracle),
                      key=lambda r: (r["seed"], r["budget"]))
        if not mine:
            continue
        lag, early_diff, no_later = [], [], []
        for r in mine:
            o = oracle[(r["seed"], r["budget"])]
            a, b = r["frames_to_0.95"], o["frames_to_0.95"]
            if b is not None:
                no_later.append(a is not None and a <= b)
                if a is not None:
                    lag.append((r["seed"], r["budget"], a - b))
            ea, eb = early_mean_eval(r, early), early_mean_eval(o, early)
            if ea is not None and eb is not None:
                early_diff.append((r["seed"], r["budget"], ea - eb))
        out[name] = {"seeds": sorted({r["seed"] for r in mine}), "budgets": sorted({r["budget"] for r in mine}),
                     "no_later_than_oracle": f"{sum(no_later)}/{len(no_later)}",
                     "lag_behind_oracle": paired(lag, 0),
                     f"mean_eval_to_{early}_minus_oracle": paired(early_diff, 4)}
    return out


def covers(snapshot, share=0.9):
    """The snapshot's setter keeps mass (> 0.2% a cell) on >= share of the room's cells at f = 0.5
    and 0.75."""
    return all(snapshot["covered_cells"][f] >= share * snapshot["room_cells"] for f in ("f050", "f075"))


def calibrated(run, tolerance=0.15):
    """Solver success on the setter's goals per f bucket rises with f and each bucket is within
    `tolerance` of its centre (a bucket without episodes is not calibrated)."""
    rates = [run["calibration"][k]["success"] for k in sorted(run["calibration"])]
    centres = [0.125 + 0.25 * i for i in range(len(rates))]
    return (len(rates) == 4 and all(a < b for a, b in zip(rates, rates[1:]))
            and all(abs(r - c) <= tolerance for r, c in zip(rates, centres)))


def span(values):
    values = [v for v in values if v is not None]
    return [min(values), max(values)] if values else None


def by_budget(runs, early):
    """Per condition and budget (every run number): how many runs reach eval 0.95 and when, the
    mean eval to `early`, and for setter runs (those with density snapshots) what the curriculum
    does after mastery, from the first eval >= 0.95 on: whether eval stays >= 0.95, whether every
    snapshot covers 90% of the room, the covered cells at f = 0.5 (fewest after reaching, and at
    the last snapshot; the range over runs) and the calibration."""
    out = {}
    for cond in sorted({r["condition"] for r in runs}):
        for budget in sorted({r["budget"] for r in runs if r["condition"] == cond}):
            rs = [r for r in runs if r["condition"] == cond and r["budget"] == budget]
            got = [r["frames_to_0.95"] for r in rs if r["frames_to_0.95"] is not None]
            ev = [e for e in (early_mean_eval(r, early) for r in rs) if e is not None]
            s = {"runs": len(rs), "seeds": sorted({r["seed"] for r in rs}), "reached_0.95": f"{len(got)}/{len(rs)}",
                 "mean_frames_to_0.95": round(sum(got) / len(got)) if got else None,
                 f"mean_eval_to_{early}": round(sum(ev) / len(ev), 4) if ev else None}
            if all("room" in r for r in rs):
                def after(r):
                    t = r["frames_to_0.95"]
                    return [x for x in r["room"] if t is not None and x["frames"] is not None and x["frames"] >= t]
                s["after_mastery"] = {
                    "stays_0.95": f"{sum((r['min_success_after_0.95'] or 0) >= 0.95 for r in rs)}/{len(rs)}",
                    "covers_0.9_of_room": f"{sum(bool(after(r)) and all(map(covers, after(r))) for r in rs)}/{len(rs)}",
                    "fewest_covered_cells_f050": span(min((x["covered_cells"]["f050"] for x in after(r)), default=None)
                                                      for r in rs),
                    "last_covered_cells_f050": span(r["room"][-1]["covered_cells"]["f050"] for r in rs if r["room"]),
                    "room_cells": span(x["room_cells"] for r in rs for x in r["room"]),
                    "calibrated_within_0.15": f"{sum(map(calibrated, rs))}/{len(rs)}",
                    "success_f000_025": span(r["calibration"].get("f000_025", {}).get("success") for r in rs)}
            out[f"{cond}@{budget}"] = s
    return out
