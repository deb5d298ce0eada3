#!/usr/bin/env python3
"""Integration tests of the setter system (paper appendix A.2): a real solver_learner, a real
setter_learner and real actors over DDS on localhost, each test in its own experiment
(partition), domain and run root.

  setter_system_test.py BIN_DIR CONFIG CASE      CASE: alchemy | goal_sources | setter_restart | malformed

alchemy and setter_restart take the alchemy test config (setter conditioned on resize4);
goal_sources takes trivial_smoke.yaml and sets a tiny setter itself; its last leg runs
location/oracle.yaml from the same directory with uniform goals. malformed (alchemy config) has a
standard DDS writer (dds_probe) send the setter learner malformed episode results.
"""
import glob
import json
import math
import os
import signal
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from harness import Harness  # noqa: E402

BIN, CONFIG, CASE = sys.argv[1], sys.argv[2], sys.argv[3]
# Own domains: the DDS integration tests use 101..110, the solver ones 61..64, benchmarks 70..
H = Harness(BIN, CONFIG, CASE, {"alchemy": 121, "goal_sources": 122, "setter_restart": 123, "malformed": 124}[CASE], "setter")
BASE_NAME = H.base_name
procs, fail, start, records, read_log, wait_until = H.procs, H.fail, H.start, H.records, H.read_log, H.wait_until
set_experiment = H.set_experiment
# SIGTERM to exit: a hang guard, not a performance bound (the solver test allows 5 s).
STOP_LIMIT_S = 10.0

def latest(process, key):
    return max((r.get(key, -1) for r in records(process)), default=-1)


def stop_all(sig=signal.SIGTERM, limit=STOP_LIMIT_S):
    """Signals every live process, waits for all and requires exit code 0."""
    return H.stop_all(sig, limit, require_zero=True)


def check_nothing_rejected(processes):
    for proc in processes:
        rs = records(proc)
        if not rs:
            fail(f"{proc} wrote no metrics records")
        for r in rs:
            bad = {k: v for k, v in r.get("rejected", {}).items() if v}
            if bad:
                fail(f"{proc} rejected DDS samples: {bad} (record at {r.get('elapsed_s')} s)")


def versions_received(process, what):
    """Versions from 'received <what> parameters version N' and '<what> parameters from learner run R, version N'."""
    out = []
    for line in read_log(process).splitlines():
        if f"received {what} parameters version" in line:
            out.append(int(line.split("version")[1].split()[0]))
        elif f"{what} parameters from learner run" in line:
            out.append(int(line.split("version")[1].split()[0]))
    return out


def finite(x):
    return isinstance(x, (int, float)) and math.isfinite(x)


def case_alchemy():
    # A fixed number of setter steps (a count) with 2 actors proposing setter goals conditioned
    # on the first observation (resize4): the judge learns, setter versions reach the actors,
    # every result arrives valid and eval episodes never reach the replay.
    updates = 300
    start("solver_learner", [])
    # Records 4x as often as the others, so the judge loss has a few records to compare
    # however fast the 300 steps go.
    start("setter_learner", [], [f"setter.max_updates={updates}", "metrics.report_interval_s=0.25"])
    start("actor", ["--id", "0"])
    start("actor", ["--id", "1"])
    setter = procs[1]
    wait_until(lambda: setter.poll() is not None, 400, f"{updates} setter updates")
    if setter.returncode != 0:
        fail(f"setter_learner exited with {setter.returncode}")
    # The actors keep acting on the last setter; let each write a record after the end.
    at_end = {a: len(records(a)) for a in ("actor_0", "actor_1")}
    wait_until(lambda: all(len(records(a)) >= n + 2 for a, n in at_end.items()), 60, "actor records after the setter's end")
    took = stop_all()

    srec = records("setter_learner")
    final = [r for r in srec if r.get("final")]
    if not final or final[-1]["updates"] != updates or final[-1]["version"] != updates:
        fail(f"setter final record {final[-1] if final else None}, expected updates = version = {updates}")
    if f"setter checkpoint at update {updates} (end" not in read_log("setter_learner"):
        fail(f"no end-of-run setter checkpoint at update {updates}")
    losses = [r["judge"]["loss"] for r in srec if finite(r.get("judge", {}).get("loss"))]
    if len(losses) < 4:
        fail(f"only {len(losses)} setter records with a judge loss")
    tail = losses[-3:]
    if sum(tail) / len(tail) >= losses[0]:
        fail(f"judge loss did not fall: first record {losses[0]:.4f}, mean of the last 3 {sum(tail) / len(tail):.4f} "
             f"(all: {[round(x, 3) for x in losses]})")
    last = srec[-1]
    if last.get("received", 0) <= 0:
        fail(f"setter learner received no episode results ({last.get('received')})")
    if any(r.get("invalid", 0) != 0 for r in srec):
        fail(f"setter learner dropped invalid results: {max(r.get('invalid', 0) for r in srec)}")
    if last.get("eval_skipped", 0) <= 0:
        fail("setter learner skipped no eval episodes although actor.eval_envs > 0")
    if last["eval_skipped"] >= last["received"]:
        fail(f"every received result was an eval episode ({last['eval_skipped']} of {last['received']})")
    calib = sum(b["episodes"] for r in srec for b in r.get("calibration", {}).values())
    if calib <= 0:
        fail("no setter-goal episode reached the calibration")
    check_nothing_rejected(["setter_learner", "solver_learner", "actor_0", "actor_1"])
    for a in ("actor_0", "actor_1"):
        got = versions_received(a, "setter")
        if not got:
            fail(f"{a} never logged receiving setter parameters")
        sv = [r["setter_version"] for r in records(a) if "setter_version" in r]
        if not sv or max(sv) <= 0:
            fail(f"{a} setter_version never passed 0: {sv}")
        if sv != sorted(sv):
            fail(f"{a} setter_version went backwards within one setter run: {sv}")
        if max(sv) > updates:
            fail(f"{a} setter_version {max(sv)} beyond the setter's last step {updates}")
        if not any(r.get("episode", {}).get("setter", {}).get("episodes", 0) > 0 for r in records(a)):
            fail(f"{a} reported no setter-goal episodes")
    setter_eps = [r["episode"]["setter"] for r in srec if r.get("episode", {}).get("setter", {}).get("episodes")]
    wins = sum(e["episodes"] * e["success"] for e in setter_eps)
    print(f"setter goals solved: {wins:.0f} of {sum(e['episodes'] for e in setter_eps)}")
    print(f"judge loss {losses[0]:.3f} -> {sum(tail) / len(tail):.3f} over {updates} setter steps; "
          f"received {last['received']} (eval skipped {last['eval_skipped']}); actors' setter versions up to "
          f"{[max(r['setter_version'] for r in records(a)) for a in ('actor_0', 'actor_1')]}; SIGTERM stop {took:.2f} s")


# A tiny setter for the 1-D corridor (goal_sources runs on trivial_smoke.yaml).
TINY_SETTER = ["setter.blocks=1", "setter.hidden=8", "setter.highway_layers=1", "setter.batch_size=8",
               "setter.replay_capacity=500", "judge.hidden=8", "judge.layers=1"]


def case_goal_sources():
    # Every goal source end to end: the solver learner reaches a few updates and reports
    # success for the source and for the eval episodes; nothing is rejected anywhere.
    updates = 30
    summary = []
    for source in ("uniform", "oracle", "desired", "setter"):
        set_experiment(f"{BASE_NAME}_{source}")
        procs.clear()
        extra = [f"actor.goal_source={source}", "actor.eval_envs=2", f"learner.max_updates={updates}"] + TINY_SETTER
        start("solver_learner", [], extra)
        if source == "setter":
            start("setter_learner", [], extra)
        start("actor", ["--id", "0"], extra)
        learner = procs[0]
        wait_until(lambda: learner.poll() is not None, 240, f"{updates} solver updates with goal source {source}")
        if learner.returncode != 0:
            fail(f"solver_learner exited with {learner.returncode} (goal source {source})")
        if source == "setter":
            wait_until(lambda: latest("setter_learner", "updates") > 0, 60, "a setter step")
        stop_all()
        lrec = records("solver_learner")
        if not any(f"success_{source}" in r for r in lrec):
            fail(f"solver learner reported no success_{source}")
        if not any("success_eval" in r for r in lrec):
            fail(f"solver learner reported no success_eval (goal source {source})")
        others = {k for r in lrec for k in r if k.startswith("success_")} - {f"success_{source}", "success_eval"}
        if others:
            fail(f"goal source {source}: the solver learner saw episodes of {sorted(others)}")
        final = [r for r in lrec if r.get("final")]
        if not final or final[-1]["updates"] != updates:
            fail(f"goal source {source}: final learner record {final[-1] if final else None}")
        arec = records("actor_0")
        sv = [r["setter_version"] for r in arec if "setter_version" in r]
        watched = ["solver_learner", "actor_0"]
        if source == "setter":
            watched.append("setter_learner")
            if not sv or min(sv) < 0:
                fail(f"setter goals without a setter version: {sv}")
            srec = records("setter_learner")
            if srec[-1].get("received", 0) <= 0 or any(r.get("invalid", 0) for r in srec):
                fail(f"setter learner: received {srec[-1].get('received')}, invalid {srec[-1].get('invalid')}")
            if not 0 <= srec[-1].get("non_setter_episodes", -1) <= srec[-1]["received"]:
                fail(f"setter learner: non_setter_episodes {srec[-1].get('non_setter_episodes')} of "
                     f"{srec[-1]['received']} received")
        elif any(v != -1 for v in sv):
            fail(f"goal source {source} reported a setter version: {sorted(set(sv))}")
        # The corridor's goal box lies inside its valid range: every source's goals are valid,
        # and no training frame is spent on an invalid goal.
        shares = [r["invalid_goal_frame_fraction"][source] for r in arec
                  if source in r.get("invalid_goal_frame_fraction", {})]
        if not shares or any(x != 0 for x in shares):
            fail(f"goal source {source}: frames on invalid goals {shares}, expected reports of 0")
        check_nothing_rejected(watched)
        n = sum(r.get("episode", {}).get(source, {}).get("episodes", 0) for r in lrec)
        summary.append(f"{source}: {n} episodes")
    # An actor whose config gives the setter another edge margin (the same parameter layout,
    # another density) drops the setter learner's snapshots, counted and named, and never
    # draws a goal from them; it still stops cleanly.
    set_experiment(f"{BASE_NAME}_mismatch")
    procs.clear()
    extra = ["actor.goal_source=setter", "actor.eval_envs=0"] + TINY_SETTER
    start("solver_learner", [], extra)
    start("setter_learner", [], extra)
    start("actor", ["--id", "0"], extra + ["setter.edge_margin=0.25"])
    wait_until(lambda: "model_mismatch" in read_log("actor_0"), 60, "the actor dropping the other margin's setter")
    stop_all()
    log = read_log("actor_0")
    want = "publishes setter.edge_margin=0.00999999978 where this process has setter.edge_margin=0.25"
    if want not in log:
        fail(f"actor's drop line does not name the key: expected '{want}' in its log")
    dropped = max((r.get("rejected", {}).get("model_mismatch", 0) for r in records("actor_0")), default=0)
    if dropped < 1:
        fail("actor's metrics count no model_mismatch drop")
    final = [r for r in records("actor_0") if r.get("final")]
    if not final or final[-1].get("valid_goal_fraction"):
        fail(f"actor stopped while waiting for a setter drew goals anyway: {final[-1] if final else 'no final record'}")
    if versions_received("actor_0", "setter"):
        fail(f"actor applied setter parameters of another edge margin: {versions_received('actor_0', 'setter')}")
    summary.append("other edge margin: dropped")
    # Uniform goals on the 2D room: 75 of the box's 256 cells are valid. An invalid goal runs to
    # the step limit, so most of the actor's frames, but not all, go to invalid goals.
    set_experiment(f"{BASE_NAME}_room")
    procs.clear()
    H.config = os.path.join(os.path.dirname(os.path.abspath(CONFIG)), "location", "oracle.yaml")
    start("solver_learner", [], ["actor.goal_source=uniform", "learner.max_updates=30"])
    start("actor", ["--id", "0"], ["actor.goal_source=uniform", "metrics.report_interval_s=0.5"])
    learner = procs[0]
    wait_until(lambda: learner.poll() is not None, 240, "30 solver updates on uniform room goals")
    wait_until(lambda: any("uniform" in r.get("invalid_goal_frame_fraction", {}) for r in records("actor_0")), 60,
               "an actor report of frames on invalid goals")
    stop_all()
    # Each report's fractions cover only the episodes that ended since the one before; pool them,
    # weighting a report by its episodes (valid fraction) and its frames (frame share). An
    # unweighted mean lets a report with one or two episodes count as much as one with hundreds,
    # which on a loaded machine moved the share from 0.78 to 0.50.
    valid_sum = share_sum = episodes_w = frames_w = 0.0
    prev_episodes = prev_frames = 0
    for r in records("actor_0"):
        d_episodes, d_frames = r.get("episodes", 0) - prev_episodes, r.get("frames", 0) - prev_frames
        prev_episodes, prev_frames = r.get("episodes", 0), r.get("frames", 0)
        if "uniform" not in r.get("invalid_goal_frame_fraction", {}):
            continue
        valid_sum += d_episodes * r["valid_goal_fraction"]["uniform"]
        share_sum += d_frames * r["invalid_goal_frame_fraction"]["uniform"]
        episodes_w += d_episodes
        frames_w += d_frames
    if episodes_w <= 0 or frames_w <= 0:
        fail(f"uniform room goals: reports cover {episodes_w:.0f} episodes and {frames_w:.0f} frames")
    valid, share = valid_sum / episodes_w, share_sum / frames_w
    if not valid < 0.5 <= share < 1:
        fail(f"uniform room goals: valid fraction {valid:.3f}, frames on invalid goals {share:.3f}; "
             "expected a minority valid and a majority, not all, of the frames on invalid goals")
    summary.append(f"room: valid goals {valid:.2f}, frames on invalid goals {share:.2f}")
    print("; ".join(summary))


def newest_checkpoint_step():
    files = sorted(glob.glob(os.path.join(H.run, "checkpoints", "setter", "ckpt-*.ssc")))
    return int(os.path.basename(files[-1])[5:17]) if files else -1


def case_setter_restart():
    # SIGKILL the setter learner (no final checkpoint: the periodic one, setter.checkpoint_interval_s
    # = 1 in the config, is what it resumes from), keep the rest running, then --resume it.
    start("solver_learner", [])
    start("setter_learner", [])
    start("actor", ["--id", "0"])
    start("actor", ["--id", "1"])
    setter = procs[1]
    actors = ("actor_0", "actor_1")

    def periodic_checkpoints():
        return [int(l.split("checkpoint at update")[1].split()[0]) for l in read_log("setter_learner").splitlines()
                if "setter checkpoint at update" in l and "(interval" in l]

    wait_until(lambda: latest("setter_learner", "updates") >= 40 and any(s > 0 for s in periodic_checkpoints())
               and all(latest(a, "setter_version") > 0 for a in actors), 300,
               "40 setter updates, a periodic checkpoint and setter versions on both actors")
    setter.send_signal(signal.SIGKILL)
    setter.wait()
    procs.remove(setter)
    saved = newest_checkpoint_step()
    if saved <= 0:
        fail(f"no setter checkpoint with a step > 0 on disk ({saved})")
    if saved < max(periodic_checkpoints()):
        fail(f"newest checkpoint on disk (step {saved}) is older than the log's newest: {periodic_checkpoints()}")

    # Outage: the actors keep acting on the setter they had, the solver keeps learning.
    at_kill = {a: len(records(a)) for a in actors}
    solver_at_kill = latest("solver_learner", "updates")
    wait_until(lambda: all(len(records(a)) >= n + 6 for a, n in at_kill.items())
               and latest("solver_learner", "updates") >= solver_at_kill + 10, 120,
               "actor records and solver updates while the setter learner is down")
    held = {}
    for a, n in at_kill.items():
        # The first two records after the kill may still show a snapshot in flight at the kill.
        window = records(a)[n + 2:]
        versions = {r["setter_version"] for r in window}
        if len(versions) != 1 or min(versions) < 0:
            fail(f"{a} setter_version changed or was unset while the setter learner was down: {sorted(versions)}")
        frames = [r["frames"] for r in window]
        if frames[-1] <= frames[0]:
            fail(f"{a} stopped acting while the setter learner was down (frames {frames})")
        setter_eps = sum(r.get("episode", {}).get("setter", {}).get("episodes", 0) for r in window)
        if setter_eps <= 0:
            fail(f"{a} ran no setter-goal episodes while the setter learner was down")
        held[a] = versions.pop()

    old_log = read_log("setter_learner")
    old_actor_logs = {a: read_log(a) for a in actors}
    resumed = start("setter_learner", ["--resume"])
    new_log = lambda: read_log("setter_learner")[len(old_log):]
    wait_until(lambda: "resumed from checkpoint: step" in new_log(), 120, "the resumed setter learner to load")
    line = [l for l in new_log().splitlines() if "resumed from checkpoint: step" in l][0]
    step = int(line.split("step")[-1].split()[0])
    if step != saved:
        fail(f"resumed from step {step}, the newest checkpoint on disk is step {saved}")
    n_old = len(records("setter_learner"))
    wait_until(lambda: any(r.get("version", -1) > step for r in records("setter_learner")[n_old:]), 120,
               f"the resumed setter learner to publish a version > {step}")
    n_actor = {a: len(records(a)) for a in actors}

    def actor_got_newer(a):
        lines = read_log(a)[len(old_actor_logs[a]):].splitlines()
        got = [int(l.split("version")[1].split()[0]) for l in lines if "setter parameters from learner run" in l]
        return bool(got) and any(r["setter_version"] > step for r in records(a)[n_actor[a]:])

    wait_until(lambda: all(actor_got_newer(a) for a in actors), 120, f"both actors to use setter versions > {step}")
    srec = records("setter_learner")[n_old:]
    first_new = min(r["updates"] for r in srec)
    if first_new < step:
        fail(f"resumed setter learner reported update {first_new} < the checkpoint's step {step}")

    took = stop_all()
    log = read_log("setter_learner")[len(old_log):]
    stops = [int(l.split("checkpoint at update")[1].split()[0]) for l in log.splitlines()
             if "setter checkpoint at update" in l and "(shutdown" in l]
    if not stops:
        fail("no shutdown checkpoint in the resumed setter learner's log after SIGTERM")
    final = [r for r in records("setter_learner")[n_old:] if r.get("final")]
    if not final or final[-1]["updates"] != stops[-1] or final[-1]["version"] != stops[-1]:
        fail(f"final setter record {final[-1] if final else None}, shutdown checkpoint at {stops[-1]}")
    if newest_checkpoint_step() != stops[-1]:
        fail(f"newest checkpoint on disk {newest_checkpoint_step()}, shutdown checkpoint at {stops[-1]}")
    check_nothing_rejected(["setter_learner", "solver_learner"] + list(actors))
    print(f"killed after checkpoint {saved}; actors held setter versions {held} during the outage; resumed at "
          f"step {step}, shut down at {stops[-1]}; SIGTERM stop {took:.2f} s")


def case_malformed():
    # A standard DDS writer (dds_probe, Cyclone's generated type) sends the setter learner valid
    # episode results between malformed ones of every kind a writer can produce: bad lengths,
    # non-finite values, goals, achieved and desired goals at +-1e30 (far outside alchemy's
    # [0, 1]^4 goal box), values out of range. The learner keeps running, counts each kind under
    # its own reason, and only the valid results reach the judge's replay.
    per_kind = 40
    kinds = ["bad_length", "oversized", "non_finite", "goal_out_of_box", "achieved_goal_out_of_box",
             "desired_goal_out_of_box", "bad_feasibility", "bad_version", "bad_episode_length",
             "conditioning_out_of_range", "wrong_schema"]
    cycle = ["none"] + kinds
    start("setter_learner", [], ["metrics.report_interval_s=0.25"])
    setter = procs[0]
    wait_until(lambda: records("setter_learner"), 60, "the setter learner's first metrics record")
    probe = start("dds_probe", ["episode-pub", "--env-shape", "--corrupt", ",".join(cycle), "--actor-id", "77",
                                "--count", str(per_kind * len(cycle)), "--wait-s", "30", "--hold-s", "2"])
    wait_until(lambda: probe.poll() is not None, 120, "dds_probe to publish")
    if probe.returncode != 0:
        fail(f"dds_probe exited with {probe.returncode}")
    with open(os.path.join(H.root, f"{H.name}_dds_probe_1.stderr")) as fh:
        lines = [json.loads(l) for l in fh if l.startswith("{")]
    sent = next((l["sent_by_kind"] for l in lines if l.get("mode") == "episode-pub-kinds"), None)
    if sent != {k: per_kind for k in cycle}:
        fail(f"dds_probe sent {sent}, expected {per_kind} of each of {cycle}")
    want = {k: per_kind for k in kinds}

    def counted():
        rs = records("setter_learner")
        return bool(rs) and sum(rs[-1].get("rejected", {}).values()) >= len(kinds) * per_kind and \
            rs[-1].get("received", 0) >= per_kind
    wait_until(counted, 60, f"{len(kinds) * per_kind} rejected and {per_kind} received results")
    # One more record: nothing arrives late.
    n = len(records("setter_learner"))
    wait_until(lambda: len(records("setter_learner")) > n, 30, "one more setter record")
    last = records("setter_learner")[-1]
    if last.get("rejected") != want:
        fail(f"setter learner rejected {last.get('rejected')}, expected {want}")
    if last.get("received") != per_kind:
        fail(f"setter learner received {last.get('received')} results, expected the {per_kind} valid ones")
    # Every accepted result is in the replay (capacity 2000), skipped as eval, or refused by
    # the trainer; the valid ones are none of the last two.
    if last.get("invalid") != 0 or last.get("eval_skipped") != 0 or last.get("replay_size") != per_kind:
        fail(f"replay {last.get('replay_size')}, invalid {last.get('invalid')}, eval skipped "
             f"{last.get('eval_skipped')}: expected the {per_kind} valid results in the replay")
    if setter.poll() is not None:
        fail(f"setter learner exited with {setter.returncode}")
    took = stop_all()
    print(f"setter learner rejected {last['rejected']}, took {last['received']} valid results into its replay; "
          f"SIGTERM stop {took:.2f} s")


{"alchemy": case_alchemy, "goal_sources": case_goal_sources, "setter_restart": case_setter_restart,
 "malformed": case_malformed}[CASE]()
H.passed()
