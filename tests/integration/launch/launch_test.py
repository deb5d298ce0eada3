#!/usr/bin/env python3
"""Integration tests of deploy/launch.sh, stop.sh, scale.sh and collect.sh: real processes on
localhost over DDS, started through the launcher's keepers, each case in its own domain,
experiment and run root. Every wait is for a count (updates, steps, a log line, a pid);
timeouts only guard against hangs.

  launch_test.py BIN_DIR CASE      CASE: bad_hosts | stop | kill_each | scale | ssh | run_local

The ssh case runs the ssh path against a private sshd on a free localhost port (a test key and
host key in a temp folder, no system config touched; as root it makes the empty /run/sshd the
sshd service would) and exits 77 (skipped, with the reason) where no sshd can be started.
"""
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

BIN, CASE = os.path.abspath(sys.argv[1]), sys.argv[2]
REPO = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", ".."))
DEPLOY = os.path.join(REPO, "deploy")
TRIVIAL = os.path.join(REPO, "deploy", "experiments", "trivial_smoke.yaml")
SETTER = os.path.join(REPO, "tests", "integration", "setter", "alchemy_setter_test.yaml")
# Own domains: the solver system tests use 61..64, the DDS ones 101..110, the setter ones 121..123.
DOMAIN = {"bad_hosts": 141, "stop": 142, "kill_each": 143, "scale": 144, "ssh": 145, "run_local": 146}[CASE]
SKIP = 77
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from harness import checkpoint_problem, read_metrics  # noqa: E402


class Run:
    """One experiment launched with deploy/launch.sh --detach in its own run root."""

    def __init__(self, config, actors=2, sets=(), hosts=None, launch_dir=DEPLOY, root=None, env=None):
        self.config, self.launch_dir = config, launch_dir
        self.root = root or tempfile.mkdtemp(prefix=f"ssc_launch_{CASE}_")
        self.name = f"launch_it_{CASE}_{os.getpid()}"
        self.sets = [f"experiment.name={self.name}", f"transport.domain_id={DOMAIN}", "metrics.report_interval_s=1",
                     "transport.lease_s=2"] + list(sets)
        if root is None:
            self.sets.append(f"experiment.run_root={self.root}")
        self.run = os.path.join(self.root, self.name)
        self.actors, self.hosts = actors, hosts
        self.launched = False
        self.env = env  # for the tools, e.g. SSC_SSH

    def tool(self, script, *args, check=True, env=None):
        p = subprocess.run([os.path.join(self.launch_dir, script)] + list(args), capture_output=True, text=True,
                           env=env)
        out = p.stdout + p.stderr
        print(f"$ {script} {' '.join(args)}\n{out}", end="")
        if check and p.returncode != 0:
            self.fail(f"{script} exited {p.returncode}")
        return out

    def launch(self, *extra, detach=True, env=None, check=True):
        args = [self.config, "--actors", str(self.actors), "--bin", BIN, "--grace", "10"]
        if self.hosts:
            args += ["--hosts", self.hosts]
        for kv in self.sets:
            args += ["--set", kv]
        args += list(extra)
        if detach:
            args.append("--detach")
        self.launched = True
        return self.tool("launch.sh", *args, env=env, check=check)

    def stop(self, env=None):
        return self.tool("stop.sh", self.run, env=env)

    def status(self):
        """{process: (state, pid, exit, restarts)} from this host's pid files."""
        out = subprocess.run([os.path.join(DEPLOY, "lib", "host.sh"), "status", self.run, "localhost"], capture_output=True,
                             text=True, check=True).stdout
        return {f[0]: (f[1], f[2], f[3], int(f[4])) for f in (l.split() for l in out.splitlines())}

    def pid(self, proc):
        with open(os.path.join(self.run, "pids", "localhost", f"{proc}.pid")) as fh:
            return int(fh.read())

    def records(self, process="solver_learner", run=None):
        return read_metrics(os.path.join(run or self.run, f"{process}.metrics.jsonl"))

    def latest(self, key="updates", process="solver_learner"):
        return max((r.get(key, 0) for r in self.records(process)), default=0)

    def read(self, name, run=None):
        path = os.path.join(run or self.run, name)
        return open(path, errors="replace").read() if os.path.exists(path) else ""

    def checkpoints(self, model):
        d = os.path.join(self.run, "checkpoints", model)
        return sorted(os.path.join(d, f) for f in os.listdir(d) if re.fullmatch(r"ckpt-\d{12}\.ssc", f)) \
            if os.path.isdir(d) else []

    def wait_until(self, pred, timeout, what):
        t0 = time.time()
        while time.time() - t0 < timeout:
            if pred():
                return
            time.sleep(0.3)
        self.fail(f"timed out after {timeout} s waiting for {what}")

    def fail(self, msg):
        print(f"FAIL [{CASE}]: {msg}", file=sys.stderr)
        if self.launched:
            subprocess.run([os.path.join(self.launch_dir, "stop.sh"), self.run, "--grace", "3"], capture_output=True,
                           env=self.env)
        for d in [self.run] + [os.path.join(self.run, "hosts", h) for h in
                               (os.listdir(os.path.join(self.run, "hosts")) if os.path.isdir(os.path.join(self.run, "hosts")) else [])]:
            for f in sorted(os.listdir(d)) if os.path.isdir(d) else []:
                if f.endswith(".log") or f.endswith(".stderr"):
                    print(f"--- {f} (tail)", file=sys.stderr)
                    print("".join(self.read(f, d).splitlines(True)[-12:]), file=sys.stderr)
        print(f"run folder kept: {self.run}", file=sys.stderr)
        sys.exit(1)

    def passed(self):
        print(f"PASS [{CASE}]")
        shutil.rmtree(self.root, ignore_errors=True)


def check_checkpoints(r, models):
    n = 0
    for model in models:
        files = r.checkpoints(model)
        if not files:
            r.fail(f"no {model} checkpoint in {r.run}/checkpoints/{model}")
        for f in files:
            problem = checkpoint_problem(f)
            if problem:
                r.fail(f"corrupt checkpoint {f}: {problem}")
        n += len(files)
    if "solver" in models and os.path.exists(os.path.join(BIN, "solver_eval")):
        # Every solver checkpoint loads into the model (solver_eval restores each one).
        p = subprocess.run([os.path.join(BIN, "solver_eval"), "--config", r.config] + sum([["--set", kv] for kv in r.sets], [])
                           + ["--episodes", "4"] + r.checkpoints("solver"), capture_output=True, text=True)
        if p.returncode != 0:
            r.fail(f"solver_eval could not load the solver checkpoints: {p.stderr.strip()[-300:]}")
    return n


def rejected_total(records):
    return max((sum(rec.get("rejected", {}).values()) for rec in records), default=0)


def case_bad_hosts():
    # A bad hosts-file line fails before anything starts, with one line naming file:line.
    r = Run(TRIVIAL)
    cases = {
        "10.0.0.1 learners\n10.0.0.2 actors=x\n": (2, "actors=N needs N in 0..64"),
        "# comment\n\n10.0.0.1\n10.0.0.2 ractors\n": (4, "unknown field 'ractors'"),
        "10.0.0.1 learners\n10.0.0.2 learners\n": (2, "a second learners host (the first is on line 1)"),
        "10.0.0.1\n10.0.0.1 actors=2\n": (2, "host '10.0.0.1' is listed twice (first on line 1)"),
        "10.0.0.1 dir=relative/path\n": (1, "dir= needs an absolute path"),
        "bad<host>\n": (1, "is not a host address"),
    }
    for k, (text, (line, msg)) in enumerate(cases.items()):
        path = os.path.join(r.root, f"hosts_{k}")
        with open(path, "w") as fh:
            fh.write(text)
        p = subprocess.run([os.path.join(DEPLOY, "launch.sh"), TRIVIAL, "--hosts", path, "--bin", BIN],
                           capture_output=True, text=True)
        err = p.stderr.strip()
        if p.returncode != 2 or len(err.splitlines()) != 1 or f"{path}:{line}: " not in err or msg not in err:
            r.fail(f"hosts file {text!r}: exit {p.returncode}, stderr {err!r}; expected exit 2 and one line "
                   f"with '{path}:{line}: ... {msg}'")
        if os.path.exists(os.path.join(r.root, r.name)) or p.stdout:
            r.fail(f"hosts file {text!r}: something ran or was written before the error")
    print(f"{len(cases)} bad hosts files refused, each with one line naming file:line")
    r.passed()


def case_stop():
    # A learner killed before its first checkpoint starts fresh, saying so; stop.sh stops
    # every process with SIGTERM (none killed), each learner's final checkpoint is whole and
    # loads: launch --resume continues from it.
    r = Run(SETTER, sets=["learner.max_updates=0", "learner.checkpoint_interval_s=1000", "learner.checkpoint_every_updates=0",
                          "setter.checkpoint_interval_s=1000"])
    r.launch()
    r.wait_until(lambda: r.latest() >= 20, 120, "20 solver updates")
    if r.checkpoints("solver"):
        r.fail("a solver checkpoint before the kill: the fresh-start path is not tested")
    first = r.pid("solver_learner")
    log_at = len(r.read("solver_learner.log"))
    os.kill(first, signal.SIGKILL)
    r.wait_until(lambda: "restarting fresh" in r.read("solver_learner.log")[log_at:], 30, "the keeper's fresh-start line")
    line = [l for l in r.read("solver_learner.log")[log_at:].splitlines() if "launcher]" in l][0]
    if "SIGKILL" not in line or "before its first checkpoint" not in line:
        r.fail(f"unclear restart line: {line}")
    r.wait_until(lambda: os.path.exists(os.path.join(r.run, "pids", "localhost", "solver_learner.pid")) and r.pid("solver_learner") != first,
                 30, "the restarted solver_learner")
    r.wait_until(lambda: "update " in r.read("solver_learner.log")[log_at + len(line):], 120, "the fresh learner's updates")
    if "resumed from checkpoint" in r.read("solver_learner.log")[log_at:]:
        r.fail("the learner resumed although it had no checkpoint")
    out = r.stop()
    if "(SIGKILL after" in out:
        r.fail("stop.sh had to SIGKILL a process")
    st = r.status()
    if sorted(st) != ["actor_0", "actor_1", "setter_learner", "solver_learner"] or any(
            s[0] != "stopped" or s[2] != "0" for s in st.values()):
        r.fail(f"after stop.sh: {st}")
    solver_log, setter_log = r.read("solver_learner.log"), r.read("setter_learner.log")
    saved = [int(m) for m in re.findall(r"solver checkpoint at update (\d+) \(shutdown", solver_log)]
    setter_saved = [int(m) for m in re.findall(r"setter checkpoint at update (\d+) \(shutdown", setter_log)]
    if not saved or not setter_saved:
        r.fail(f"no shutdown checkpoint line (solver {saved}, setter {setter_saved})")
    n = check_checkpoints(r, ["solver", "setter"])
    # The final checkpoints load: --resume continues from them and runs to a budget.
    at = (len(r.read("solver_learner.log")), len(r.read("setter_learner.log")))
    target = saved[-1] + 10
    r.sets = [s for s in r.sets if not s.startswith("learner.max_updates")] + [f"learner.max_updates={target}"]
    r.launch("--resume", detach=False)
    if f"resumed from checkpoint: update {saved[-1]}," not in r.read("solver_learner.log")[at[0]:]:
        r.fail(f"the resumed solver learner did not load update {saved[-1]}")
    if f"resumed from checkpoint: step {setter_saved[-1]}" not in r.read("setter_learner.log")[at[1]:]:
        r.fail(f"the resumed setter learner did not load step {setter_saved[-1]}")
    final = [x for x in r.records() if x.get("final")]
    if not final or final[-1]["version"] != target:
        r.fail(f"resumed run's final record {final[-1] if final else None}, expected version {target}")
    print(f"fresh restart after a kill before any checkpoint; stop.sh: every process exit 0; {n} checkpoints whole; "
          f"resumed from solver update {saved[-1]} to {target} and setter step {setter_saved[-1]}")
    r.passed()


def case_kill_each():
    # SIGKILL an actor, the solver learner and the setter learner in turn: each is restarted
    # by its keeper (a learner from its newest checkpoint, its version counter continuing),
    # training continues, no checkpoint is corrupt, no sample is rejected, and a learner loses
    # only the updates since its last checkpoint.
    r = Run(SETTER, sets=["learner.max_updates=0", "learner.checkpoint_every_updates=20", "learner.checkpoint_interval_s=1000",
                          "setter.checkpoint_interval_s=1"])
    r.launch()
    r.wait_until(lambda: r.latest() >= 40 and r.latest("updates", "setter_learner") >= 5, 180, "40 solver updates and 5 setter steps")
    if rejected_total(r.records()) or rejected_total(r.records("setter_learner")):
        r.fail("samples rejected before any kill")
    results = []

    # An actor: a new pid, the newest parameters, and its samples accepted (a new run id).
    old = r.pid("actor_1")
    log_at = len(r.read("actor_1.log"))
    os.kill(old, signal.SIGKILL)
    at_kill = r.latest()
    r.wait_until(lambda: r.pid("actor_1") != old, 30, "actor_1 to be restarted")
    r.wait_until(lambda: "received solver parameters version" in r.read("actor_1.log")[log_at:], 60,
                 "the restarted actor to receive parameters")
    got = int(re.search(r"received solver parameters version (\d+)", r.read("actor_1.log")[log_at:]).group(1))
    if got < at_kill:
        r.fail(f"restarted actor got version {got}, older than the learner's {at_kill} at the kill")
    r.wait_until(lambda: r.latest() >= at_kill + 40, 120, "training to continue after the actor's restart")
    results.append(f"actor_1 killed at update {at_kill}, restarted with version {got}")

    # Each learner: restarted with --resume from the newest checkpoint at the kill.
    for proc, model, unit, key in (("solver_learner", "solver", "update", "updates"),
                                   ("setter_learner", "setter", "step", "updates")):
        old = r.pid(proc)
        log_at = len(r.read(f"{proc}.log"))
        os.kill(old, signal.SIGKILL)
        at_kill = r.latest(key, proc)
        newest = int(os.path.basename(r.checkpoints(model)[-1])[5:17])
        r.wait_until(lambda: f"resumed from checkpoint: {unit} " in r.read(f"{proc}.log")[log_at:], 60, f"{proc} to resume")
        text = r.read(f"{proc}.log")[log_at:]
        keeper = [l for l in text.splitlines() if "launcher]" in l]
        if not keeper or "SIGKILL" not in keeper[0] or "from its last checkpoint" not in keeper[0]:
            r.fail(f"{proc}: no keeper line naming the kill and the checkpoint: {keeper}")
        resumed = int(re.search(rf"resumed from checkpoint: {unit} (\d+)", text).group(1))
        if resumed != newest:
            r.fail(f"{proc} resumed from {unit} {resumed}, the newest checkpoint at the kill was {newest}")
        # The version counter continues: the new run's records start at the checkpoint.
        t_restart = time.time()
        r.wait_until(lambda: any(x.get(key, 0) >= resumed + 10 and x["t"] >= t_restart - 1 for x in r.records(proc)), 180,
                     f"{proc} to continue from {unit} {resumed}")
        after = [x for x in r.records(proc) if x["t"] >= t_restart - 1]
        if min(x.get(key, 0) for x in after) < resumed:
            r.fail(f"{proc} restarted below its checkpoint: {min(x.get(key, 0) for x in after)} < {resumed}")
        # What the kill lost: the updates since that checkpoint (at most the 20 between the
        # solver's checkpoints; the setter's are 1 s apart).
        results.append(f"{proc} killed after {unit} {max(at_kill, newest)} (last record), resumed from its newest "
                       f"checkpoint {resumed}")
    r.wait_until(lambda: r.latest() >= resumed_solver(r) + 20, 120, "solver updates after the setter's restart")

    st = r.status()
    restarts = {p: s[3] for p, s in st.items()}
    if restarts != {"actor_0": 0, "actor_1": 1, "setter_learner": 1, "solver_learner": 1} or any(
            s[0] != "running" for s in st.values()):
        r.fail(f"processes after the kills: {st}")
    r.stop()
    n = check_checkpoints(r, ["solver", "setter"])
    rejected = {p: rejected_total(r.records(p)) for p in ("solver_learner", "setter_learner", "actor_0", "actor_1")}
    if any(rejected.values()):
        r.fail(f"samples rejected after the kills: {rejected}")
    dropped = {p: max((x.get("dropped_trajectories", 0) for x in r.records(p)), default=0) for p in ("actor_0", "actor_1")}
    print("; ".join(results) + f"; {n} checkpoints whole; rejected {rejected}; actors' dropped trajectories {dropped}")
    r.passed()


def resumed_solver(r):
    m = re.findall(r"resumed from checkpoint: update (\d+)", r.read("solver_learner.log"))
    return int(m[-1]) if m else 0


def monitor_rows(r):
    """deploy/monitor.sh NAME --once: {(role, id): row} of its fixed columns."""
    sets = sum([["--set", kv] for kv in r.sets], [])
    p = subprocess.run([os.path.join(DEPLOY, "monitor.sh"), r.name, "--config", r.config, "--once"] + sets,
                       capture_output=True, text=True, env=dict(os.environ, SSC_BIN=BIN), timeout=60)
    print(p.stdout, end="")
    if p.returncode != 0:
        r.fail(f"monitor.sh exited {p.returncode}: {p.stderr}")
    lines = p.stdout.splitlines()
    head = next(i for i, l in enumerate(lines) if l.startswith("ROLE "))
    names = lines[head].split()
    rows = {}
    for line in lines[head + 1:]:
        if not line.strip():
            break
        row = dict(zip(names, line.split(None, len(names) - 1)))
        rows[(row["ROLE"], int(row["ID"]))] = row
    return rows


def case_scale():
    # scale.sh +2 starts actor_2 and actor_3, which get the newest parameters; -2 stops them
    # (exit 0, not restarted) while training goes on with the first two.
    r = Run(TRIVIAL, sets=["learner.max_updates=0"])
    r.launch()
    r.wait_until(lambda: r.latest() >= 20, 120, "20 updates")
    out = r.tool("scale.sh", r.run, "+2")
    if "actor_2 pid" not in out or "actor_3 pid" not in out:
        r.fail("scale +2 did not report actor_2 and actor_3")
    for a in ("actor_2", "actor_3"):
        r.wait_until(lambda: "received solver parameters version" in r.read(f"{a}.log"), 60, f"{a} to receive parameters")
    r.wait_until(lambda: all(r.latest("trajectories", a) > 0 for a in ("actor_2", "actor_3")), 60, "the new actors' trajectories")
    st = r.status()
    if sorted(st) != ["actor_0", "actor_1", "actor_2", "actor_3", "solver_learner"] or any(s[0] != "running" for s in st.values()):
        r.fail(f"after scale +2 (from the pid files): {st}")
    # The monitor, from the status heartbeats: every process with its role, host and pid.
    rows = monitor_rows(r)
    want = {("solver_learner", 0): "solver_learner"} | {("actor", i): f"actor_{i}" for i in range(4)}
    if set(rows) != set(want) or any(rows[k]["STATE"] != "running" or rows[k]["HOST"] != socket.gethostname() or
                                     int(rows[k]["PID"]) != r.pid(proc) for k, proc in want.items()):
        r.fail(f"monitor.sh after scale +2: {rows}")
    r.tool("scale.sh", r.run, "-2")
    at = r.latest()
    r.wait_until(lambda: r.latest() >= at + 40, 120, "training to continue after scale -2")
    st = r.status()
    want = {"actor_0": "running", "actor_1": "running", "actor_2": "stopped", "actor_3": "stopped", "solver_learner": "running"}
    if {p: s[0] for p, s in st.items()} != want or st["actor_2"][2] != "0" or st["actor_3"][2] != "0" or any(
            s[3] for s in st.values()):
        r.fail(f"after scale -2: {st}, expected {want}, exit 0 and no restart")
    # The stopped actors stay in the monitor's table (stopped at their clean exit, never dropped).
    rows = monitor_rows(r)
    if len(rows) != 5 or any(rows[("actor", i)]["STATE"] not in ("stopped", "lost") for i in (2, 3)) or any(
            rows[k]["STATE"] != "running" for k in (("actor", 0), ("actor", 1), ("solver_learner", 0))):
        r.fail(f"monitor.sh after scale -2: {rows}")
    out = r.tool("scale.sh", r.run, "-2", check=False)
    if "would leave none" not in out:
        r.fail("scale -2 with 2 live actors was not refused")
    r.stop()
    print(f"scale +2: actor_2, actor_3 joined and published; -2: both stopped with exit 0, training went on to update {r.latest()}")
    r.passed()


def case_run_local():
    # deploy/run_local.sh (the README's main job) is launch.sh on this machine plus the plots:
    # it runs to learner.max_updates, stops the actors, exits 0 and leaves the learning curve.
    r = Run(TRIVIAL, sets=["learner.max_updates=100"])
    args = [os.path.join(DEPLOY, "run_local.sh"), TRIVIAL, "--actors", "2"] + sum([["--set", kv] for kv in r.sets], [])
    r.launched = True
    p = subprocess.run(args, capture_output=True, text=True, env=dict(os.environ, SSC_BIN=BIN), timeout=300)
    print(p.stdout[-1500:] + p.stderr[-1500:])
    if p.returncode != 0:
        r.fail(f"run_local.sh exited {p.returncode}")
    if "update 100 " not in p.stdout or "solver_learner exited (exit 0)" not in p.stdout:
        r.fail("run_local.sh did not show the learner's progress to update 100 and its end")
    if not os.path.exists(os.path.join(r.run, "learning_curve.png")):
        r.fail("no learning_curve.png")
    st = r.status()
    if sorted(st) != ["actor_0", "actor_1", "solver_learner"] or st["solver_learner"][0] != "exited" or any(
            s[2] != "0" for s in st.values()):
        r.fail(f"after run_local.sh: {st}")
    print("run_local.sh: 100 updates, every process exit 0, learning_curve.png written")
    r.passed()


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def case_ssh():
    # Two "hosts" on this machine, each its own repository folder (symlinks to this deploy/):
    # host A, reached directly, runs the learners; host B, reached over ssh to a private sshd,
    # runs the actors. launch, scale, stop and collect go through the ssh path.
    sshd, keygen = shutil.which("sshd") or "/usr/sbin/sshd", shutil.which("ssh-keygen")
    if not os.path.exists(sshd) or not keygen or not shutil.which("ssh"):
        print("SKIP [ssh]: no sshd / ssh / ssh-keygen (deploy/install_deps.sh installs openssh-server)")
        sys.exit(SKIP)
    if os.geteuid() == 0 and not os.path.isdir("/run/sshd"):
        # The privilege-separation folder the sshd service makes when it starts (a container
        # where it never ran has none); empty, on the /run tmpfs.
        os.makedirs("/run/sshd", mode=0o755, exist_ok=True)
    root = tempfile.mkdtemp(prefix="ssc_launch_ssh_")
    keys = os.path.join(root, "keys")
    os.makedirs(keys)
    for k in ("host", "user"):
        subprocess.run([keygen, "-q", "-t", "ed25519", "-N", "", "-f", os.path.join(keys, k)], check=True)
    shutil.copy(os.path.join(keys, "user.pub"), os.path.join(keys, "authorized_keys"))
    os.chmod(os.path.join(keys, "authorized_keys"), 0o600)
    port = free_port()
    user = os.environ.get("USER") or subprocess.run(["id", "-un"], capture_output=True, text=True).stdout.strip()
    conf = os.path.join(keys, "sshd_config")
    with open(conf, "w") as fh:
        fh.write(f"Port {port}\nListenAddress 127.0.0.1\nHostKey {keys}/host\nAuthorizedKeysFile {keys}/authorized_keys\n"
                 f"PidFile {keys}/sshd.pid\nStrictModes no\nPasswordAuthentication no\nKbdInteractiveAuthentication no\n"
                 "PermitRootLogin prohibit-password\nUsePAM no\n")
    log = open(os.path.join(keys, "sshd.log"), "w")
    daemon = subprocess.Popen([sshd, "-D", "-e", "-f", conf], stdout=log, stderr=subprocess.STDOUT)
    ssh = (f"ssh -i {keys}/user -p {port} -o StrictHostKeyChecking=no -o UserKnownHostsFile={keys}/known_hosts "
           "-o LogLevel=ERROR -o ConnectTimeout=5")
    env = dict(os.environ, SSC_SSH=ssh)
    t0 = time.time()
    while time.time() - t0 < 10:
        ok = subprocess.run(ssh.split() + ["-o", "BatchMode=yes", f"{user}@127.0.0.1", "true"], capture_output=True).returncode == 0
        if ok or daemon.poll() is not None:
            break
        time.sleep(0.2)
    if not ok:
        daemon.kill()
        print(f"SKIP [ssh]: a private sshd on port {port} could not be reached: {open(os.path.join(keys, 'sshd.log')).read()[-300:]}")
        shutil.rmtree(root, ignore_errors=True)
        sys.exit(SKIP)
    try:
        a, b = os.path.join(root, "hostA"), os.path.join(root, "hostB")
        for d in (a, b):
            os.makedirs(d)
            os.symlink(DEPLOY, os.path.join(d, "deploy"))
        hosts = os.path.join(root, "hosts")
        with open(hosts, "w") as fh:
            fh.write(f"# learners here, actors over ssh\nlocalhost learners\n127.0.0.1 actors=1 ssh={user}@127.0.0.1 dir={b}\n")
        r = Run(TRIVIAL, actors=0, sets=["learner.max_updates=0", "experiment.run_root=runs"], hosts=hosts,
                launch_dir=os.path.join(a, "deploy"), root=root, env=env)
        r.run = os.path.join(a, "runs", r.name)
        remote_run = os.path.join(b, "runs", r.name)
        out = r.launch(env=env)
        if "ssh " + user + "@127.0.0.1" not in out or "actor_0 pid" not in out:
            r.fail("launch did not start actor_0 over ssh")
        if os.path.exists(os.path.join(r.run, "actor_0.log")) or not os.path.exists(os.path.join(remote_run, "launch", "config.yaml")):
            r.fail("actor_0 did not run in host B's folder with the copied config")
        peers = open(os.path.join(remote_run, "launch", "peers")).read().split()
        if peers != ["localhost", "127.0.0.1"]:
            r.fail(f"host B's peers file holds {peers}")
        r.wait_until(lambda: "received solver parameters version" in r.read("actor_0.log", remote_run), 60,
                     "the ssh host's actor to receive parameters")
        r.wait_until(lambda: r.latest() >= 30, 120, "30 updates from the ssh host's actor")
        xml = r.read("cyclonedds.actor_0.xml", remote_run)
        if '<Peer address="localhost"/><Peer address="127.0.0.1"/>' not in xml or xml != r.read("launch/cyclonedds.127.0.0.1.xml", remote_run):
            r.fail(f"host B's Cyclone XML does not list the peers, or differs from launch's: {xml}")
        out = r.tool("scale.sh", r.run, "+1", env=env)
        if "actor_1 pid" not in out or "127.0.0.1 (ssh" not in out:
            r.fail("scale +1 did not add actor_1 on the ssh host")
        r.wait_until(lambda: any(x.get("trajectories", 0) > 0 for x in r.records("actor_1", remote_run)), 60, "actor_1 on the ssh host to publish")
        out = r.stop(env=env)
        if out.count("stopped, exit 0") != 3:
            r.fail("stop.sh over ssh did not stop the 3 processes with exit 0")
        out = r.tool("collect.sh", r.run, env=env)
        got = os.path.join(r.run, "hosts", "127.0.0.1")
        for f in ("actor_0.log", "actor_1.metrics.jsonl", "config.actor_0.txt"):
            if not os.path.exists(os.path.join(got, f)):
                r.fail(f"collect.sh did not bring {f} from the ssh host")
        if not os.path.islink(os.path.join(r.run, "actor_0.metrics.jsonl")) or not r.records("actor_0"):
            r.fail("collect.sh did not link the ssh host's actor metrics into the run folder")
        print(f"learners here and actors over ssh (port {port}): launch, scale +1, stop and collect through ssh; "
              f"{r.latest()} updates")
        r.passed()
    finally:
        daemon.terminate()
        daemon.wait()


{"bad_hosts": case_bad_hosts, "stop": case_stop, "kill_each": case_kill_each, "scale": case_scale, "ssh": case_ssh,
 "run_local": case_run_local}[CASE]()
