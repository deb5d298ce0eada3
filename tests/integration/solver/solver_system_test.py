#!/usr/bin/env python3
"""Integration tests of the solver system: a real solver_learner and real actors over DDS on
localhost, each test in its own experiment (partition), domain and run root.

  solver_system_test.py BIN_DIR CONFIG CASE
      CASE: learn | restart | resume | eval_never_trains | stuck_reader | learner_kill | actor_kill
"""
import json
import math
import os
import signal
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from harness import Harness  # noqa: E402

BIN, CONFIG, CASE = sys.argv[1], sys.argv[2], sys.argv[3]
# Domains: 61..64, and 171..173 for the flow-control cases.
H = Harness(BIN, CONFIG, CASE, {"learn": 61, "restart": 62, "resume": 63, "eval_never_trains": 64,
                                "stuck_reader": 171, "learner_kill": 172, "actor_kill": 173}[CASE], "solver")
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
    # Eval success >= 0.9 within a fixed number of learner updates (a count, not a time). The
    # learner takes ~1,500 updates/s here: records every 0.1 s, or one record averages the whole
    # run, the first random updates included (it read 0.899 once at 400 updates).
    updates = 1000
    start("solver_learner", [], [f"learner.max_updates={updates}", "learner.update_trace=true",
                                 "metrics.report_interval_s=0.1"])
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


def learner_records_since(offset):
    """The learner's metrics records written after the first `offset` ones."""
    return [r for r in records()[offset:] if "frames" in r]


def frames_rate(rs):
    """Frames/s between the first and the last of these records (one learner run)."""
    if len(rs) < 2 or rs[-1]["elapsed_s"] <= rs[0]["elapsed_s"]:
        fail(f"too few learner records to measure frames/s: {len(rs)}")
    return (rs[-1]["frames"] - rs[0]["frames"]) / (rs[-1]["elapsed_s"] - rs[0]["elapsed_s"])


def rejected_total(rs):
    return max((sum(r.get("rejected", {}).values()) for r in rs), default=0)


def probe_output(index):
    path = os.path.join(H.root, f"{H.name}_dds_probe_{index}.stderr")
    return open(path).read() if os.path.exists(path) else ""


def trajectory_shape_flags():
    """dds_probe's shape flags for the actors' trajectories: a probe with its default shape
    rejects them (bad_shape) and names their header."""
    index = len(procs)
    p = start("dds_probe", ["sub", "--seconds", "60"])
    marker = "header T,H,W,C,A,G,S = "
    wait_until(lambda: marker in probe_output(index), 60, "a probe to name the trajectories' shape")
    p.kill()
    p.wait()
    procs.remove(p)
    values = probe_output(index).split(marker)[1].split(",")[:7]
    flags = []
    for name, v in zip(["size-steps", "height", "width", "channels", "actions", "goal-dim", "state-size"], values):
        flags += [f"--{name}", v.strip()]
    return flags


def case_stuck_reader():
    # A reliable reader of the trajectory topic that takes one sample and never another (a
    # debugging tool left running): the trajectory writer does not wait for it, so the learner
    # keeps at least half of its frames/s (before flow control: 0.07 of it). Periods are counted
    # in the learner's own metrics records (1 per second), not timed here.
    start("solver_learner", [], ["learner.max_updates=0"])
    start("actor", ["--id", "0"])
    start("actor", ["--id", "1"])
    wait_until(lambda: latest_updates() >= 20, 120, "20 updates")
    shape = trajectory_shape_flags()
    n0 = len(records())
    wait_until(lambda: len(records()) >= n0 + 10, 60, "10 learner records without the stuck reader")
    before = learner_records_since(n0)
    index = len(procs)
    probe = start("dds_probe", ["sub", "--take-max", "1", "--take-delay-ms", "1000000", "--seconds", "100000"] + shape)
    n1 = len(records())
    wait_until(lambda: len(records()) >= n1 + 20, 120, "20 learner records with the stuck reader")
    during = learner_records_since(n1)
    if probe.poll() is not None:
        fail(f"the stuck reader exited with {probe.returncode}")
    probe.send_signal(signal.SIGTERM)  # wakes it from its delay: it reports what it took
    probe.wait(timeout=30)
    procs.remove(probe)
    report = json.loads([l for l in probe_output(index).splitlines() if l.startswith("{")][-1])
    if report["received"] < 1 or report["rejected"] != 0 or report["missing_sequences"] == 0:
        fail(f"the probe was not a stuck reader of the actors' trajectories: {report}")
    n2 = len(records())
    wait_until(lambda: len(records()) >= n2 + 10, 60, "10 learner records after the stuck reader")
    after = learner_records_since(n2)
    # Against the mean of the periods before and after: the machine's own speed drifts.
    fps_before, fps_during, fps_after = frames_rate(before), frames_rate(during), frames_rate(after)
    ratio = fps_during / ((fps_before + fps_after) / 2)
    drops = [x.get("dropped_trajectories", 0) for a in ("actor_0", "actor_1") for x in records(a)[-1:]]
    gaps = during[-1].get("credits", {}).get("sequence_gaps", 0)
    stop_all_and_time()
    print(f"learner frames/s {fps_before:.0f} before, {fps_during:.0f} with a stuck reader, {fps_after:.0f} after "
          f"(ratio {ratio:.2f}; "
          f"the reader took {report['received']}, missed {report['missing_sequences']}); actors dropped {drops}, "
          f"learner sequence gaps {gaps}")
    if ratio < 0.5:
        fail(f"with a stuck reader the learner kept {ratio:.2f} of its frames/s (< 0.5)")
    if any(drops) or gaps:
        fail(f"trajectories lost for the learner: actor drops {drops}, sequence gaps {gaps}")


def case_learner_kill():
    # SIGKILL the solver learner: the actors wait for credits (and say so), nothing of theirs
    # times out; restarted with --resume the learner continues its version count, the actors
    # join it with one round each, and it sees no hole in any actor's sequence.
    sets = ["learner.max_updates=0", "learner.checkpoint_every_updates=50", "actor.param_wait_report_s=1"]
    learner = start("solver_learner", [], sets)
    start("actor", ["--id", "0"], sets)
    start("actor", ["--id", "1"], sets)
    wait_until(lambda: latest_updates() >= 60 and "checkpoint at update" in read_log("solver_learner"), 120,
               "60 updates and a checkpoint")
    learner.send_signal(signal.SIGKILL)
    learner.wait()
    procs.remove(learner)
    saved = max(int(l.split("checkpoint at update")[1].split()[0]) for l in read_log("solver_learner").splitlines()
                if "checkpoint at update" in l)
    logs_at_kill = {a: len(read_log(a)) for a in ("actor_0", "actor_1")}

    def both_wait():
        return all("waiting for learner credits" in read_log(a)[logs_at_kill[a]:] for a in logs_at_kill)

    wait_until(both_wait, 60, "both actors to log that they wait for learner credits")
    wait_until(lambda: all(any(r.get("waiting_for") == "learner credits" for r in records(a)) for a in logs_at_kill),
               60, "both actors' metrics and status to say that they wait for learner credits")
    n0 = len(records())
    start("solver_learner", ["--resume"], sets[:2])

    def resumed():
        lines = [l for l in read_log("solver_learner").splitlines() if "resumed from checkpoint: update" in l]
        return int(lines[-1].split("update")[1].split(",")[0]) if lines else None

    wait_until(lambda: resumed() is not None, 60, "the learner to resume")
    # The newest checkpoint may be newer than the newest log line about one (killed meanwhile).
    if resumed() < saved:
        fail(f"the restarted learner resumed from update {resumed()}, older than the checkpoint at {saved}")
    saved = resumed()
    wait_until(lambda: len(learner_records_since(n0)) > 0 and learner_records_since(n0)[-1]["updates"] >= saved + 40,
               120, f"the resumed learner to reach update {saved + 40}")
    after = learner_records_since(n0)
    if min(r["version"] for r in after if "version" in r) < saved:
        fail(f"versions after the restart went below the checkpoint's {saved}")
    for a in logs_at_kill:
        new = read_log(a)[logs_at_kill[a]:]
        if "writing one round to join" not in new or "learner credits again" not in new:
            fail(f"{a} did not rejoin the restarted learner:\n{new[-2000:]}")
    gaps = after[-1]["credits"]["sequence_gaps"]
    drops = [x.get("dropped_trajectories", 0) for a in logs_at_kill for x in records(a)[-1:]]
    waits = [x.get("credit_wait_s", 0) for a in logs_at_kill for x in records(a)[-1:]]
    rejected = rejected_total(after)
    stop_all_and_time()
    print(f"killed after checkpoint {saved}; resumed to {after[-1]['updates']}; actors waited {waits} s, "
          f"dropped {drops}; sequence gaps {gaps}, rejected {rejected}")
    if gaps or any(drops) or rejected:
        fail(f"trajectories lost after the restart: gaps {gaps}, actor drops {drops}, rejected {rejected}")


def case_actor_kill():
    # SIGKILL an actor mid-run and start it again with the same id: its first round acts with
    # the learner's current parameters, the learner rejects nothing, and the other actor got
    # the killed one's credits meanwhile (training went on).
    start("solver_learner", [], ["learner.max_updates=0"])
    start("actor", ["--id", "0"])
    victim = start("actor", ["--id", "1"])
    wait_until(lambda: latest_updates() >= 40, 120, "40 updates")
    victim.send_signal(signal.SIGKILL)
    victim.wait()
    procs.remove(victim)
    at_kill = latest_updates()
    wait_until(lambda: latest_updates() >= at_kill + 40, 60, "40 updates with the other actor alone")
    old_log = read_log("actor_1")
    learner_log_len = len(read_log("solver_learner"))
    start("actor", ["--id", "1"])

    def first_round():
        return [l for l in read_log("actor_1")[len(old_log):].splitlines() if "first round: policy version" in l]

    wait_until(lambda: first_round(), 60, "the restarted actor's first round")
    line = first_round()[0]
    version = int(line.split("policy version")[1].split(",")[0])
    learner_at = int(line.split("learner at update")[1].split()[0])

    def joined():
        return [l for l in read_log("solver_learner")[learner_log_len:].splitlines() if "actor 1 run" in l and "joined" in l]

    wait_until(lambda: joined(), 60, "the learner to receive the restarted actor's trajectories")
    j = joined()[0]
    first_lag = int(j.split("at update")[1].split()[0]) - int(j.split("policy version")[1].split()[0])
    at_restart = latest_updates()
    wait_until(lambda: latest_updates() >= at_restart + 40, 60, "training to continue after the restart")
    rejected = rejected_total(records())
    lag_max = max(r["policy_lag"]["max"] for r in records() if "policy_lag" in r)
    stop_all_and_time()
    print(f"restarted actor's first round: version {version}, learner at {learner_at}; its first trajectory "
          f"trained at lag {first_lag} (run max {lag_max}); learner rejected {rejected}")
    if version < learner_at - 1:
        fail(f"the restarted actor acted with version {version}, the learner was at update {learner_at}")
    if first_lag > lag_max:
        fail(f"the restarted actor's first trajectory had lag {first_lag} > the run's maximum {lag_max}")
    if rejected > 1:
        fail(f"the learner rejected {rejected} samples (at most the killed actor's one unroll)")


{"learn": case_learn, "restart": case_restart, "resume": case_resume,
 "eval_never_trains": case_eval_never_trains, "stuck_reader": case_stuck_reader,
 "learner_kill": case_learner_kill, "actor_kill": case_actor_kill}[CASE]()
H.passed()
