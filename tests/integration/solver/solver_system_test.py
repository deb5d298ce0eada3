#!/usr/bin/env python3
"""Integration tests of the solver system: a real solver_learner and real actors over DDS on
localhost, each test in its own experiment (partition), domain and run root.

  solver_system_test.py BIN_DIR CONFIG CASE      CASE: learn | restart | resume | eval_never_trains
"""
import json
import math
import os
import signal
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from harness import Harness  # noqa: E402

BIN, CONFIG, CASE = sys.argv[1], sys.argv[2], sys.argv[3]
H = Harness(BIN, CONFIG, CASE, {"learn": 61, "restart": 62, "resume": 63, "eval_never_trains": 64}[CASE], "solver")
procs, fail, start, read_log, wait_until = H.procs, H.fail, H.start, H.read_log, H.wait_until


def records(process="solver_learner"):
    return H.records(process)


def latest_updates():
    r = records()
    return max((x.get("updates", 0) for x in r), default=0)


def stop_all_and_time(sig=signal.SIGTERM, limit=5.0):
    return H.stop_all(sig, limit)


def check_update_trace(updates):
    # learner.update_trace: one line per update, in order, every figure finite, frames counting
    # unroll x batch per update, and the batch's rewards no more than its episode ends.
    path = os.path.join(H.run, "solver_learner.updates.jsonl")
    if not os.path.exists(path):
        fail("learner.update_trace=true wrote no solver_learner.updates.jsonl")
    with open(path) as fh:
        rows = [json.loads(line) for line in fh]
    if [r["update"] for r in rows] != list(range(1, updates + 1)):
        fail(f"update trace has updates {rows[0]['update'] if rows else None}..{rows[-1]['update'] if rows else None} "
             f"({len(rows)} lines), expected 1..{updates}")
    step = rows[0]["frames"]
    for r in rows:
        figures = [r["grad_norm"], r["entropy"], r["value"], r["vs"], r["rho"], r["learning_rate"]] + list(r["loss"].values())
        if not all(math.isfinite(x) for x in figures):
            fail(f"non-finite figure in update trace line {r}")
        if r["frames"] != r["update"] * step or not 0 <= r["reward"] <= r["episode_ends"]:
            fail(f"inconsistent update trace line {r}")
        if r["lag"]["min"] < 0:
            fail(f"negative policy lag in update trace line {r}")
    if sum(r["episode_ends"] for r in rows) == 0:
        fail("update trace saw no episode end in any batch")


def case_learn():
    # Eval success >= 0.9 within a fixed number of learner updates (a count, not a time).
    updates = 400
    start("solver_learner", [], [f"learner.max_updates={updates}", "learner.update_trace=true"])
    start("actor", ["--id", "0"])
    start("actor", ["--id", "1"])
    wait_until(lambda: procs[0].poll() is not None, 240, f"{updates} learner updates")
    if procs[0].returncode != 0:
        fail(f"solver_learner exited with {procs[0].returncode}")
    stop_all_and_time()
    check_update_trace(updates)
    best = None
    for r in records():
        ev = r.get("episode", {}).get("eval", {})
        if r.get("updates", 0) <= updates and ev.get("episodes", 0) >= 50:
            best = max(best or 0.0, ev["success"])
    if best is None:
        fail("no metrics record with >= 50 eval episodes")
    print(f"best eval success within {updates} updates: {best:.3f}")
    if best < 0.9:
        fail(f"eval success {best:.3f} < 0.9 within {updates} updates")


def case_restart():
    # SIGKILL one actor mid-run, start it again: training continues and the new actor (a new
    # run id) receives the current parameters.
    start("solver_learner", [], ["learner.max_updates=0"])
    start("actor", ["--id", "0"])
    victim = start("actor", ["--id", "1"])
    wait_until(lambda: latest_updates() >= 60, 120, "60 updates")
    victim.send_signal(signal.SIGKILL)
    victim.wait()
    procs.remove(victim)
    at_kill = latest_updates()
    wait_until(lambda: latest_updates() >= at_kill + 20, 60, "updates to continue with one actor")
    old_log = read_log("actor_1")
    start("actor", ["--id", "1"])
    at_restart = latest_updates()

    def new_actor_got_params():
        new = read_log("actor_1")[len(old_log):]
        for line in new.splitlines():
            if "received solver parameters version" in line:
                return int(line.split("version")[1].split()[0]) > 0
        return False

    wait_until(new_actor_got_params, 60, "the restarted actor to receive parameters")
    new = read_log("actor_1")[len(old_log):]
    line = [l for l in new.splitlines() if "received solver parameters version" in l][0]
    version = int(line.split("version")[1].split()[0])
    if version < at_kill:
        fail(f"restarted actor got version {version}, older than the version at the kill ({at_kill})")
    wait_until(lambda: latest_updates() >= at_restart + 40, 60, "training to continue after the restart")
    print(f"killed at update {at_kill}; restarted actor received version {version}; "
          f"now at update {latest_updates()}")
    stop_all_and_time()


def case_resume():
    # SIGTERM stops every process within 5 s; the learner leaves a checkpoint that --resume
    # loads with the version continuing.
    start("solver_learner", [], ["learner.max_updates=0", "learner.checkpoint_interval_s=1000"])
    start("actor", ["--id", "0"])
    start("actor", ["--id", "1"])
    wait_until(lambda: latest_updates() >= 40, 120, "40 updates")
    took = stop_all_and_time(signal.SIGTERM, 5.0)
    for p in procs:
        if p.returncode != 0:
            fail(f"{p.args[0]} exited with {p.returncode} after SIGTERM")
    log = read_log("solver_learner")
    stops = [l for l in log.splitlines() if "checkpoint at update" in l and "(shutdown" in l]
    if not stops:
        fail("no shutdown checkpoint in the learner log")
    saved = int(stops[-1].split("checkpoint at update")[1].split()[0])
    procs.clear()
    target = saved + 20
    start("solver_learner", ["--resume"], [f"learner.max_updates={target}"])
    start("actor", ["--id", "0"])
    wait_until(lambda: procs[0].poll() is not None, 120, f"the resumed learner to reach update {target}")
    if procs[0].returncode != 0:
        fail(f"resumed solver_learner exited with {procs[0].returncode}")
    log = read_log("solver_learner")
    if f"resumed from checkpoint: update {saved}," not in log:
        fail(f"resumed learner did not load update {saved}")
    actor_log = read_log("actor_0").split("acting with")[0]
    got = [int(l.split("version")[1].split()[0]) for l in read_log("actor_0").splitlines()
           if "received solver parameters version" in l]
    if not got or got[-1] < saved:
        fail(f"actor after resume received versions {got}, expected >= {saved}")
    final = [r for r in records() if r.get("final")]
    if not final or final[-1]["updates"] != target or final[-1]["version"] != target:
        fail(f"final record {final[-1] if final else None}, expected updates = version = {target}")
    stop_all_and_time()
    print(f"SIGTERM stop took {took:.2f} s; checkpoint at {saved}; resumed to {target}")


def case_eval_never_trains():
    # Training goals all of one kind (the trivial corridor's desired goal: its far end, the top
    # bin of the goal box), eval goals uniform over the corridor on dedicated eval envs: every
    # trained step's goal lies in the top bin, and eval success is still reported.
    updates = 60
    extra = [f"learner.max_updates={updates}", "actor.goal_source=desired", "actor.eval_envs=4"]
    start("solver_learner", [], extra)
    start("actor", ["--id", "0"], extra)
    wait_until(lambda: procs[0].poll() is not None, 240, f"{updates} learner updates")
    if procs[0].returncode != 0:
        fail(f"solver_learner exited with {procs[0].returncode}")
    stop_all_and_time()
    trained = [r["trained_goals"]["0"] for r in records() if sum(r.get("trained_goals", {}).get("0", [0])) > 0]
    if not trained:
        fail("no learner record with trained goals")
    off_target = max(sum(h[:-1]) for h in trained)
    if off_target > 0:
        fail(f"a learner record trained {off_target:.3f} of its steps on goals outside the desired goal's bin")
    evals = sum(r.get("episode", {}).get("eval", {}).get("episodes", 0) for r in records())
    desired = sum(r.get("episode", {}).get("desired", {}).get("episodes", 0) for r in records())
    if evals == 0 or not any("success_eval" in r for r in records()):
        fail("the learner reported no eval episodes")
    actor_evals = sum(r.get("episode", {}).get("eval", {}).get("episodes", 0) for r in records("actor_0"))
    if actor_evals == 0:
        fail("the actor reported no eval episodes")
    print(f"{len(trained)} learner records, all trained steps on the desired goal; "
          f"{evals} eval and {desired} desired episodes reported")


{"learn": case_learn, "restart": case_restart, "resume": case_resume,
 "eval_never_trains": case_eval_never_trains}[CASE]()
H.passed()
