#!/usr/bin/env python3
"""Integration test of the Goal GAN baseline (paper appendix D) end to end on location finding:
a real solver_learner, a real setter_learner with setter.algorithm goal_gan and two actors with
actor.goal_source goal_gan over DDS on localhost, in its own experiment (partition), domain and
run root (the harness).

  goal_gan_system_test.py BIN_DIR CONFIG      CONFIG: deploy/experiments/location/goal_gan.yaml

The setter learner labels goals from their attempts, takes a fixed number of GAN steps (a count)
and publishes generator versions; the actors act on newer and newer versions; the solver learner
receives goal_gan episodes; every goal_gan result carries a goal id the validators accept.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from harness import Harness  # noqa: E402

BIN, CONFIG = sys.argv[1], sys.argv[2]
# Own domain: the DDS integration tests use 101..110, the solver ones 61..64 and 171..173, the
# setter ones 121..124, launch 141..146, benchmarks 70..169 and 190.
H = Harness(BIN, CONFIG, "goal_gan", 214, "setter")
fail, start, records, read_log, wait_until = H.fail, H.start, H.records, H.read_log, H.wait_until
STEPS = 300
ATTEMPTS = 3

# Small enough for 2 cores: fewer envs, a short pretraining, a publish every 10 GAN steps.
COMMON = ["actor.num_envs=8", "actor.eval_envs=1", f"goal_gan.attempts={ATTEMPTS}", "learner.max_updates=0"]
start("solver_learner", [], COMMON)
start("setter_learner", [], COMMON + [f"setter.max_updates={STEPS}", "setter.publish_every=10",
                                      "goal_gan.pretrain_steps=100"])
start("actor", ["--id", "0"], COMMON)
start("actor", ["--id", "1"], COMMON)
setter = H.procs[1]
wait_until(lambda: setter.poll() is not None, 400, f"{STEPS} Goal GAN steps")
if setter.returncode != 0:
    fail(f"setter_learner exited with {setter.returncode}")
# The actors keep acting on the last generator; each writes a record after the end.
at_end = {a: len(records(a)) for a in ("actor_0", "actor_1")}
wait_until(lambda: all(len(records(a)) >= n + 2 for a, n in at_end.items()), 60, "actor records after the setter's end")
took = H.stop_all(require_zero=True, limit=10.0)

log = read_log("setter_learner")
if "Goal GAN on location2d" not in log:
    fail("setter_learner did not start the Goal GAN learner")
srec = records("setter_learner")
final = [r for r in srec if r.get("final")]
if not final or final[-1]["updates"] != STEPS or final[-1]["version"] != STEPS:
    fail(f"setter final record {final[-1] if final else None}, expected updates = version = {STEPS}")
if f"setter checkpoint at update {STEPS} (end" not in log:
    fail(f"no end-of-run checkpoint at step {STEPS}")
gan = final[-1]["goal_gan"]
# replay_ratio 1: the learner never steps ahead of the goals labelled.
if gan["labelled"] < STEPS:
    fail(f"{gan['labelled']} goals labelled, fewer than the {STEPS} steps taken at one step per labelled goal")
if final[-1].get("other_source", 0) != 0:
    fail(f"setter learner got {final[-1]['other_source']} training results of another goal source")
for r in srec:
    bad = {k: v for k, v in r.get("rejected", {}).items() if v}
    if bad:
        fail(f"setter_learner rejected DDS samples: {bad}")
d_losses = [r["gan"]["d_loss"] for r in srec if isinstance(r.get("gan", {}).get("d_loss"), (int, float))]
if not d_losses:
    fail("no setter_learner record with a discriminator loss")

for a in ("actor_0", "actor_1"):
    rs = records(a)
    versions = [r["setter_version"] for r in rs if "setter_version" in r]
    # The generator snapshots applied, not the versions seen in the once-a-second records: at
    # publish_every 10 the learner publishes 30 versions, in about 2 s on a fast machine.
    applied = rs[-1].get("goal_gan", {}).get("param_updates", 0)
    if applied < 3:
        fail(f"{a} applied {applied} generator snapshots, fewer than the first and 2 newer: versions {versions}")
    if versions != sorted(versions):
        fail(f"{a} generator version went backwards: {versions}")
    if max(versions) > STEPS:
        fail(f"{a} generator version {max(versions)} beyond the learner's last step {STEPS}")
    mem = rs[-1].get("goal_gan", {})
    if mem.get("generated", 0) <= 0:
        fail(f"{a} drew no goals from the generator: {mem}")
    if not any(r.get("episode", {}).get("goal_gan", {}).get("episodes", 0) > 0 for r in rs):
        fail(f"{a} reported no goal_gan episodes")
    for r in rs:
        bad = {k: v for k, v in r.get("rejected", {}).items() if v}
        if bad:
            fail(f"{a} rejected DDS samples: {bad}")

lrec = records("solver_learner")
eps = sum(r.get("episode", {}).get("goal_gan", {}).get("episodes", 0) for r in lrec)
if eps <= 0:
    fail("no goal_gan episode reached the solver learner")
for r in lrec:
    bad = {k: v for k, v in r.get("rejected", {}).items() if v}
    if bad:
        fail(f"solver_learner rejected DDS samples: {bad}")
print(f"{STEPS} Goal GAN steps on {gan['labelled']} labelled goals ({gan['intermediate']} intermediate, "
      f"{gan['pending']} pending); D loss {d_losses[0]:.3f} -> {d_losses[-1]:.3f}; actors' generator versions up to "
      f"{[max(r['setter_version'] for r in records(a) if 'setter_version' in r) for a in ('actor_0', 'actor_1')]}; "
      f"memory {[records(a)[-1]['goal_gan'] for a in ('actor_0', 'actor_1')]}; "
      f"solver learner got {eps} goal_gan episodes; SIGTERM stop {took:.2f} s")
H.passed()
