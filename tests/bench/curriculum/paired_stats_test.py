#!/usr/bin/python3
"""The curriculum bench's statistics (paired_stats.py): the 95% t interval against a textbook
case worked without scipy, the exact sign-flip p against counted patterns, and the pairing of
each run with the oracle's run of its seed and budget (a rerun of the oracle is a source of its
own; a run without an oracle run of its budget is not paired).

  /usr/bin/python3 paired_stats_test.py
"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import paired_stats as ps  # noqa: E402

failures = []


def expect(what, got, want, tol=0.0):
    ok = abs(got - want) <= tol if isinstance(want, float) else got == want
    if not ok:
        failures.append(f"{what}: got {got!r}, expected {want!r}")


# Student (1908) / Cushny and Peebles: extra hours of sleep, drug 2 minus drug 1, ten patients.
# Mean 1.58, s = 1.2300, t(9) two-sided 0.975 quantile 2.262157 (printed tables), so the 95%
# interval is 1.58 -+ 2.262157 * 1.2300 / sqrt(10) = [0.70011, 2.45989] (R's t.test(paired=TRUE)
# prints 0.7001142 2.4598858).
sleep = [1.2, 2.4, 1.3, 1.3, 0.0, 1.0, 1.8, 0.8, 4.6, 1.4]
mean, lo, hi = ps.t_interval(sleep)
expect("sleep mean", mean, 1.58, 1e-12)
expect("sleep interval low", lo, 0.7001142, 1e-6)
expect("sleep interval high", hi, 2.4598858, 1e-6)
# More pairs than any short t table: at 34 pairs the quantile is t(33) = 2.0345, not the
# normal 1.96 (an interval 4% too narrow).
d = [(-1) ** i * (i % 5) for i in range(34)]
mean, lo, hi = ps.t_interval(d)
sd = (sum((x - mean) ** 2 for x in d) / 33) ** 0.5
expect("34 pairs: half-width / (s / sqrt(n))", (hi - mean) / (sd / 34 ** 0.5), 2.034515, 1e-5)

# Sign flips: of the 8 patterns of (1, 2, 3) only +++ and --- reach |sum| >= 6.
expect("sign flip p of (1, 2, 3)", ps.sign_flip_p([1, 2, 3]), 0.25)
# (1, -1) sums to 0: every pattern is at least as far from zero.
expect("sign flip p of (1, -1)", ps.sign_flip_p([1, -1]), 1.0)
# (3, 1, 1): the patterns sum to 5, 3, 3, 1 and their negations; only +++ and --- reach 5.
expect("sign flip p of (3, 1, 1)", ps.sign_flip_p([3, 1, 1]), 0.25)


def run(cond, seed, budget, reach, run_no=1, evals=0.5):
    return {"bench": "curriculum", "condition": cond, "seed": seed, "budget": budget, "run": run_no,
            "curve": [[f, 0.97 if reach is not None and f >= reach else evals] for f in range(200000, 1200001, 200000)],
            "frames_to_0.95": reach, "min_success_after_0.95": 0.97 if reach else None}


A, B = 1200000, 3000000
runs = [run("oracle", 1, A, 400000), run("oracle", 2, A, 600000), run("oracle", 1, B, 800000),
        run("oracle", 3, A, None),
        run("oracle", 1, A, 600000, run_no=2), run("oracle", 2, A, 400000, run_no=2),
        run("remedy", 1, A, 200000), run("remedy", 1, B, 800000), run("remedy", 2, A, 800000),
        run("remedy", 3, A, 200000),   # its oracle run never reached: neither counted nor lagged
        run("remedy", 4, B, 200000),   # no oracle run of seed 4: not paired
        run("remedy", 2, B, 400000),   # the oracle's seed 2 is of another budget: not paired
        run("paper", 2, A, None)]      # never reached, the oracle did: later, no lag
with tempfile.TemporaryDirectory() as tmp:
    path = os.path.join(tmp, "runs.jsonl")
    with open(path, "w") as fh:
        for r in runs:
            fh.write(json.dumps(r) + "\n")
        fh.write(json.dumps({"bench": "curriculum", "summary_of": ["x"]}) + "\n")  # a summary line: skipped
    read = ps.read_runs([path])
    expect("run lines read", len(read), len(runs))
    expect("--seeds 2 keeps", len(ps.read_runs([path], seeds=[2])), 5)
    dup = os.path.join(tmp, "dup.jsonl")
    with open(dup, "w") as fh:
        fh.write(json.dumps(runs[0]) + "\n" + json.dumps(runs[0]) + "\n")
    try:
        ps.read_runs([dup])
        failures.append("a repeated (condition, seed, budget, run) was accepted")
    except SystemExit as e:
        expect("repeat message names the run", "seed 1, budget 1200000, run 1" in str(e), True)

    # The bench's --merge over the same file (and --seeds): the summary line it prints.
    merged = subprocess.run([sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                             "run_curriculum_bench.py"), "--merge", path, "--seeds", "1-2"],
                            capture_output=True, text=True)
    if merged.returncode != 0:
        failures.append(f"--merge exited {merged.returncode}: {merged.stderr.strip()}")
    else:
        summary = json.loads(merged.stdout.splitlines()[-1])
        expect("--merge --seeds 1-2 reads", summary["runs"], 10)
        expect("--merge: remedy on seeds 1-2", summary["against_oracle"]["remedy"]["no_later_than_oracle"], "2/3")

got = ps.against_oracle(read, 1000000)
expect("sources", sorted(got), ["oracle_run2", "paper", "remedy"])
rem = got["remedy"]
expect("remedy pairs: seed 1 at both budgets, seeds 2 and 3", rem["no_later_than_oracle"], "2/3")
expect("remedy lag per seed and budget", rem["lag_behind_oracle"]["per_seed"],
       [[1, A, -200000], [1, B, 0], [2, A, 200000]])
expect("remedy lag mean", rem["lag_behind_oracle"]["mean"], 0)
expect("remedy eval pairs (seed 3's oracle has a curve)", rem["mean_eval_to_1000000_minus_oracle"]["pairs"], 4)
rerun = got["oracle_run2"]
expect("oracle against itself", rerun["lag_behind_oracle"]["per_seed"], [[1, A, 200000], [2, A, -200000]])
expect("oracle against itself, no later", rerun["no_later_than_oracle"], "1/2")
expect("paper never reached", (got["paper"]["no_later_than_oracle"], got["paper"]["lag_behind_oracle"]["pairs"]),
       ("0/1", 0))
by = ps.by_budget(read, 1000000)
expect("oracle at 1.2M counts every run number", by[f"oracle@{A}"]["runs"], 5)
expect("oracle at 1.2M reached", by[f"oracle@{A}"]["reached_0.95"], "4/5")

if failures:
    sys.exit("FAIL: " + "; ".join(failures))
print("curriculum paired stats: t interval, sign flips and pairing by seed and budget as expected")
