#!/usr/bin/env python3
"""Integration tests of deploy/monitor.sh and of one learner per role and experiment: real
solver_learner, setter_learner and actor processes over DDS on localhost, each case in its own
experiment (partition), domain and run root. Every wait is for a state the monitor or a log
shows; timeouts only guard against hangs.

  monitor_test.py BIN_DIR CONFIG CASE      CASE: table | simultaneous

table: monitor.sh --once lists every process (role, host, pid) of a run with a setter and two
  actors; an actor killed with SIGKILL shows as lost (to a monitor started after the kill); a
  second solver_learner exits non-zero naming the first; after SIGKILL of the learner a new one
  starts and the monitor shows it live.
simultaneous: two solver_learners started at the same moment: exactly one runs, the other exits
  non-zero naming it.
"""
import json
import os
import signal
import socket
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from harness import Harness  # noqa: E402

BIN, CONFIG, CASE = sys.argv[1], sys.argv[2], sys.argv[3]
# Own domains: dds 101..110, solver 61..64, setter 121..123, benchmarks 70.. and 110.., 150.
H = Harness(BIN, CONFIG, CASE, {"table": 181, "simultaneous": 182}[CASE], "monitor")
procs, fail, start, read_log, wait_until = H.procs, H.fail, H.start, H.read_log, H.wait_until
MONITOR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "deploy", "monitor.sh")
HOST = socket.gethostname()
# A short heartbeat keeps the test quick; nothing below depends on its length.
SETS = ["status.heartbeat_s=0.5", "actor.goal_source=setter"]


def start_proc(exe, args=(), extra=()):
    """Starts a process; returns it and the file its stdout/stderr go to."""
    out = os.path.join(H.root, f"{H.name}_{exe}_{len(procs)}.stderr")
    return start(exe, list(args), SETS + list(extra)), out


def monitor(*flags):
    sets = H.common_sets(SETS)
    r = subprocess.run([MONITOR, H.name, "--config", CONFIG, "--once"] + list(flags) + sets,
                       env=dict(os.environ, SSC_BIN=BIN), capture_output=True, text=True, timeout=60)
    if r.returncode != 0:
        fail(f"monitor.sh exited with {r.returncode}: {r.stderr.strip()}")
    return r.stdout


def table():
    """The rows of monitor.sh --once: dicts of the fixed columns (the last error is the rest)."""
    text = monitor()
    lines = text.splitlines()
    heads = [i for i, l in enumerate(lines) if l.startswith("ROLE ")]
    if not heads or not lines[0].startswith(f"experiment {H.name} "):
        fail(f"monitor output without its header:\n{text}")
    names = lines[heads[0]].split()
    rows = []
    for line in lines[heads[0] + 1:]:
        if not line.strip():
            break
        f = line.split(None, len(names) - 1)
        if len(f) != len(names):
            fail(f"monitor row with {len(f)} fields, {len(names)} columns: '{line}'")
        rows.append(dict(zip(names, f)))
    return rows, text


def row_of(rows, role, ident=0, pid=None):
    for r in rows:
        if r["ROLE"] == role and r["ID"] == str(ident) and (pid is None or r["PID"] == str(pid)):
            return r
    return None


def wait_for_table(pred, timeout, what):
    """Runs monitor.sh --once until pred(rows) holds; returns the rows and the text."""
    t0 = time.time()
    while True:
        rows, text = table()
        if pred(rows):
            return rows, text
        if time.time() - t0 > timeout:
            fail(f"timed out after {timeout} s waiting for the monitor to show {what}; last table:\n{text}")
        for p in procs:
            if p.poll() not in (None, 0):
                fail(f"{p.args[0]} exited with {p.returncode} while waiting for {what}")


def expect_refused(p, out, first_pid, what):
    """A second learner: exits non-zero with one line naming the running one (host and pid)."""
    try:
        p.wait(timeout=60)
    except subprocess.TimeoutExpired:
        fail(f"the second solver_learner ({what}) still runs 60 s after it started")
    procs.remove(p)
    msg = open(out).read().strip()
    if p.returncode == 0:
        fail(f"the second solver_learner ({what}) exited 0: {msg}")
    if f"host {HOST}, pid {first_pid}" not in msg:
        fail(f"the second solver_learner's error does not name host {HOST}, pid {first_pid}: {msg}")
    print(f"refused ({what}): {msg.splitlines()[-1]}")


def case_table():
    learner, _ = start_proc("solver_learner", [], ["learner.max_updates=0"])
    setter, _ = start_proc("setter_learner", [], ["setter.max_updates=0"])
    actors = [start_proc("actor", ["--id", str(i)])[0] for i in range(2)]
    want = {("solver_learner", 0): learner, ("setter_learner", 0): setter, ("actor", 0): actors[0],
            ("actor", 1): actors[1]}

    def all_running(rows):
        return all((r := row_of(rows, role, i, p.pid)) and r["STATE"] == "running" and r["HOST"] == HOST
                   for (role, i), p in want.items())

    rows, text = wait_for_table(all_running, 120, "every process running")
    if len(rows) != 4:
        fail(f"expected 4 processes, the monitor lists {len(rows)}:\n{text}")
    print(text)
    # Training figures reach the table: the solver learner's version and frames/s, the actors'.
    rows, text = wait_for_table(lambda rows: all(row_of(rows, r)["VERSION"] not in ("-", "0") for r in
                                                 ("solver_learner", "setter_learner")) and
                                row_of(rows, "solver_learner")["FPS"] != "-", 120, "learner versions and frames/s")
    j = json.loads(monitor("--json"))
    if len(j["processes"]) != 4 or not all(p["live"] for p in j["processes"]):
        fail(f"--json does not list 4 live processes: {j}")

    # SIGKILL actor 1: a monitor started after the kill shows it as lost (from the others'
    # heartbeats), the others live.
    victim = actors[1]
    victim.send_signal(signal.SIGKILL)
    victim.wait()
    procs.remove(victim)
    rows, text = wait_for_table(lambda rows: (r := row_of(rows, "actor", 1, victim.pid)) and r["STATE"] == "lost",
                                60, "the killed actor as lost")
    for (role, i), p in want.items():
        if p is not victim and row_of(rows, role, i, p.pid)["STATE"] != "running":
            fail(f"{role} {i} is not running after the actor's kill:\n{text}")
    print(text)

    # A second solver_learner into the running experiment.
    log_before = read_log("solver_learner")
    second, out = start_proc("solver_learner", [], ["learner.max_updates=0"])
    expect_refused(second, out, learner.pid, "into a running experiment")
    if learner.poll() is not None:
        fail("the running solver_learner exited when a second one was refused")
    if read_log("solver_learner")[:len(log_before)] != log_before or "solver_learner run" in read_log(
            "solver_learner")[len(log_before):]:
        fail("the refused solver_learner wrote to the running one's log")

    # SIGKILL the learner and start a new one at once: the dead one's heartbeats do not block it.
    learner.send_signal(signal.SIGKILL)
    learner.wait()
    procs.remove(learner)
    log_before = read_log("solver_learner")
    new, _ = start_proc("solver_learner", [], ["learner.max_updates=0"])
    wait_until(lambda: "the only solver_learner of experiment" in read_log("solver_learner")[len(log_before):], 60,
               "the new solver_learner to start")
    rows, text = wait_for_table(lambda rows: (r := row_of(rows, "solver_learner", 0, new.pid)) and
                                r["STATE"] == "running", 60, "the new solver_learner running")
    if any(r["ROLE"] == "solver_learner" and r["PID"] == str(learner.pid) for r in rows):
        fail(f"the killed solver_learner is still listed beside its replacement:\n{text}")
    j = json.loads(monitor("--json"))
    restarts = [p["restarts"] for p in j["processes"] if p["role"] == "solver_learner" and p["pid"] == new.pid]
    print(text)
    print(f"new solver_learner pid {new.pid}, restarts {restarts}")
    H.stop_all(signal.SIGTERM, 10.0, require_zero=True)


def case_simultaneous():
    a, out_a = start_proc("solver_learner", [], ["learner.max_updates=0"])
    b, out_b = start_proc("solver_learner", [], ["learner.max_updates=0"])
    t0 = time.time()
    while a.poll() is None and b.poll() is None:
        if time.time() - t0 > 60:
            fail("two solver_learners started at once both still run after 60 s")
        time.sleep(0.2)
    loser, out, winner = (a, out_a, b) if a.poll() is not None else (b, out_b, a)
    expect_refused(loser, out, winner.pid, "started at the same time")
    wait_until(lambda: "the only solver_learner of experiment" in read_log("solver_learner"), 60,
               "the winner to start")
    if winner.poll() is not None:
        fail(f"the winning solver_learner exited with {winner.returncode}")
    rows, text = wait_for_table(lambda rows: (r := row_of(rows, "solver_learner", 0, winner.pid)) and
                                r["STATE"] == "running", 60, "the winner running")
    if len([r for r in rows if r["ROLE"] == "solver_learner"]) != 1:
        fail(f"the monitor lists the refused solver_learner:\n{text}")
    H.stop_all(signal.SIGTERM, 10.0, require_zero=True)


{"table": case_table, "simultaneous": case_simultaneous}[CASE]()
H.passed()
