#!/usr/bin/python3
"""deploy/reproduce.sh, two cases:

  figures  (unit, no network): every study's report step on a fixture of finished runs (synthetic
           eval curves, one per condition and seed, written where the study's plan puts them):
           each group's figure is a PNG of the expected size with one line per condition that
           ran (each condition's colour on many pixels, the next colour on none), its page holds
           the table, the paired comparisons and a verdict, and a condition whose goal source or
           config is missing is named as not run.
  smoke    (integration): `reproduce.sh losses --seeds 2` at a smoke size (a few thousand env
           steps, two conditions, a small setter), real processes over DDS: it finishes, writes
           the table, the paired comparisons (with the oracle's noise floor) and the figure, marks
           the page as not a result, and a second invocation reuses every run instead of redoing it.

  reproduce_test.py BIN_DIR figures|smoke
"""
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import zlib

BIN, CASE = os.path.abspath(sys.argv[1]), sys.argv[2]
REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
STUDY = [sys.executable, os.path.join(REPO, "deploy", "lib", "study.py")]
# plot_metrics' line colours (kColours, BGR there), in the order it gives them to the lines.
COLOURS = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189),
           (140, 86, 75), (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207)]
# Own domain: the solver tests use 61..64, the DDS ones 101..110, setter 121..123, launch 141..146,
# multihost 163, the studies themselves 201..206.
DOMAIN = 211
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def read_png(path):
    """(width, height, rows of (r, g, b) bytes) of an 8-bit RGB PNG (what OpenCV writes)."""
    with open(path, "rb") as fh:
        data = fh.read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    pos, idat, width = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            assert (depth, colour) == (8, 2), f"{path}: not 8-bit RGB"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, stride, rows, prev = zlib.decompress(idat), width * 3, [], bytearray(width * 3)
    for y in range(height):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - 3] if i >= 3 else 0
            b, c = prev[i], prev[i - 3] if i >= 3 else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return width, height, rows


def colour_counts(rows):
    counts = {}
    for row in rows:
        for i in range(0, len(row), 3):
            px = (row[i], row[i + 1], row[i + 2])
            counts[px] = counts.get(px, 0) + 1
    return counts


def check_figure(png, lines, what):
    check(os.path.exists(png) and os.path.getsize(png) > 0, f"{what}: {os.path.basename(png)} written")
    if not os.path.exists(png):
        return
    w, h, rows = read_png(png)
    check((w, h) == (900, 320), f"{what}: figure is 900x320 (got {w}x{h})")
    counts = colour_counts(rows)
    got = [counts.get(c, 0) for c in COLOURS]
    # A line across the plot is hundreds of pixels of its colour; a legend swatch alone ~40.
    check(all(n >= 150 for n in got[:lines]), f"{what}: one line per condition, {lines} lines "
                                                f"(pixels of each colour: {got[:lines + 1]})")
    check(got[lines] == 0, f"{what}: no line beyond the {lines} conditions")


def plan(study, runs, extra=()):
    r = subprocess.run(STUDY + [study, "--bin", BIN, "--runs", runs, "--seeds", "2", "--dry-run", "--json",
                                "--domain", str(DOMAIN)] + list(extra), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return [json.loads(l) for l in r.stdout.splitlines()]


def fixture_run(rec, k):
    """A finished run: eval.metrics.jsonl and result.json, a curve rising at a rate set by its
    line's place k and offset by the seed."""
    os.makedirs(rec["dir"], exist_ok=True)
    every, budget = rec["every"], rec["budget"]
    curve = []
    for i in range(1, budget // every + 1):
        f = i * every
        curve.append([f, round(min(1.0, 0.05 + (0.9 - 0.08 * k) * f / budget + 0.02 * rec["seed"]), 4)])
    with open(os.path.join(rec["dir"], "eval.metrics.jsonl"), "w") as fh:
        for f, s in curve:
            fh.write(json.dumps({"frames": f, "updates": f // 320, "success": s}) + "\n")
    lq = [s for f, s in curve if f > 0.75 * budget]
    res = {"bench": "study", "condition": rec["condition"], "group": rec["group"], "seed": rec["seed"],
           "run": rec["run"], "budget": budget, "every": every, "curve": curve, "last_quarter": sum(lq) / len(lq),
           "final": curve[-1][1], "frames_to_0.95": next((f for f, s in curve if s >= 0.95), None),
           "min_success_after_0.95": None, "train_s": 60.0, "fingerprint": rec["fingerprint"],
           "machine": {"host": "fixture", "cpu": "fixture CPU", "cores": 2}, "max_load": 1.0}
    if res["frames_to_0.95"] is not None:
        res["min_success_after_0.95"] = min(s for f, s in curve if f >= res["frames_to_0.95"])
    with open(os.path.join(rec["dir"], "result.json"), "w") as fh:
        json.dump(res, fh)


def logic():
    """The driver's own rules, on small inputs: extends, the page's generated section, the
    last-quarter mean and the paired verdict."""
    sys.path.insert(0, os.path.join(REPO, "deploy", "lib"))
    import study as st
    tmp = tempfile.mkdtemp(prefix="ssc_reproduce_logic_")
    try:
        def put(name, text):
            with open(os.path.join(tmp, name), "w") as fh:
                fh.write(text)
            return os.path.join(tmp, name)
        put("base.yaml", "study: {frames: 100}\nlearner: {batch_size: 16, learning_rate: 0.1}\nsolver: {channels: [8, 16]}\n")
        child = put("child.yaml", "extends: base.yaml\nlearner: {learning_rate: 0.2}\nsolver: {channels: [4]}\n")
        cfg, files = st.compose(child)
        check(cfg == {"study": {"frames": 100}, "learner": {"batch_size": 16, "learning_rate": 0.2},
                      "solver": {"channels": [4]}} and len(files) == 2,
              "extends: the child's keys replace the base's, maps merge key by key, lists are replaced")
        put("loop.yaml", "extends: loop2.yaml\n")
        put("loop2.yaml", "extends: loop.yaml\n")
        for bad, err in (("loop.yaml", ValueError), ("missing_base.yaml", FileNotFoundError)):
            if bad == "missing_base.yaml":
                put(bad, "extends: nowhere.yaml\n")
            try:
                st.compose(os.path.join(tmp, bad))
                check(False, f"extends: {bad} is refused")
            except err as e:
                check(True, f"extends: {bad} is refused ({e})")
        check(st.last_quarter([[10, 0.0], [20, 0.2], [30, 0.4], [40, 0.6]], 40) == 0.6
              and st.last_quarter([[25, 0.1], [50, 0.2], [75, 0.3], [80, 0.5], [100, 0.7]], 100) == 0.6,
              "the last quarter: the checkpoints past 3/4 of the budget")

        def results(diffs):
            return {"a": [{"seed": i, "budget": 1, "last_quarter": 0.5 + d} for i, d in enumerate(diffs)],
                    "b": [{"seed": i, "budget": 1, "last_quarter": 0.5} for i in range(len(diffs))]}
        check(st.compare(results([0.10, 0.12, 0.11]), "a", "b")["verdict"] == "beats", "a clear paired lead: beats")
        check(st.compare(results([-0.10, -0.12, -0.11]), "a", "b")["verdict"] == "loses", "a clear paired lag: loses")
        check(st.compare(results([0.10, -0.10, 0.05]), "a", "b")["verdict"] == "not distinguished",
              "an interval across zero: not distinguished")
        check(st.compare(results([0.3]), "a", "b")["verdict"] == "not distinguished", "one seed: no interval, no claim")

        # Other programs' CPU: two meters over the same busy child (0.4 s of CPU, however long that
        # takes on a loaded machine), one given it as the run's own and one not; read while the
        # child still lives, the second sees the child's CPU more.
        mine, blind = st.CpuMeter(), st.CpuMeter()
        burner = subprocess.Popen([sys.executable, "-c", "import sys, time\nwhile time.process_time() < 0.4: pass\n"
                                   "print('burnt', flush=True)\ntime.sleep(60)"], stdout=subprocess.PIPE, text=True)
        burner.stdout.readline()
        a, b = mine.others_cores([burner]), blind.others_cores([])
        own_s = mine._live_s(burner)
        burner.kill()
        burner.wait()
        check(a is not None and b is not None and own_s >= 0.3 and b > a,
              f"the CPU meter counts a run's own processes apart from the others' ({own_s} s own; {a} < {b} cores)")

        class Args:
            page_dir = tmp
        page = put("RESULTS.md", "# kept\nhand-written\n\n" + st.BEGIN + "\nold\n" + st.END + "\ntail kept\n")
        st.write_page({}, "new block\n", Args)
        st.write_page({}, "newer block\n", Args)
        text = open(page).read()
        check(text == "# kept\nhand-written\n\n" + st.BEGIN + "\nnewer block\n" + st.END + "\ntail kept\n",
              "the page: only its generated section is rewritten")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def sharing():
    """A run another study finished with the same content is reused, not trained again: the
    goal_gan study's alchemy oracle and setter runs stand in for the stability study's oracle and
    paper-losses runs (the same composed config but for the names), second runs only for second
    runs; the remedy, which no other study has, is still to run."""
    tmp = tempfile.mkdtemp(prefix="ssc_reproduce_sharing_")
    try:
        donor_runs, runs = os.path.join(tmp, "study-goal_gan"), os.path.join(tmp, "study-stability")
        common = ["--bin", BIN, "--seeds", "2", "--groups", "alchemy", "--domain", str(DOMAIN)]
        donors = plan("goal_gan", donor_runs, ["--groups", "alchemy"])
        for k, rec in enumerate(donors):
            fixture_run(rec, k)
            with open(os.path.join(rec["dir"], "result.json")) as fh:
                res = json.load(fh)
            res["content_fingerprint"] = rec["content_fingerprint"]
            with open(os.path.join(rec["dir"], "result.json"), "w") as fh:
                json.dump(res, fh)
        mine = plan("stability", runs, ["--groups", "alchemy"])
        states = {r["name"]: r["state"] for r in mine}
        check(states["alchemy-oracle-seed1-run2"] == f"to reuse from {os.path.relpath(donor_runs, REPO)}/alchemy-oracle-seed1-run2"
              and states["alchemy-paper-seed2"].endswith("/alchemy-setter-seed2")
              and states["alchemy-remedy-seed1"] == "to run",
              f"the plan reuses the other study's alike runs, second runs from second runs ({states})")
        r = subprocess.run(STUDY + ["stability", "--runs", runs, "--conditions", "oracle,paper", "--page-dir", tmp]
                           + common, capture_output=True, text=True, timeout=120)
        check(r.returncode == 0 and "starting" not in r.stderr and r.stderr.count(": reused ") == 6,
              f"a study whose runs another study finished trains none of them ({r.stderr.strip()[-400:]})")
        for name, donor in (("alchemy-oracle-seed2-run2", "alchemy-oracle-seed2-run2"),
                            ("alchemy-paper-seed1", "alchemy-setter-seed1")):
            got = json.load(open(os.path.join(runs, name, "result.json")))
            want = json.load(open(os.path.join(donor_runs, donor, "result.json")))
            check(got["curve"] == want["curve"] and got["condition"] == name.split("-")[1]
                  and got["reused_from"].endswith(donor)
                  and open(os.path.join(runs, name, "eval.metrics.jsonl")).read()
                  == open(os.path.join(donor_runs, donor, "eval.metrics.jsonl")).read(),
                  f"{name}: the curve, eval metrics and source of {donor}, under its own condition")
        text = open(os.path.join(tmp, "RESULTS.md")).read()
        check("6 of these runs are shared with other studies" in text, "the page says which runs are shared")
        again = subprocess.run(STUDY + ["stability", "--runs", runs, "--conditions", "oracle,paper", "--page-dir", tmp,
                                        "--no-reuse", "--dry-run"] + common, capture_output=True, text=True)
        check("6 runs (6 done, 0 to run)" in again.stderr, f"reused runs count as done ({again.stderr.strip()[-200:]})")
        # A run stopped part-way in this study is continued, not replaced by another study's.
        partial_runs = os.path.join(tmp, "study-partial")
        rec = next(r for r in plan("stability", partial_runs, ["--groups", "alchemy"]) if r["name"] == "alchemy-oracle-seed1")
        os.makedirs(rec["dir"])
        with open(os.path.join(rec["dir"], "study_run.json"), "w") as fh:
            json.dump({"fingerprint": rec["fingerprint"]}, fh)
        states = {r["name"]: r["state"] for r in plan("stability", partial_runs, ["--groups", "alchemy"])}
        check(states["alchemy-oracle-seed1"] == "to run" and states["alchemy-oracle-seed2"].startswith("to reuse"),
              f"a run stopped part-way is continued, not reused ({states['alchemy-oracle-seed1']})")
        fresh = plan("stability", os.path.join(tmp, "elsewhere", "study-stability"), ["--groups", "alchemy"])
        check(all(r["state"] == "to run" for r in fresh), "no donor outside the sibling study folders")
        nore = subprocess.run(STUDY + ["stability", "--runs", os.path.join(tmp, "study-x"), "--no-reuse", "--dry-run",
                                       "--json"] + common, capture_output=True, text=True)
        check(nore.returncode == 0 and all(json.loads(l)["state"] == "to run" for l in nore.stdout.splitlines()),
              "--no-reuse: every run is to run")
    finally:
        if not os.environ.get("SSC_TEST_KEEP"):
            shutil.rmtree(tmp, ignore_errors=True)


def figures():
    logic()
    sharing()
    tmp = tempfile.mkdtemp(prefix="ssc_reproduce_figures_")
    try:
        studies = sorted(d for d in os.listdir(os.path.join(REPO, "deploy", "experiments"))
                         if os.path.exists(os.path.join(REPO, "deploy", "experiments", d, "study.yaml")))
        check(set(studies) >= {"losses", "conditioning", "desirability", "goal_gan", "location", "stability"},
              f"every study has a study.yaml ({', '.join(studies)})")
        for study in studies:
            runs, page = os.path.join(tmp, study, "runs"), os.path.join(tmp, study, "page")
            recs = plan(study, runs)
            # Every condition's composed config loads; only a goal source or config that another
            # branch adds (the Goal GAN) may be missing.
            bad = {r["problem"] for r in recs if "problem" in r
                   and "is not a registered goal source" not in r["problem"] and "goal_gan.yaml does not exist" not in r["problem"]}
            check(not bad, f"{study}: every condition's config composes and loads ({'; '.join(sorted(bad))})")
            groups = {}
            for rec in recs:
                groups.setdefault(rec["group"], []).append(rec)
            for g, rs in groups.items():
                # Each line its own slope (the oracle's rerun too), so no line hides another.
                order = list(dict.fromkeys((r["condition"], r["run"]) for r in rs if "problem" not in r))
                for rec in rs:
                    if "problem" not in rec:
                        fixture_run(rec, order.index((rec["condition"], rec["run"])))
            r = subprocess.run(STUDY + [study, "--bin", BIN, "--runs", runs, "--seeds", "2", "--report-only",
                                        "--page-dir", page, "--domain", str(DOMAIN)], capture_output=True, text=True)
            check(r.returncode == 0, f"{study}: report from the fixture ({r.stderr.strip()[-300:]})")
            text = open(os.path.join(page, "RESULTS.md")).read() if os.path.exists(os.path.join(page, "RESULTS.md")) else ""
            for g, rs in groups.items():
                sources = list(dict.fromkeys((r["condition"], r["run"]) for r in rs if "problem" not in r))
                check_figure(os.path.join(page, f"{g}.png"), len(sources), f"{study}/{g}")
                for cond in {r["condition"] for r in rs if "problem" in r}:
                    check(f"{g} / {cond}:" in text, f"{study}/{g}: the page names condition {cond} as not run")
            check("| condition | seeds | final eval success (mean +- std)" in text, f"{study}: the page has the table")
            check("minus" in text and "[" in text and "noise floor" in text,
                  f"{study}: the page has the paired comparisons with the noise floor")
            check("**Verdict.**" in text, f"{study}: the page has a verdict")
            check("Not a result" in text, f"{study}: a 2-seed page says it is not a result")
        # Tuning seeds: --first-seed K runs seeds K..K+N-1 in their own folder, never 1..N.
        tuning = plan("stability", os.path.join(tmp, "tuning"), ["--first-seed", "6"])
        check({r["seed"] for r in tuning} == {6, 7} and all("seed6" in r["dir"] or "seed7" in r["dir"] for r in tuning),
              f"--first-seed 6 --seeds 2 plans seeds 6 and 7 ({sorted({r['seed'] for r in tuning})})")
    finally:
        if not os.environ.get("SSC_TEST_KEEP"):
            shutil.rmtree(tmp, ignore_errors=True)


def smoke():
    tmp = tempfile.mkdtemp(prefix="ssc_reproduce_smoke_")
    runs, page = os.path.join(tmp, "runs"), os.path.join(tmp, "page")
    # A smoke size: ~5k env steps a run, the setter small, heartbeats fast so a learner's start-up
    # listen is short; the study's own alchemy settings otherwise.
    cmd = [os.path.join(REPO, "deploy", "reproduce.sh"), "losses", "--seeds", "2", "--budget-minutes", "0.05",
           "--groups", "alchemy", "--conditions", "vfc,oracle", "--eval-episodes", "50", "--bin", BIN, "--runs", runs, "--page-dir", page,
           "--domain", str(DOMAIN), "--progress-s", "5",
           "--set", "setter.hidden=16", "--set", "setter.conditioning=resize4", "--set", "setter.batch_size=16",
           "--set", "status.heartbeat_s=0.2", "--set", "metrics.report_interval_s=1"]
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
        check(r.returncode == 0, f"reproduce.sh losses finishes ({r.stderr.strip()[-600:]})")
        check("[1/6] alchemy-vfc-seed1" in r.stderr and "ETA" in r.stderr, "it shows which run, how far, the ETA")
        text = open(os.path.join(page, "RESULTS.md")).read() if os.path.exists(os.path.join(page, "RESULTS.md")) else ""
        check("| V+F+C | 2 |" in text and "| oracle | 2 |" in text and "| oracle (2nd run) | 2 |" in text,
              "the table has every condition on 2 seeds, the oracle twice")
        check("| V+F+C minus oracle | 2 |" in text, "the paired comparison V+F+C minus oracle on 2 pairs")
        check("| noise floor: oracle (2nd run) minus oracle | 2 |" in text, "the noise floor beside it")
        check("Not a result" in text, "the smoke page says it is not a result")
        check("deploy/reproduce.sh losses --seeds 2 --budget-minutes 0.05" in text, "the page gives the command")
        check_figure(os.path.join(page, "alchemy.png"), 3, "losses/alchemy")
        for name in ("alchemy-vfc-seed1", "alchemy-oracle-seed2-run2"):
            res = json.load(open(os.path.join(runs, name, "result.json")))
            check(len(res["curve"]) == 12 and res["curve"][-1][0] == res["budget"],
                  f"{name}: 12 checkpoints evaluated, the last at the budget")
        again = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
        check(again.returncode == 0 and "6 runs (6 done, 0 to run)" in again.stderr and "starting" not in again.stderr,
              f"a second invocation reuses the 6 finished runs ({again.stderr.strip()[-300:]})")
    finally:
        if not os.environ.get("SSC_TEST_KEEP"):
            shutil.rmtree(tmp, ignore_errors=True)


{"figures": figures, "smoke": smoke}[CASE]()
if failures:
    sys.exit(f"{len(failures)} checks failed")
print("all checks passed")
