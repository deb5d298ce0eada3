#!/usr/bin/env python3
"""deploy/launch.sh across three hosts made of network namespaces (netns.py: real UDP between
separate network stacks, each host with its own sshd and a throwaway test key), as a user would
run it on the learners' host:

  launch_hosts_test.py BIN_DIR CONFIG

Host a (10.77.0.1) runs launch.sh, stop.sh and collect.sh and the solver learner; b and c run
one actor each, started over ssh (SSC_SSH points at the cluster's ssh config). Every host has its
own repository folder (a symlink to this deploy/), so each writes its own runs/<name>/ and the
files only meet on a through collect.sh. The hosts file names addresses, so DDS Security is on
(launch's default for several hosts): deploy/security.sh's material travels to b and c and every
process's Cyclone DDS XML has the Security section.

Training progresses with both actors (each one's parameter versions and published trajectories
advance with the learner's updates); then b's cable is unplugged for 10 s: b's actor gets no
parameters newer than the learner's at the cut while the learner trains on c's trajectories,
and once plugged in again it receives newer ones and publishes again; no process died or was
restarted, and launch.sh (following the run) is still there. stop.sh stops the three processes
with SIGTERM, each exit 0, the learner writing a whole final checkpoint; launch.sh then ends
with exit 0; collect.sh brings b's and c's logs and metrics onto a. Every wait is for a count;
timeouts only guard against hangs.

Exits 77 (CTest SKIP) with the reason where namespaces or an sshd cannot be made here.
"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, ".."))
import netns  # noqa: E402
from harness import checkpoint_problem  # noqa: E402

BIN, CONFIG = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
REPO = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
# The namespaces' stacks are private; the domain id still differs from every other test's.
DOMAIN = 163

why = netns.check() or netns.check_sshd()
if why:
    print(f"SKIP [launch]: {why}")
    sys.exit(netns.SKIP)

root = tempfile.mkdtemp(prefix="ssc_multihost_launch_")
NAME = f"multihost_launch_{os.getpid()}"
HOSTS = ["a", "b", "c"]
folder = {h: os.path.join(root, h) for h in HOSTS}
run = {h: os.path.join(folder[h], "runs", NAME) for h in HOSTS}
ACTOR = {"b": "actor_0", "c": "actor_1"}  # launch numbers the actors in hosts-file order
launcher = None
launcher_out = os.path.join(root, "launch.out")


def fail(msg):
    print(f"FAIL [launch]: {msg}", file=sys.stderr)
    if launcher is not None:
        # Stop through the launcher's own path while the links are up, then show the logs.
        cluster.link("b", up=True)
        tool("stop.sh", NAME, "--grace", "3", check=False, quiet=True)
    for h in HOSTS:
        d = run[h]
        for f in sorted(os.listdir(d)) if os.path.isdir(d) else []:
            if f.endswith((".log", ".stderr")):
                with open(os.path.join(d, f), errors="replace") as fh:
                    print(f"--- {h}: {f} (tail)\n" + "".join(fh.readlines()[-12:]), file=sys.stderr)
    if os.path.exists(launcher_out):
        print("--- launch.sh (tail)\n" + "".join(open(launcher_out).readlines()[-20:]), file=sys.stderr)
    print(f"host folders kept in {root}", file=sys.stderr)
    sys.exit(1)


def tool(script, *args, check=True, quiet=False):
    """deploy/SCRIPT ARGS run on host a (in its namespace, from its folder), as its user would."""
    p = cluster.run("a", [os.path.join(folder["a"], "deploy", script)] + list(args), cwd=folder["a"], env=ENV,
                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=120)
    if not quiet:
        print(f"$ {script} {' '.join(args)}\n{p.stdout}", end="")
    if check and p.returncode != 0:
        fail(f"{script} exited {p.returncode}")
    return p.stdout


def records(host, proc):
    path = os.path.join(run[host], f"{proc}.metrics.jsonl")
    out = []
    if os.path.exists(path):
        with open(path) as fh:
            for line in fh:
                try:
                    out.append(json.loads(line))
                except json.JSONDecodeError:
                    pass  # a line being written
    return out


def last(host, proc, key):
    r = [x for x in records(host, proc) if key in x]
    return r[-1][key] if r else 0


def updates():
    return last("a", "solver_learner", "updates")


def record_after(host, proc, t):
    return next((r for r in records(host, proc) if r.get("t", 0) >= t), None)


def read(host, name):
    path = os.path.join(run[host], name)
    return open(path, errors="replace").read() if os.path.exists(path) else ""


def status(host):
    """{process: (state, restarts)} from host's pid files (deploy/lib/host.sh status)."""
    out = subprocess.run([os.path.join(folder[host], "deploy", "lib", "host.sh"), "status", f"runs/{NAME}",
                          cluster.addr(host)], capture_output=True, text=True, check=True).stdout
    return {f[0]: (f[1], int(f[4])) for f in (line.split() for line in out.splitlines())}


def all_running():
    """None when the learner and both actors run, never restarted, and launch.sh follows."""
    want = {"a": ["solver_learner"], "b": [ACTOR["b"]], "c": [ACTOR["c"]]}
    for h, procs in want.items():
        st = status(h)
        if sorted(st) != procs or any(s != ("running", 0) for s in st.values()):
            return f"host {h}: {st}"
    if launcher.poll() is not None:
        return f"launch.sh exited with {launcher.returncode}"
    return None


T0 = time.time()
phases = []


def phase(what):
    """Notes when `what` was reached (seconds since the start), for the closing line."""
    phases.append(f"{what} {time.time() - T0:.0f} s")


def wait_until(pred, timeout, what):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if pred():
            return
        if launcher is not None and launcher.poll() is not None:
            fail(f"launch.sh exited with {launcher.returncode} while waiting for {what}")
        time.sleep(0.3)
    fail(f"timed out after {timeout} s waiting for {what}")


with netns.Cluster(HOSTS, sshd=True) as cluster:
    ENV = dict(os.environ, SSC_SSH=f"ssh -F {cluster.ssh_config}")
    for h in HOSTS:
        os.makedirs(folder[h])
        os.symlink(os.path.join(REPO, "deploy"), os.path.join(folder[h], "deploy"))
    hosts_file = os.path.join(root, "hosts")
    with open(hosts_file, "w") as fh:
        fh.write(f"# the learners here (launch.sh runs on a), one actor on each other host, over ssh\n"
                 f"{cluster.addr('a')} learners interface=eth0\n"
                 f"{cluster.addr('b')} actors=1 interface=eth0 dir={folder['b']}\n"
                 f"{cluster.addr('c')} actors=1 interface=eth0 dir={folder['c']}\n")
    sets = [f"experiment.name={NAME}", "experiment.run_root=runs", f"transport.domain_id={DOMAIN}",
            "transport.lease_s=2", "metrics.report_interval_s=1", "learner.max_updates=0",
            "learner.checkpoint_interval_s=1000",
            # b's credits come back to the learner 3 s into its 10 s cut: at the default 10 s they
            # returned only as the cut ended whenever the learner had just granted its next round
            # to b (the actor with fewer trajectories in flight), and c then had none to act on.
            "learner.credit_expire_s=3"]
    argv = [os.path.join(folder["a"], "deploy", "launch.sh"), CONFIG, "--hosts", hosts_file, "--bin", BIN,
            "--grace", "10"] + sum([["--set", kv] for kv in sets], [])
    launcher = cluster.popen("a", argv, cwd=folder["a"], env=ENV, stdout=open(launcher_out, "w"),
                             stderr=subprocess.STDOUT)
    phase("cluster up")
    wait_until(lambda: "launch: keepers' log" in open(launcher_out).read(), 60, "launch.sh to start every host")
    phase("launched")
    out = open(launcher_out).read()
    if "DDS Security on" not in out:
        fail("launch.sh did not turn DDS Security on for three hosts")
    for h in "bc":
        if f"{cluster.addr(h)} (ssh {cluster.addr(h)})" not in out or f"{ACTOR[h]} pid" not in out:
            fail(f"launch.sh did not start {ACTOR[h]} over ssh on {cluster.addr(h)}")
    if f"{cluster.addr('a')} (this machine)" not in out:
        fail("launch.sh did not run the learners' host (its own address) directly")

    # Both actors act on the learner's parameters and publish.
    wait_until(lambda: all(last(h, ACTOR[h], "policy_version") >= 10 and last(h, ACTOR[h], "trajectories") > 0
                           for h in "bc"), 90, "both actors to receive parameters version >= 10 and publish")
    for h in HOSTS:
        proc = "solver_learner" if h == "a" else ACTOR[h]
        xml = read(h, f"cyclonedds.{proc}.xml")
        # Its own host's copy (the folders share one file system here, as a shared home would).
        sec = f"file:{os.path.join(run[h], 'security', 'hosts', cluster.addr(h))}/cert.pem"
        if "<Security>" not in xml or sec not in xml or '<NetworkInterface name="eth0"/>' not in xml:
            fail(f"{proc} on {h} runs without its host's Security section ({sec}) or eth0: {xml}")
        if h != "a" and os.path.exists(os.path.join(run[h], "security", "ca")):
            fail(f"host {h} received the CA keys: only its own identity should travel")
    phase("both actors on version 10")
    u0 = updates()
    traj0 = {h: last(h, ACTOR[h], "trajectories") for h in "bc"}
    wait_until(lambda: updates() >= u0 + 20 and all(last(h, ACTOR[h], "trajectories") > traj0[h] for h in "bc"), 60,
               "20 more updates while both actors publish")
    if all_running():
        fail(f"before the cut: {all_running()}")

    cluster.link("b", up=False)
    cut = time.time()
    # The learner's version at the cut is at most its update count in its first report after it:
    # b's actor may still apply a snapshot that arrived before the cut, but none newer.
    wait_until(lambda: record_after("a", "solver_learner", cut) is not None, 30, "a learner report after the cut")
    v_cut = record_after("a", "solver_learner", cut)["updates"]
    wait_until(lambda: time.time() >= cut + 10, 30, "the 10 s cut")
    during = [r["policy_version"] for r in records("b", ACTOR["b"]) if r.get("t", 0) >= cut]
    u_end = updates()
    problem = all_running()
    cluster.link("b", up=True)
    restored = time.time()
    if problem:
        fail(f"during b's cut: {problem}")
    if not during:
        fail("b's actor wrote no report during the cut")
    if max(during) > v_cut:
        fail(f"b's actor got parameters while its link was down: versions {sorted(set(during))}, the learner was at "
             f"{v_cut} when it was cut")
    if u_end <= v_cut + 10:
        fail(f"the learner hardly trained during b's cut ({v_cut} -> {u_end}): c's actor should feed it")

    # Plugged in again: b's actor rediscovers the (authenticated) learner, gets newer parameters
    # and its trajectories flow again.
    wait_until(lambda: last("b", ACTOR["b"], "policy_version") > u_end, 60,
               f"b's actor to receive a version newer than {u_end} after its link returned")
    back_s = time.time() - restored
    phase("b back")
    t_back, u_back = last("b", ACTOR["b"], "trajectories"), updates()
    wait_until(lambda: last("b", ACTOR["b"], "trajectories") > t_back and updates() > u_back + 10, 60,
               "b's actor to publish again and the learner to keep training")
    if all_running():
        fail(f"after the cut: {all_running()}")

    # stop.sh: every host, SIGTERM, exit 0, the learner's final checkpoint.
    phase("trained on")
    out = tool("stop.sh", NAME)
    phase("stopped")
    if out.count("stopped, exit 0") != 3 or "(SIGKILL after" in out:
        fail("stop.sh did not stop the learner and both actors with exit 0 (SIGTERM)")
    saved = re.findall(r"solver checkpoint at update (\d+) \(shutdown", read("a", "solver_learner.log"))
    ckpts = sorted(f for f in os.listdir(os.path.join(run["a"], "checkpoints", "solver")) if f.startswith("ckpt-"))
    if not saved or not ckpts or int(ckpts[-1][5:17]) != int(saved[-1]):
        fail(f"no final checkpoint: shutdown lines {saved}, files {ckpts}")
    bad = checkpoint_problem(os.path.join(run["a"], "checkpoints", "solver", ckpts[-1]))
    if bad:
        fail(f"the final checkpoint {ckpts[-1]} is corrupt: {bad}")
    try:
        rc = launcher.wait(timeout=30)
    except subprocess.TimeoutExpired:
        fail("launch.sh still follows 30 s after stop.sh")
    if rc != 0:
        fail(f"launch.sh exited {rc} after stop.sh")
    launcher = None
    phase("launch.sh ended")

    # collect.sh: b's and c's folders onto a, their processes' files linked into a's run folder.
    tool("collect.sh", NAME)
    for h in "bc":
        got = os.path.join(run["a"], "hosts", cluster.addr(h))
        for f in (f"{ACTOR[h]}.log", f"{ACTOR[h]}.metrics.jsonl", f"cyclonedds.{ACTOR[h]}.xml"):
            if not os.path.isfile(os.path.join(got, f)):
                fail(f"collect.sh did not bring {f} from {h}")
        if records("a", ACTOR[h]) != records(h, ACTOR[h]) or not os.path.islink(
                os.path.join(run["a"], f"{ACTOR[h]}.metrics.jsonl")):
            fail(f"a's run folder does not hold {h}'s {ACTOR[h]} metrics as written there")
    print(f"3 hosts over ssh with DDS Security: trained to update {saved[-1]}; b cut for 10 s, its actor on versions "
          f"{min(during)}..{max(during)} meanwhile while the learner went {v_cut} -> {u_end}; b back on a newer version "
          f"within {back_s:.1f} s; stop.sh: 3 processes exit 0, final checkpoint {ckpts[-1]}; collect.sh: b's and c's "
          f"files on a; at {', '.join(phases)}")
shutil.rmtree(root, ignore_errors=True)
print("PASS [launch]")
