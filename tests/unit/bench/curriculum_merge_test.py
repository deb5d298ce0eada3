#!/usr/bin/env python3
"""The curriculum bench's --merge judges its targets seed by seed: a run is counted as meeting
every target only when it reaches 0.95 no later than the oracle's run of its seed, stays, covers
the room in every snapshot after reaching and is calibrated; the two-seed targets line is the
conjunction over the merged seeds. A condition merged under another name (COND=AS) is paired with
the oracle like any other source and leaves the oracle's own runs alone. A pair of runs of
different --frames budgets (different learning-rate schedules) is flagged by seed.

  curriculum_merge_test.py SOURCE_DIR
"""
import json
import os
import subprocess
import sys
import tempfile

root = sys.argv[1]
script = os.path.join(root, "tests/bench/curriculum/run_curriculum_bench.py")
CALIBRATED = {"f000_025": {"episodes": 100, "success": 0.15}, "f025_050": {"episodes": 100, "success": 0.4},
              "f050_075": {"episodes": 100, "success": 0.65}, "f075_100": {"episodes": 100, "success": 0.9}}


def curve(reach):
    return [[f, 0.97 if f >= reach else 0.5] for f in range(200000, 1200001, 200000)]


def remedy(seed, reach, cells):
    room = [{"frames": f, "step": f // 500, "valid_fraction": {}, "room_cells": 75,
             "covered_cells": {"f025": 70, "f050": c, "f075": 70}} for f, c in zip((300000, 700000, 900000), cells)]
    return {"seed": seed, "curve": curve(reach), "frames_to_0.95": reach, "min_success_after_0.95": 0.97,
            "room": room, "calibration": CALIBRATED}


def oracle(seed, reach):
    return {"seed": seed, "curve": curve(reach), "frames_to_0.95": reach, "min_success_after_0.95": 0.97}


def line(conditions, budget=1200000):
    return json.dumps({"bench": "curriculum", "frames_budget": budget, "remedy": ["k=v"], "conditions": conditions})


with tempfile.TemporaryDirectory() as tmp:
    files = {"oracle.json": {"oracle": [oracle(s, 400000) for s in (1, 2, 3)]},
             # seed 1 meets every target; seed 2 reaches after the oracle; seed 3 reaches first
             # but one snapshot after reaching covers 60 of the 75 cells (a thin snapshot before
             # reaching does not count).
             "remedy.json": {"setter_remedy": [remedy(1, 400000, (60, 70, 70)), remedy(2, 600000, (70, 70, 70)),
                                               remedy(3, 200000, (70, 60, 70))]},
             # a second run of the oracle, merged under its own name and paired with the first
             "rerun.json": {"oracle": [oracle(1, 600000), oracle(2, 400000), oracle(3, 200000)]}}
    paths = []
    for name, cond in files.items():
        paths.append(os.path.join(tmp, name))
        with open(paths[-1], "w") as fh:
            fh.write(line(cond) + "\n")
    out = subprocess.run([sys.executable, script, "--merge"] + paths[:2] + [paths[2] + ":oracle=oracle_rerun"],
                         capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"FAIL: --merge exited {out.returncode}: {out.stderr.strip()}")
    result = json.loads([l for l in out.stdout.splitlines() if l.startswith("{")][-1])
    # the oracle's seed 2 from a run of another budget (its learning rate annealed differently):
    # paired, and flagged by seed
    longer = os.path.join(tmp, "oracle3M.json")
    with open(longer, "w") as fh:
        fh.write(line({"oracle": [oracle(2, 400000)]}, budget=3000000) + "\n")
    mixed = subprocess.run([sys.executable, script, "--merge", paths[0], longer, paths[1]], capture_output=True, text=True)
    # an oracle's runs read as a setter's would lack the setter's fields: refused, naming it
    bad = subprocess.run([sys.executable, script, "--merge", paths[2] + ":oracle=setter_remedy"],
                         capture_output=True, text=True)

meeting, targets = result["remedy_seeds_meeting"], result["targets"]
expected_meeting = {"reaches_0.95_no_later_than_oracle": "2/3", "stays_0.95_to_end": "3/3",
                    "covers_0.9_of_room_after_0.95": "2/3", "calibration_ordered_and_within_0.15": "3/3",
                    "every_target": "1/3", "seeds_meeting_every_target": [1]}
expected_targets = {"setter_remedy_reaches_0.95_no_later_than_oracle": False, "remedy_stays_0.95_to_end": True,
                    "remedy_covers_0.9_of_room_at_f>=0.5_after_0.95": False, "remedy_calibration_ordered": True,
                    "remedy_calibration_within_0.15": True}
failures = [f"remedy_seeds_meeting[{k}] = {meeting.get(k)!r}, expected {v!r}"
            for k, v in expected_meeting.items() if meeting.get(k) != v]
failures += [f"targets[{k}] = {targets.get(k)!r}, expected {v!r}" for k, v in expected_targets.items()
             if targets.get(k) != v]
lag = result["reach_summary"]["setter_remedy"]["lag_behind_oracle"]["per_seed"]
if lag != {"1": 0, "2": 200000, "3": -200000}:
    failures.append(f"lag_behind_oracle per seed {lag}")
rerun = result["reach_summary"]["oracle_rerun"]
if rerun["no_later_than_oracle"] != "2/3" or rerun["lag_behind_oracle"]["per_seed"] != {"1": 200000, "2": 0, "3": -200000}:
    failures.append(f"oracle_rerun against the oracle: {rerun['no_later_than_oracle']}, {rerun['lag_behind_oracle']}")
if result["reach_summary"]["oracle"]["mean_frames_to_0.95"] != 400000:
    failures.append("the rerun replaced the oracle's own runs")
if "paired_with_another_budget" in result["reach_summary"]["setter_remedy"]:
    failures.append("pairs of one budget flagged as of another")
if mixed.returncode != 0:
    failures.append(f"merge of mixed budgets exited {mixed.returncode}: {mixed.stderr.strip()}")
else:
    flagged = json.loads(mixed.stdout.splitlines()[-1])["reach_summary"]["setter_remedy"].get("paired_with_another_budget")
    if flagged != [2] or "seeds 2" not in mixed.stderr:
        failures.append(f"mixed budgets flagged on {flagged}, stderr {mixed.stderr.strip()!r}")
if bad.returncode == 0 or "setter_remedy" not in bad.stderr:
    failures.append(f"merging an oracle as setter_remedy: exit {bad.returncode}, {bad.stderr.strip()!r}")
if failures:
    sys.exit("FAIL: " + "; ".join(failures))
print("curriculum merge: per-seed targets, their conjunction and a renamed rerun as expected")
