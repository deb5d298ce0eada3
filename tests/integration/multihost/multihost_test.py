#!/usr/bin/env python3
"""Multi-host integration tests over real UDP between network namespaces (netns.py): plain
processes started with `ip netns exec`, every one with transport.interface=eth0 and the cluster's
hosts file as transport.hosts_file, as on three machines.

  multihost_test.py BIN_DIR CONFIG CASE        CASE: train_cut | security


train_cut: solver_learner on host a, one actor on b and one on c; training progresses with both
actors; then b's cable is unplugged for 10 s: b's actor gets no parameters newer than the cut
while the learner goes on with c's, nothing crashes, and once b is plugged in again its actor
receives parameters newer than any published during the cut and publishes again.
security: DDS Security on (deploy/security.sh, transport.security_dir), solver_learner on a and an
actor on b train; on c, intruders: one without security, one with a certificate and signed
permissions of another CA (for the same experiment name). While training runs they subscribe to
the trajectories and the solver parameters and receive nothing; once the actor has stopped they
publish trajectories and episode results, and the learner's counters (frames, episodes,
rejected) do not move. A control with a certificate of the experiment's CA on c receives the
parameters and its episode results reach the learner: the same probes do see what a valid
participant is sent. Without namespaces it runs on loopback (same processes, interface lo).

Exits 77 (CTest SKIP) with the reason when namespaces cannot be created here (train_cut).
"""
import contextlib
import json
import signal
import subprocess
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, ".."))
import netns  # noqa: E402
from harness import Harness  # noqa: E402

BIN, CONFIG, CASE = sys.argv[1], sys.argv[2], sys.argv[3]
REPO = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
why = netns.check()
if why and CASE != "security":
    print(f"SKIP [{CASE}]: {why}")
    sys.exit(netns.SKIP)

# Each cluster is its own set of network stacks; the domain id only matters on the loopback.
H = Harness(BIN, CONFIG, CASE, {"train_cut": 161, "security": 162}[CASE], "multihost")


def start(cluster, host, exe, args, extra=(), stdout=None):
    """exe on `host` (cluster None: on this host's loopback), with the harness's keys."""
    log = open(os.path.join(H.root, f"{H.name}_{exe}_{host}_{len(H.procs)}.stderr"), "w")
    net = ["transport.interface=eth0", f"transport.hosts_file={cluster.hosts_file}"] if cluster else []
    argv = [os.path.join(BIN, exe), "--config", CONFIG] + H.common_sets(net + list(extra)) + args
    out = stdout if stdout is not None else log
    p = cluster.popen(host, argv, stdout=out, stderr=log) if cluster else subprocess.Popen(argv, stdout=out, stderr=log)
    H.procs.append(p)
    return p


def last(process, key, default=0):
    r = [x for x in H.records(process) if key in x]
    return r[-1][key] if r else default


def updates():
    return last("solver_learner", "updates")


def record_after(process, t):
    """The first metrics record of `process` written at or after unix time t (None: none yet)."""
    for r in H.records(process):
        if r.get("t", 0) >= t:
            return r
    return None


def case_train_cut():
    with netns.Cluster(["a", "b", "c"]) as c:
        # b's credits come back 3 s into its 10 s cut (the default 10 s returns them only as it ends
        # whenever the learner's next round had gone to b), so c's actor has credits to feed it.
        start(c, "a", "solver_learner", [], ["learner.max_updates=0", "learner.checkpoint_interval_s=1000",
                                             "learner.credit_expire_s=3"])
        start(c, "b", "actor", ["--id", "1"])
        start(c, "c", "actor", ["--id", "2"])
        # Both actors act on the learner's parameters and publish: versions advance on both.
        H.wait_until(lambda: last("actor_1", "policy_version") >= 20 and last("actor_2", "policy_version") >= 20,
                     120, "both actors to receive parameters version >= 20")
        u0 = updates()
        H.wait_until(lambda: updates() >= u0 + 20, 60, "20 more updates with both actors")
        t1 = last("actor_1", "trajectories")
        H.wait_until(lambda: last("actor_1", "trajectories") > t1, 30, "actor 1 to keep publishing")

        c.link("b", up=False)
        cut = time.time()
        # The learner's version at the cut is at most its update count in its first report after
        # it: b's actor may still apply a snapshot that arrived before the cut (it takes them
        # between unrolls), but none newer, while the learner trains on c's trajectories.
        H.wait_until(lambda: record_after("solver_learner", cut) is not None, 30, "a learner report after the cut")
        v_cut = record_after("solver_learner", cut)["updates"]
        H.wait_until(lambda: time.time() >= cut + 10, 30, "the 10 s cut")
        during = [r["policy_version"] for r in H.records("actor_1") if cut <= r.get("t", 0) <= time.time()]
        u_end = updates()
        c.link("b", up=True)
        restored = time.time()
        if not during:
            H.fail("actor 1 wrote no report during the cut")
        if max(during) > v_cut:
            H.fail(f"actor 1 got parameters while its link was down: versions {sorted(set(during))}, "
                   f"the learner was at {v_cut} when it was cut")
        if u_end <= v_cut + 10:
            H.fail(f"the learner hardly trained during b's cut ({v_cut} -> {u_end}): c's actor should feed it")
        for p in H.procs:
            if p.poll() is not None:
                H.fail(f"{p.args[4]} exited with {p.returncode} during the cut")
        # After the link returns: b's actor rediscovers the learner and gets newer parameters,
        # and its trajectories flow again (the learner keeps advancing).
        H.wait_until(lambda: last("actor_1", "policy_version") > u_end, 60,
                     f"actor 1 to receive a version newer than {u_end} after the link returned")
        t_back = last("actor_1", "trajectories")
        u_back = updates()
        H.wait_until(lambda: last("actor_1", "trajectories") > t_back and updates() > u_back + 10, 60,
                     "actor 1 to publish again and the learner to keep training")
        back_s = time.time() - restored
        took = H.stop_all(require_zero=True, limit=10)
        print(f"trained to update {updates()}; b cut for 10 s, its actor on versions {min(during)}..{max(during)} "
              f"meanwhile while the learner went {v_cut} -> {u_end}; b back on version "
              f"{last('actor_1', 'policy_version')} within {back_s:.1f} s; stop took {took:.1f} s")


# The trivial env's shapes (deploy/experiments/trivial_smoke.yaml: corridor of 7 cells, LSTM 16),
# so an intruder's samples would pass validation and be trained on if they were delivered.
TRAJ_SHAPE = ["--size-steps", "10", "--height", "1", "--width", "7", "--channels", "3", "--actions", "2",
              "--goal-dim", "1", "--state-size", "32"]
EPISODE_SHAPE = ["--height", "1", "--width", "7", "--channels", "3", "--goal-dim", "1", "--cond-size", "48"]


def probe(cluster, who, mode, args, security_dir):
    """dds_probe MODE on host c as `who`; returns (process, path of its JSON line)."""
    out = os.path.join(H.root, f"probe_{who}_{mode}.json")
    extra = [f"transport.security_dir={security_dir}"] if security_dir else []
    p = start(cluster, "c", "dds_probe", [mode] + args, extra, stdout=open(out, "w"))
    return p, out


def probe_result(p, out, timeout=60):
    try:
        p.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        H.fail(f"dds_probe {p.args} still running after {timeout} s")
    H.procs.remove(p)
    lines = [line for line in open(out).read().splitlines() if line.startswith("{")]
    return p.returncode, (json.loads(lines[-1]) if lines else {})


def learner_counters():
    r = [x for x in H.records("solver_learner") if "frames" in x]
    if not r:
        return None
    return {"frames": r[-1]["frames"], "episodes": r[-1]["episodes"],
            "rejected": sum(r[-1].get("rejected", {}).values()), "t": r[-1]["t"]}


def case_security():
    sec_hosts = os.path.join(H.root, "security_hosts")
    with open(sec_hosts, "w") as f:
        f.write("a\nb\nc\n")
    ours, theirs = os.path.join(H.root, "security"), os.path.join(H.root, "other_ca")
    for out, hosts in ((ours, sec_hosts), (theirs, sec_hosts)):
        r = subprocess.run([os.path.join(REPO, "deploy", "security.sh"), H.name, "--hosts", hosts, "--out", out],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if r.returncode != 0:
            H.fail(f"deploy/security.sh failed: {r.stdout.strip()}")
    sec = {h: os.path.join(ours, "hosts", h) for h in "abc"}
    intruders = {"plain": "", "other_ca": os.path.join(theirs, "hosts", "c")}
    cluster = netns.Cluster(["a", "b", "c"]) if why is None else None
    if cluster is None:
        print(f"no network namespaces here ({why}): every participant on the loopback")
    with cluster if cluster else contextlib.nullcontext():
        start(cluster, "a", "solver_learner", [], ["learner.max_updates=0", "learner.checkpoint_interval_s=1000",
                                                   f"transport.security_dir={sec['a']}"])
        actor = start(cluster, "b", "actor", ["--id", "1"], [f"transport.security_dir={sec['b']}"])
        H.wait_until(lambda: last("actor_1", "policy_version") >= 10 and updates() >= 30, 120,
                     "the secured actor and learner to train (version >= 10, 30 updates)")
        for name in ("solver_learner", "actor_1"):
            if "<Security>" not in open(os.path.join(H.run, f"cyclonedds.{name}.xml")).read():
                H.fail(f"{name} runs without a Security section in its Cyclone DDS XML")

        # Reading while the actor publishes trajectories and the learner its parameters.
        listen = ["--seconds", "12"]
        readers = {}
        for who, d in list(intruders.items()) + [("control", sec["c"])]:
            readers[who, "sub"] = probe(cluster, who, "sub", listen + TRAJ_SHAPE, d)
            readers[who, "params-sub"] = probe(cluster, who, "params-sub", listen + ["--params", "solver"], d)
        got = {k: probe_result(*v) for k, v in readers.items()}
        for who in intruders:
            _, sub = got[who, "sub"]
            _, par = got[who, "params-sub"]
            if sub.get("received", -1) != 0 or sub.get("rejected", -1) != 0:
                H.fail(f"intruder '{who}' read the trajectory topic: {sub}")
            if par.get("versions", None) != [] or par.get("rejected", -1) != 0:
                H.fail(f"intruder '{who}' read the solver parameters: {par}")
        _, csub = got["control", "sub"]
        _, cpar = got["control", "params-sub"]
        if csub.get("received", 0) + csub.get("rejected", 0) == 0:
            H.fail(f"the control (a certificate of the experiment CA) got no trajectory: {csub}")
        if not cpar.get("versions") and cpar.get("rejected", 0) == 0:
            H.fail(f"the control got no solver parameters: {cpar}")

        # Writing once the actor has stopped: nothing may reach the learner.
        actor.send_signal(signal.SIGTERM)
        actor.wait(timeout=30)
        H.procs.remove(actor)
        stopped = time.time()
        H.wait_until(lambda: (learner_counters() or {}).get("t", 0) > stopped + 2, 30, "a learner report after the actor stopped")
        before = learner_counters()
        write = ["--readers", "0", "--count", "40", "--rate", "20"]
        writers = []
        for who, d in intruders.items():
            writers.append(probe(cluster, who, "pub", write + TRAJ_SHAPE + ["--actor-id", "7"], d))
            writers.append(probe(cluster, who, "episode-pub", write + EPISODE_SHAPE + ["--actor-id", "7"], d))
        for w in writers:
            code, res = probe_result(*w)
            if code != 0 or res.get("sent", 0) != 40:
                H.fail(f"an intruder's writer did not run ({code}): {res}")
        done = time.time()
        H.wait_until(lambda: learner_counters()["t"] > done + 3, 30, "learner reports after the intruders wrote")
        after = learner_counters()
        for k in ("frames", "episodes", "rejected"):
            if after[k] != before[k]:
                H.fail(f"the learner counted intruders' samples: {k} {before[k]} -> {after[k]}")

        # The control's episode results do reach the learner (so the counters above could move).
        code, res = probe_result(*probe(cluster, "control", "episode-pub",
                                        ["--readers", "1", "--wait-s", "20", "--count", "40", "--rate", "20",
                                         "--actor-id", "8"] + EPISODE_SHAPE, sec["c"]))
        if code != 0:
            H.fail(f"the control's episode writer failed ({code}): {res}")
        done = time.time()
        H.wait_until(lambda: learner_counters()["t"] > done + 3, 30, "a learner report after the control wrote")
        ctl = learner_counters()
        arrived = ctl["episodes"] - after["episodes"] + ctl["rejected"] - after["rejected"]
        if arrived < 40:
            H.fail(f"only {arrived} of the control's 40 episode results reached the learner")
        H.stop_all(require_zero=True, limit=10)
        snapshots = len(cpar.get("versions", [])) + cpar.get("rejected", 0)
        print(f"secured training to update {updates()}; intruders (no security, other CA) read 0 trajectories and "
              f"0 parameter snapshots and their 160 samples left the learner's counters at {before}; the control "
              f"read {csub.get('received', 0)} trajectories and {snapshots} parameter snapshots (another layout "
              f"than its own: rejected), and delivered {arrived} episode results")


{"train_cut": case_train_cut, "security": case_security}[CASE]()
H.passed()
