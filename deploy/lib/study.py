#!/usr/bin/python3
"""deploy/reproduce.sh: one of the paper's studies, run, evaluated, tabulated, plotted and written up.

A study is a folder deploy/experiments/STUDY/ with a study.yaml (its question, its groups of
conditions, the comparisons the page reports and the paper's orderings it checks), one config per
condition and its page RESULTS.md. A condition's config is a full experiment config, or a few keys
over another config named by a top-level `extends: PATH` (relative to the file; every key of the
file replaces the base's, maps merge key by key): the alchemy studies all extend
deploy/experiments/alchemy.yaml, the one place their alchemy settings live. The composed config of
every run is written into its run directory (study.config.yaml), so a run can be started again by
hand with deploy/run_local.sh. A config's top-level `study:` map (frames, frames_per_minute) is
read here and removed: the run's budget in env steps, and the rate that turns --budget-minutes
into env steps (the same for every condition of a group); a group in study.yaml may set them too.

Every condition runs on seeds 1..N (the oracle twice: its second run is the noise floor; tuning
runs take --first-seed above the reported seeds, into their own --runs folder), seed by seed, so a
study stopped early holds whole pairs. One run: solver_learner (+ setter_learner unless
the goal source is a fixed one) + --actors actors over DDS on this machine, to the group's budget
in env steps (--budget-minutes times the group's frames_per_minute, the same for every condition),
a solver checkpoint at each of `checkpoints` equal steps, each evaluated by solver_eval on the
group's eval distribution. Its record (the curriculum bench's run format) is result.json in the run
directory; eval.metrics.jsonl holds the eval curve as metrics lines, what the figure is drawn from.

Resuming: a run whose result.json carries the same fingerprint (composed config, overrides, budget,
checkpoints, eval episodes and distribution) is reused; one stopped part-way is continued from its
newest checkpoint (the learners' --resume); a run of another fingerprint is moved aside to
RUN.earlier-<UTC time> and run again. So running a study twice redoes nothing, and changing a
condition's config redoes exactly its runs.

Sharing: the alchemy studies repeat conditions (the oracle is in every group; the setter with
V+F+C, conditioned on the ResNet, is losses' vfc, conditioning's resnet, stability's paper and
goal_gan's setter). A run about to start first looks for a finished run of another study in a
folder beside this study's (runs/study-*/) with the same content: the same composed process
config but for experiment.name and transport.domain_id, the same overrides, seed, run number
(an oracle's second run is shared only with another second run, so the noise floor stays two
independent runs), budget, checkpoints and evaluation. When one exists its record and eval curve
are copied in (result.json names it as `reused_from`, the run that trained) instead of training
again, and the page says how many runs it shares. A run recorded before this rule carries no
content fingerprint until its own study is run again (--report-only is enough). A study never
takes a donor whose training run lies in its own folder, and never gives one donor to two of its
runs. --no-reuse turns this off.
"""
import argparse
import copy
import datetime
import glob
import hashlib
import json
import math
import os
import platform
import resource
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(REPO, "tests", "bench"))
sys.path.insert(0, os.path.join(REPO, "tests", "bench", "curriculum"))
import children  # noqa: E402
from children import stop_on_signals, track  # noqa: E402
import paired_stats as ps  # noqa: E402

EXPERIMENTS = os.path.join(REPO, "deploy", "experiments")
# Goal sources that need no learner of their own: every other one (the setter, Goal GAN) is
# trained by the setter learner.
FIXED_SOURCES = {"oracle", "uniform", "desired"}
BEGIN, END = "<!-- reproduce.sh: begin (generated; edits between these lines are overwritten) -->", \
    "<!-- reproduce.sh: end -->"
FULL_SEEDS = 5
# Cores other programs may take, on average over a run's training, before the page calls the
# machine loaded: a quarter of one of the 2 cores.
OTHERS_CPU_LIMIT = 0.25


def die(msg):
    sys.exit(f"reproduce: {msg}")


def say(msg):
    print(f"reproduce: {msg}", file=sys.stderr, flush=True)


# ---------------------------------------------------------------------------------------------
# Studies and configs


def studies():
    return sorted(d for d in os.listdir(EXPERIMENTS) if os.path.exists(os.path.join(EXPERIMENTS, d, "study.yaml")))


def load_study(name):
    path = os.path.join(EXPERIMENTS, name, "study.yaml")
    if not os.path.exists(path):
        die(f"no study '{name}' (studies: {', '.join(studies())})")
    with open(path) as fh:
        st = yaml.safe_load(fh)
    st["name"], st["dir"] = name, os.path.dirname(path)
    for g in st["groups"]:
        names = [c["name"] for c in g["conditions"]]
        if len(set(names)) != len(names):
            die(f"{path}: group {g['name']} names a condition twice")
        for a, b in g.get("compare", []) + g.get("paper_claims", []):
            for c in (a, b):
                if c not in names:
                    die(f"{path}: group {g['name']} compares '{c}', which is not one of its conditions")
        if g.get("oracle") and g["oracle"] not in names:
            die(f"{path}: group {g['name']}: oracle '{g['oracle']}' is not one of its conditions")
    return st


def merge(base, over):
    out = dict(base)
    for k, v in over.items():
        out[k] = merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def compose(path, seen=()):
    """The config at path with its `extends` chain resolved: ({...}, [files, base first])."""
    path = os.path.normpath(path)
    if path in seen:
        raise ValueError(f"{rel(path)} extends itself (through {' -> '.join(map(rel, seen))})")
    if not os.path.exists(path):
        raise FileNotFoundError(f"{rel(path)} does not exist" + (f" (extended by {rel(seen[-1])})" if seen else ""))
    with open(path) as fh:
        cfg = yaml.safe_load(fh) or {}
    base = cfg.pop("extends", None)
    if base is None:
        return cfg, [path]
    parent, files = compose(os.path.join(os.path.dirname(path), base), seen + (path,))
    return merge(parent, cfg), files + [path]


def rel(path):
    return os.path.relpath(path, REPO)


_queried = {}


def query(bin_dir, config, keys, sets):
    """Effective values of keys (a process's --get), or (None, its error message)."""
    key = (config, tuple(keys), tuple(sets))
    if key not in _queried:
        _queried[key] = _query(bin_dir, config, keys, sets)
    return _queried[key]


def _query(bin_dir, config, keys, sets):
    cmd = [os.path.join(bin_dir, "solver_learner"), "--config", config]
    for kv in sets:
        cmd += ["--set", kv]
    for k in keys:
        cmd += ["--get", k]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        return None, r.stderr.strip().replace("solver_learner: error: ", "")
    return r.stdout.split("\n")[:len(keys)], None


_registered = {}


def goal_source_problem(bin_dir, config, sets, domain):
    """Why the actor refuses the config's goal source (None when it takes it). The actor checks the
    name against its registry before it joins DDS (the config tables cannot list the sources), so
    an actor is started on a scratch run root and stopped once it is past that check."""
    key = (config, tuple(sets))
    if key in _registered:
        return _registered[key]
    scratch = tempfile.mkdtemp(prefix="ssc_reproduce_check_")
    cmd = [os.path.join(bin_dir, "actor"), "--config", config, "--id", "0"]
    for kv in list(sets) + [f"experiment.run_root={scratch}", f"transport.domain_id={domain}",
                            "experiment.name=goal_source_check"]:
        cmd += ["--set", kv]
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        _, err = p.communicate(timeout=3)
    except subprocess.TimeoutExpired:
        p.send_signal(signal.SIGINT)
        try:
            _, err = p.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
            _, err = p.communicate()
    shutil.rmtree(scratch, ignore_errors=True)
    problem = None
    if "is not a registered goal source" in (err or ""):
        problem = next(l for l in err.splitlines() if "is not a registered goal source" in l)
        problem = problem.split("error: ", 1)[-1]
    _registered[key] = problem
    return problem


# ---------------------------------------------------------------------------------------------
# Plan: every run of a study


class Run:
    def __init__(self, study, group, cond, seed, rerun, args):
        self.study, self.group, self.cond, self.seed, self.rerun = study, group, cond, seed, rerun
        self.source = cond["name"] + (f"_run{rerun}" if rerun > 1 else "")
        self.name = f"{group['name']}-{cond['name']}-seed{seed}" + (f"-run{rerun}" if rerun > 1 else "")
        self.dir = os.path.join(args.runs, self.name)
        self.config_path = os.path.join(study["dir"], cond["config"])
        self.problem = None
        self.result = None


def plan(study, args):
    runs = []
    for g in study["groups"]:
        wanted = [c for c in g["conditions"] if not args.conditions or c["name"] in args.conditions]
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            for c in wanted:
                runs.append(Run(study, g, c, seed, 1, args))
                if c["name"] == g.get("oracle"):
                    runs.append(Run(study, g, c, seed, 2, args))
    return runs


def budget(sizing, args):
    """Env steps of a run: --budget-minutes x frames_per_minute, else the sizing's frames."""
    if args.budget_minutes is not None:
        return int(args.budget_minutes * sizing["frames_per_minute"])
    return int(sizing["frames"])


def prepare(run, args):
    """Composes the run's config, checks its goal source is registered, fixes its budget and
    overrides and its fingerprint. Sets run.problem when the condition cannot run."""
    g = run.group
    try:
        cfg, files = compose(run.config_path)
    except (ValueError, FileNotFoundError) as e:
        run.problem = f"config: {e}"
        return
    run.files = [rel(f) for f in files]
    run.sizing = merge(cfg.pop("study", {}) or {}, {k: g[k] for k in ("frames", "frames_per_minute") if k in g})
    for k in ("frames", "frames_per_minute"):
        if k not in run.sizing:
            run.problem = f"no study.{k} in {' + '.join(run.files)} nor in its group of study.yaml"
            return
    os.makedirs(os.path.join(args.runs, "configs"), exist_ok=True)
    run.composed = os.path.join(args.runs, "configs", f"{g['name']}-{run.cond['name']}.yaml")
    text = (f"# {run.study['name']} / {g['name']} / {run.cond['name']}: composed by deploy/reproduce.sh from "
            f"{' + '.join(run.files)}\n" + yaml.safe_dump(cfg, sort_keys=False))
    with open(run.composed, "w") as fh:
        fh.write(text)
    user_sets = g.get("set", []) + run.cond.get("set", []) + args.set
    vals, err = query(args.bin, run.composed, ["actor.unroll_length", "learner.batch_size", "actor.goal_source",
                                               "learner.lr_anneal_updates", "setter.algorithm"], user_sets)
    if err:
        run.problem = f"its config does not load: {err}"
        return
    unroll, batch, run.goal_source, anneal, algorithm = int(vals[0]), int(vals[1]), vals[2], int(vals[3]), vals[4]
    if run.goal_source not in FIXED_SOURCES and (run.goal_source == "goal_gan") != (algorithm == "goal_gan"):
        # What setter_learner refuses at its start: found here, before the runs before it have trained.
        run.problem = (f"actor.goal_source is {run.goal_source} but setter.algorithm is {algorithm}: the Goal GAN "
                       "needs both set to goal_gan, the setter neither")
        return
    if run.goal_source not in FIXED_SOURCES | {"setter"}:
        err = goal_source_problem(args.bin, run.composed, user_sets, args.domain)
        if err:
            run.problem = (f"its goal source is not registered in the binaries in {rel(args.bin)} ({err}); build "
                           "the branch that adds it, then run the study again")
            return
    frames = budget(run.sizing, args)
    per_update = unroll * batch
    every = max(1, -(-frames // (per_update * g["checkpoints"])))
    run.updates = every * g["checkpoints"]
    run.budget = run.updates * per_update
    run.every = every * per_update
    run.eval = g.get("eval", "eval")
    sets = [f"experiment.name={run.name}", f"experiment.run_root={args.runs}", f"experiment.seed={run.seed}",
            f"transport.domain_id={args.domain}", f"learner.max_updates={run.updates}",
            f"learner.checkpoint_every_updates={every}", "learner.keep_checkpoints=100000",
            # Only the grid's checkpoints (and the final one): a 60 s interval would add others.
            "learner.checkpoint_interval_s=100000", "setter.checkpoint_interval_s=600"]
    if anneal > 0:
        # The base anneals the solver's learning rate to 0 at its own budget: here at this one.
        sets.append(f"learner.lr_anneal_updates={run.updates}")
    run.sets = sets + user_sets
    run.user_sets = user_sets
    fp = {"config": text, "sets": run.sets[1:], "budget": run.budget, "every": run.every,
          "episodes": args.eval_episodes, "eval": run.eval, "actors": args.actors}
    fp["sets"] = [s for s in fp["sets"] if not s.startswith(("experiment.run_root=", "transport.domain_id="))]
    run.fingerprint = hashlib.sha256(json.dumps(fp, sort_keys=True).encode()).hexdigest()[:16]
    # What another study's run must match to stand in for this one (module docstring, Sharing):
    # the fingerprint without the study's names (the header comment, experiment.name, the domain).
    content = copy.deepcopy(cfg)
    content.get("experiment", {}).pop("name", None)
    content.get("transport", {}).pop("domain_id", None)
    shared = dict(fp, config=yaml.safe_dump(content, sort_keys=True), run=run.rerun)
    run.content_fingerprint = hashlib.sha256(json.dumps(shared, sort_keys=True).encode()).hexdigest()[:16]


def read_json(path):
    try:
        with open(path) as fh:
            return json.load(fh)
    except (OSError, json.JSONDecodeError):
        return None


def utc_stamp():
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%dT%H%M%SZ")


def state_of(run):
    """done (result.json of this fingerprint), partial (same fingerprint, not finished), fresh."""
    res = read_json(os.path.join(run.dir, "result.json"))
    if res and res.get("fingerprint") == run.fingerprint:
        return "done", res
    started = read_json(os.path.join(run.dir, "study_run.json"))
    if res or (started and started.get("fingerprint") != run.fingerprint):
        aside = f"{run.dir}.earlier-{utc_stamp()}"
        os.rename(run.dir, aside)
        say(f"{run.name}: its config, overrides or budget changed since it ran; the old run is now {rel(aside)}")
        return "fresh", None
    if started:
        return "partial", None
    if os.path.isdir(run.dir):  # not started by this script: kept, out of the way
        os.rename(run.dir, f"{run.dir}.earlier-{utc_stamp()}")
    return "fresh", None


def origin_of(folder, res):
    """The folder of the run that trained a record (itself, or what it was reused from)."""
    return os.path.abspath(os.path.join(REPO, res["reused_from"])) if res.get("reused_from") else folder


def find_donor(run, args, taken):
    """A finished run of another study with this run's content fingerprint: (its folder, its
    record), or None. Folders beside this study's run folder are searched, in name order; a donor
    trained in this study's own folder, or one already given to another run (`taken`, origins),
    is skipped: two runs of one study must never be one run."""
    for path in sorted(glob.glob(os.path.join(os.path.dirname(args.runs), "*", "*", "result.json"))):
        folder = os.path.dirname(path)
        if os.path.dirname(folder) == args.runs:
            continue
        res = read_json(path)
        if not (res and res.get("content_fingerprint") == run.content_fingerprint
                and os.path.exists(os.path.join(folder, "eval.metrics.jsonl"))):
            continue
        origin = origin_of(folder, res)
        if os.path.dirname(origin) == args.runs or origin in taken:
            continue
        return folder, res
    return None


def adopt(run, donor, args):
    """This run's record and eval curve from a donor run of another study (find_donor); its
    curriculum heat map only where this group shows one (drawn from the donor's setter density)."""
    folder, res = donor
    os.makedirs(run.dir, exist_ok=True)
    shutil.copy(os.path.join(folder, "eval.metrics.jsonl"), os.path.join(run.dir, "eval.metrics.jsonl"))
    out = dict(res, study=run.study["name"], group=run.group["name"], condition=run.cond["name"],
               config=rel(run.config_path), composed_from=run.files, fingerprint=run.fingerprint,
               content_fingerprint=run.content_fingerprint, reused_from=rel(origin_of(folder, res)))
    out.pop("heat_map", None)
    png = heat_map(run, args, origin_of(folder, res))
    if png:
        out["heat_map"] = png
    with open(os.path.join(run.dir, "result.json"), "w") as fh:
        json.dump(out, fh)
    return out


# ---------------------------------------------------------------------------------------------
# Running


def last_frames(path):
    """Env steps of the newest record of a metrics file (0 when none)."""
    try:
        with open(path, "rb") as fh:
            fh.seek(0, 2)
            fh.seek(max(0, fh.tell() - 4096))
            lines = fh.read().decode(errors="replace").splitlines()
    except OSError:
        return 0
    for line in reversed(lines):
        try:
            return int(json.loads(line).get("frames", 0))
        except (json.JSONDecodeError, ValueError, TypeError, AttributeError):
            continue
    return 0


def fmt_s(s):
    s = int(s)
    return f"{s // 3600}h{s // 60 % 60:02d}m" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"


def fmt_frames(f):
    return f"{f / 1e6:.2f}M" if f >= 1e6 else f"{f / 1e3:.0f}k"


class Progress:
    """Which run, how far, and when the study ends: the remaining runs' env steps at the rate
    measured so far (the group's frames_per_minute until a run has finished)."""

    def __init__(self, todo):
        self.todo, self.frames_done, self.seconds = todo, 0, 0.0
        self.load = 0.0

    def eta(self, remaining_frames, sizing):
        rate = self.frames_done / self.seconds if self.seconds > 0 else sizing["frames_per_minute"] / 60
        return remaining_frames / max(rate, 1e-9)

    def sample_load(self):
        self.load = max(self.load, os.getloadavg()[0])


class CpuMeter:
    """How much CPU something other than the run took while it trained, in cores: the machine's
    user, nice and system time (/proc/stat) minus the run's own processes' and this script's, over
    the wall time. The run's processes count while they live (/proc/PID/stat utime + stime, a
    zombie's too) and, once reaped, through getrusage(RUSAGE_CHILDREN). A load average cannot say
    this: a run's own processes alone make it 3.4-4.6 on 2 cores."""

    def __init__(self):
        self.tick = os.sysconf("SC_CLK_TCK")
        self.t0, self.busy0 = time.time(), self._busy()
        self.reaped0 = self._reaped()
        self.self0 = self._self()

    @staticmethod
    def _busy():
        try:
            with open("/proc/stat") as fh:
                v = [int(x) for x in fh.readline().split()[1:4]]
        except (OSError, ValueError):
            return None
        return sum(v)  # user, nice, system (not idle, iowait, irq, softirq, steal)

    @staticmethod
    def _reaped():
        u = resource.getrusage(resource.RUSAGE_CHILDREN)
        return u.ru_utime + u.ru_stime

    @staticmethod
    def _self():
        u = resource.getrusage(resource.RUSAGE_SELF)
        return u.ru_utime + u.ru_stime

    def _live_s(self, p):
        try:
            with open(f"/proc/{p.pid}/stat") as fh:
                fields = fh.read().rsplit(")", 1)[1].split()
            return (int(fields[11]) + int(fields[12])) / self.tick  # utime, stime (fields 14, 15 of proc(5))
        except (OSError, IndexError, ValueError):
            return None

    def others_cores(self, procs):
        """Over the time since the meter started; procs: every process the run started (None
        when /proc cannot say)."""
        own = self._reaped() - self.reaped0 + self._self() - self.self0
        for p in procs:
            if p.returncode is None:  # not reaped: alive or a zombie, its /proc entry is there
                s = self._live_s(p)
                if s is None:
                    return None
                own += s
        busy, wall = self._busy(), time.time() - self.t0
        if busy is None or self.busy0 is None or wall <= 0:
            return None
        return max(0.0, (busy - self.busy0) / self.tick - own) / wall


def train(run, index, total, progress, remaining_after, args, resume):
    os.makedirs(run.dir, exist_ok=True)
    with open(os.path.join(run.dir, "study_run.json"), "w") as fh:
        json.dump({"fingerprint": run.fingerprint, "config": rel(run.composed), "sets": run.sets}, fh)
    shutil.copy(run.composed, os.path.join(run.dir, "study.config.yaml"))
    flat = sum([["--set", kv] for kv in run.sets], [])
    procs = []

    def spawn(exe, extra=(), tag=""):
        out = open(os.path.join(run.dir, f"{exe}{tag}.stdout"), "a")
        cmd = [os.path.join(args.bin, exe), "--config", run.composed] + flat + list(extra)
        procs.append(track(subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT)))
        return procs[-1]

    def resume_flag(model):  # --resume needs a checkpoint of the learner's own model
        return ["--resume"] if resume and glob.glob(os.path.join(run.dir, "checkpoints", model, "ckpt-*")) else []

    # Training time over every attempt: an interrupted one's time is kept for the table.
    prior_s = (read_json(os.path.join(run.dir, "train_time.json")) or {}).get("s", 0.0) if resume else 0.0
    t0 = time.time()
    learner = spawn("solver_learner", resume_flag("solver"))
    if run.goal_source not in FIXED_SOURCES:
        spawn("setter_learner", resume_flag("setter"))
    for i in range(args.actors):
        spawn("actor", ["--id", str(i)], f"_{i}")
    metrics = os.path.join(run.dir, "solver_learner.metrics.jsonl")
    start_frames = last_frames(metrics) if resume else 0
    next_line = 0.0
    meter = CpuMeter()
    while learner.poll() is None:
        for p in procs[1:]:
            if p.poll() not in (None, 0):
                for q in procs:
                    if q.poll() is None:
                        q.kill()
                die(f"{run.name}: {os.path.basename(p.args[0])} exited with {p.returncode}; its output is in "
                    f"{rel(run.dir)}/ (run the study again to continue this run from its newest checkpoint)")
        now = time.time()
        if now >= next_line:
            progress.sample_load()
            write_train_time(run, prior_s + now - t0, done=False)
            f = last_frames(metrics)
            left = max(0, run.budget - f) + remaining_after
            print(f"reproduce: [{index}/{total}] {run.name}: {fmt_frames(f)}/{fmt_frames(run.budget)} env steps "
                  f"({100 * f / run.budget:.0f}%), {fmt_s(now - t0)}; study ETA {fmt_s(progress.eta(left, run.sizing))}",
                  file=sys.stderr, flush=True)
            next_line = now + args.progress_s
        time.sleep(0.5)
    train_s = time.time() - t0
    others = meter.others_cores(procs)
    if others is not None:
        # Over every attempt, weighted by its time (a resumed run keeps its earlier share).
        prior = read_json(os.path.join(run.dir, "others_cpu.json")) if resume else None
        if prior and prior.get("s"):
            others = (prior["cores"] * prior["s"] + others * train_s) / (prior["s"] + train_s)
        with open(os.path.join(run.dir, "others_cpu.json"), "w") as fh:
            json.dump({"cores": round(others, 3), "s": round(train_s + (prior or {}).get("s", 0.0), 1)}, fh)
    for p in procs[1:]:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    for p in procs[1:]:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
    if learner.returncode != 0:
        die(f"{run.name}: solver_learner exited with {learner.returncode}; see {rel(run.dir)}/solver_learner.log")
    progress.frames_done += run.budget - start_frames
    progress.seconds += train_s
    write_train_time(run, prior_s + train_s, done=True)


def write_train_time(run, seconds, done):
    with open(os.path.join(run.dir, "train_time.json"), "w") as fh:
        json.dump({"s": round(seconds, 1), "done": done}, fh)


def evaluate(run, args, max_load):
    """Every grid checkpoint on the group's eval distribution -> eval.metrics.jsonl, result.json."""
    ckpts = sorted(glob.glob(os.path.join(run.dir, "checkpoints", "solver", "ckpt-*.ssc")))
    if not ckpts:
        die(f"{run.name}: the solver learner left no checkpoints in {rel(run.dir)}/checkpoints/solver/")
    cmd = [os.path.join(args.bin, "solver_eval"), "--config", run.composed, "--episodes", str(args.eval_episodes)]
    if run.eval != "eval":
        cmd += ["--goals", run.eval]
    cmd += sum([["--set", kv] for kv in run.sets + ["actor.num_envs=100"]], []) + ckpts
    ev = subprocess.run(cmd, capture_output=True, text=True)
    if ev.returncode != 0:
        die(f"{run.name}: solver_eval failed: {ev.stderr.strip()}")
    by_frames = {}
    for line in ev.stdout.splitlines():
        if line.startswith("{"):
            r = json.loads(line)
            if r["frames"] % run.every == 0 and 0 < r["frames"] <= run.budget:
                by_frames[r["frames"]] = r
    curve = [[f, round(by_frames[f]["success"], 4)] for f in sorted(by_frames)]
    if not curve or curve[-1][0] != run.budget:
        die(f"{run.name}: no checkpoint at its budget of {run.budget} env steps among {len(ckpts)} in "
            f"{rel(run.dir)}/checkpoints/solver/")
    with open(os.path.join(run.dir, "eval.metrics.jsonl"), "w") as fh:
        for f, s in curve:
            fh.write(json.dumps({"frames": f, "updates": by_frames[f]["updates"], "success": s}) + "\n")
    reached = next((f for f, s in curve if s >= 0.95), None)
    train_s = (read_json(os.path.join(run.dir, "train_time.json")) or {}).get("s")
    out = {"bench": "study", "study": run.study["name"], "group": run.group["name"], "condition": run.cond["name"],
           "config": rel(run.config_path), "composed_from": run.files, "seed": run.seed, "budget": run.budget,
           "run": run.rerun, "every": run.every, "eval": run.eval, "eval_episodes": args.eval_episodes,
           "actors": args.actors, "set": run.user_sets, "train_s": round(train_s, 1) if train_s else None,
           "curve": curve, "last_quarter": last_quarter(curve, run.budget), "final": curve[-1][1],
           "frames_to_0.95": reached,
           "min_success_after_0.95": min(s for f, s in curve if f >= reached) if reached is not None else None,
           "machine": machine(), "max_load": round(max_load, 2),
           "others_cpu": (read_json(os.path.join(run.dir, "others_cpu.json")) or {}).get("cores"),
           "fingerprint": run.fingerprint,
           "content_fingerprint": run.content_fingerprint,
           "finished": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}
    png = heat_map(run, args, run.dir)
    if png:
        out["heat_map"] = png
    with open(os.path.join(run.dir, "result.json"), "w") as fh:
        json.dump(out, fh)
    return out


def heat_map(run, args, density_dir):
    """The group's curriculum heat map (its heat_map condition, seed 1, first run) from the setter
    density file in density_dir, drawn into the run's folder; None for any other run."""
    if not (run.group.get("heat_map") == run.cond["name"] and run.seed == 1 and run.rerun == 1):
        return None
    dens = os.path.join(density_dir, "setter_density.jsonl")
    if not os.path.exists(dens):
        return None
    png = os.path.join(run.dir, "curriculum.png")
    subprocess.run([os.path.join(args.bin, "plot_curriculum"), "--config", run.composed] +
                   sum([["--set", kv] for kv in run.sets], []) + [dens, "--out", png],
                   check=True, capture_output=True)
    return png


def last_quarter(curve, budget):
    """Mean eval success over the checkpoints in the last quarter of the budget (what a study
    compares): less hostage to one checkpoint than the final value."""
    vals = [s for f, s in curve if f > 0.75 * budget]
    return round(sum(vals) / len(vals), 4)


def machine():
    cpu = "?"
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next(l.split(":", 1)[1].strip() for l in fh if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return {"host": platform.node(), "cpu": cpu, "cores": os.cpu_count()}


# ---------------------------------------------------------------------------------------------
# Report: figures, tables, comparisons, the page


def fmt_ci(mean, lo, hi):
    return f"{mean:+.3f} [{lo:+.3f}, {hi:+.3f}]"


def compare(results, a, b):
    """Paired by seed, a - b of the mean eval over the last quarter (paired_stats.paired, the
    curriculum bench's statistics): {n, mean, ci95, verdict, text}."""
    ra = {r["seed"]: r for r in results.get(a, [])}
    rb = {r["seed"]: r for r in results.get(b, [])}
    seeds = sorted(set(ra) & set(rb))
    out = {"a": a, "b": b, "seeds": seeds, "n": len(seeds)}
    out.update(ps.paired([(s, ra[s]["budget"], ra[s]["last_quarter"] - rb[s]["last_quarter"]) for s in seeds], 4))
    if "ci95" not in out:
        out["verdict"] = "not distinguished" if seeds else "no pairs"
        out["text"] = f"{len(seeds)} pair" + ("" if len(seeds) == 1 else "s") + ": no interval"
        return out
    lo, hi = out["ci95"]
    out["verdict"] = "beats" if lo > 0 else "loses" if hi < 0 else "not distinguished"
    out["text"] = fmt_ci(out["mean"], lo, hi)
    return out


def verdict_words(c, label):
    la, lb, n = label(c["a"]), label(c["b"]), c["n"]
    if c["verdict"] == "beats":
        return f"**{la} beats {lb}**"
    if c["verdict"] == "loses":
        return f"**{lb} beats {la}**"
    if c["verdict"] == "no pairs":
        return "no paired runs"
    return f"not distinguished at {n} seed{'s' if n != 1 else ''}"


def plot_group(study, g, results, labels, png, args):
    files = []
    for c in g["conditions"]:
        for source in (c["name"], c["name"] + "_run2"):
            rs = results.get(source, [])
            if not rs:
                continue
            label = labels[c["name"]] + (" (2nd run)" if source.endswith("_run2") else "") + f", {len(rs)} seeds"
            files += [f"{os.path.join(args.runs, r['run_name'], 'eval.metrics.jsonl')}={label}" for r in rs]
    if not files:
        return False
    r = subprocess.run([os.path.join(args.bin, "plot_metrics"), "--out", png, "--x", "frames", "--spread",
                        "--title", f"{study['name']} / {g['name']}: eval success ({g.get('eval', 'eval')} goals), "
                        "mean over seeds and their range", "--panel", "success"] + files,
                       capture_output=True, text=True)
    if r.returncode != 0:
        die(f"plot_metrics: {r.stderr.strip()}")
    return True


def page_block(study, runs, args, skipped):
    """The generated part of the page: per group the figure, the table, the comparisons, the
    noise floor and the verdict; then the command and the machine."""
    lines = []
    if not any(r.result for r in runs):
        lines.append(f"Not run yet: `{command_line(study, args)}` fills this section (per group the figure, the "
                     "table, the paired comparisons with the noise floor, the verdict).\n")
        return "\n".join(lines) + "\n", [], []
    seeds_run = sorted({r.seed for r in runs if r.result})
    quick = (args.seeds < FULL_SEEDS or args.first_seed != 1 or any(r.budget < int(r.sizing["frames"]) for r in runs if not r.problem)
             or args.set or args.conditions or args.eval_episodes < 500)
    loads = [r.result["max_load"] for r in runs if r.result]
    # Loaded: something else took more than OTHERS_CPU_LIMIT cores on average while a run trained
    # (CpuMeter). A record from before that measure has only the load average; a run is its own
    # load there (solver_learner, setter_learner and the actors, each runnable most of the time:
    # alone on 2 cores with 2 actors the goal_gan study's location group peaked at 3.4, the
    # stability study's at 4.6), so more than those processes plus a core meant something else.
    own = args.actors + 2
    others = [r.result["others_cpu"] for r in runs if r.result and r.result.get("others_cpu") is not None]
    old_loads = [r.result["max_load"] for r in runs if r.result and r.result.get("others_cpu") is None]
    loaded_by = []
    if others and max(others) > OTHERS_CPU_LIMIT:
        loaded_by.append(f"other programs took up to {max(others):.2f} of the {os.cpu_count()} cores on average while "
                         f"a run trained, more than {OTHERS_CPU_LIMIT}")
    if old_loads and max(old_loads) > own + 1:
        loaded_by.append(f"load average up to {max(old_loads):.1f} on {os.cpu_count()} cores, more than the run's own "
                         f"{own} processes")
    loaded = bool(loaded_by)
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    commit = subprocess.run(["git", "-C", REPO, "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip() or "?"
    # Unfinished: a group that has begun (some run finished) but not every run of it; a group
    # with no run yet is shown as "No runs yet" on its own.
    unfinished = []
    for g in study["groups"]:
        mine = [r for r in runs if r.group is g and not r.problem]
        done = sum(1 for r in mine if r.result)
        if 0 < done < len(mine):
            unfinished.append(f"{g['name']}: {done} of {len(mine)} runs")
    if quick or loaded or unfinished:
        why = []
        if unfinished:
            why.append(f"an unfinished study ({'; '.join(unfinished)})")
        if quick:
            why.append("a quick or smoke size (fewer seeds, a smaller budget, overrides or a subset of conditions "
                       f"than the study's {FULL_SEEDS} seeds at its budget)")
        if loaded:
            why.append(f"a loaded machine ({'; '.join(loaded_by)})")
        lines.append(f"> **Not a result: generated from {' and '.join(why)}.** The numbers below show what the page "
                     "holds, not what the study finds.\n")
    lines.append(f"Generated {when} at commit `{commit}` from {sum(1 for r in runs if r.result)} runs "
                 f"(seeds {', '.join(map(str, seeds_run)) or 'none'}).\n")
    reused = [r for r in runs if r.result and r.result.get("reused_from")]
    if reused:
        lines.append(f"{len(reused)} of these runs are shared with other studies: the same composed process config "
                     "(but for its name and DDS domain), seed, run, budget and evaluation, trained once; each "
                     "one's result.json names the run it comes from (`reused_from`): "
                     + ", ".join(sorted({os.path.dirname(r.result["reused_from"]) for r in reused})) + ".\n")
    for s in skipped:
        lines.append(f"- Not run: {s}")
    if skipped:
        lines.append("")
    figures = []
    verdicts = []
    for g in study["groups"]:
        gruns = [r for r in runs if r.group is g and r.result]
        results = {}
        for r in gruns:
            results.setdefault(r.source, []).append(dict(r.result, run_name=r.name))
        labels = {c["name"]: c.get("label", c["name"]) for c in g["conditions"]}

        def label(source):
            base = source[:-5] if source.endswith("_run2") else source
            return labels.get(base, base) + (" (2nd run)" if source.endswith("_run2") else "")

        lines.append(f"### {g.get('title', g['name'])}\n")
        if not gruns:
            lines.append("No runs yet.\n")
            continue
        png = os.path.join(args.page_dir, f"{g['name']}.png")
        if plot_group(study, g, results, labels, png, args):
            figures.append(png)
            lines.append(f"![{g['name']}: eval success against env steps]({os.path.basename(png)})\n")
            episodes = gruns[0].result.get("eval_episodes", args.eval_episodes)
            lines.append(f"`{os.path.basename(png)}`: eval success ({g.get('eval', 'eval')} goals, "
                         f"{episodes} episodes a checkpoint) against env steps, the mean over seeds "
                         "(line) and the range from the lowest to the highest seed (band).\n")
        lines.append("| condition | seeds | final eval success (mean +- std) | last quarter (mean +- std) | "
                     "env steps | wall time a run (mean) | machine |")
        lines.append("|---|---|---|---|---|---|---|")
        for c in g["conditions"]:
            for source in (c["name"], c["name"] + "_run2"):
                rs = results.get(source)
                if not rs:
                    continue
                fin, lq = [r["final"] for r in rs], [r["last_quarter"] for r in rs]
                walls = [r["train_s"] for r in rs if r.get("train_s")]
                m = rs[0]["machine"]
                lines.append(f"| {label(source)} | {len(rs)} | {mean_sd(fin)} | {mean_sd(lq)} | "
                             f"{fmt_frames(rs[0]['budget'])} | {fmt_s(sum(walls) / len(walls)) if walls else '?'} | "
                             f"{m['cores']} cores, {m['cpu']} |")
        lines.append("")
        comps = [compare(results, a, b) for a, b in g.get("compare", [])]
        oracle = g.get("oracle")
        floor = compare(results, oracle + "_run2", oracle) if oracle else None
        if comps or floor:
            lines.append("Paired by seed: the difference of the mean eval success over the last quarter of the "
                         "budget, its mean and 95% Student t interval.\n")
            lines.append("| A minus B | pairs | mean [95% interval] | reading |")
            lines.append("|---|---|---|---|")
            for c in comps:
                if c["n"] == 0:
                    continue  # a condition of the pair did not run (--conditions, or not runnable)
                lines.append(f"| {label(c['a'])} minus {label(c['b'])} | {c['n']} | {c['text']} | "
                             f"{verdict_words(c, label)} |")
            if floor:
                lines.append(f"| noise floor: {label(floor['a'])} minus {label(floor['b'])} | {floor['n']} | "
                             f"{floor['text']} | "
                             + ("the same config is distinguished from itself: this budget and these seeds cannot "
                                "tell conditions apart reliably" if floor["verdict"] in ("beats", "loses")
                                else "within noise, as it must be" if floor["n"] >= 2 else "no interval") + " |")
            lines.append("")
        if g.get("reach_table"):
            lines += reach_table(gruns, label)
        heat = [r.result["heat_map"] for r in gruns if r.result.get("heat_map") and os.path.exists(r.result["heat_map"])]
        if heat and g.get("heat_map"):
            shown = os.path.join(args.page_dir, f"{g['name']}_curriculum.png")
            shutil.copy(heat[0], shown)
            figures.append(shown)
            lines.append(f"![{g['name']}: curriculum heat map]({os.path.basename(shown)})\n")
            lines.append(f"`{os.path.basename(shown)}`: the setter's density p(g | f) at f = 0.25, 0.5, 0.75 (rows) "
                         f"over training (columns), {label(g['heat_map'])}, seed 1 (plot_curriculum).\n")
        claims = g.get("paper_claims", [])
        if claims:
            every = [compare(results, a, b) for a, b in claims]
            cs = [c for c in every if c["n"] > 0]  # a claim between conditions that did not both run is unjudged
            unrun = len(every) - len(cs)
            held = [c for c in cs if c["verdict"] == "beats"]
            rev = [c for c in cs if c["verdict"] == "loses"]
            und = [c for c in cs if c["verdict"] == "not distinguished"]
            n = min((c["n"] for c in cs), default=0)
            noisy = floor and floor["verdict"] in ("beats", "loses")
            if not cs:
                sentence = (f"The paper's ordering ({g['paper_ordering']}) is not judged: the conditions it "
                            "compares were not all run.")
            elif noisy:
                sentence = (f"Whether the paper's ordering ({g['paper_ordering']}) holds cannot be judged from these "
                            f"runs: the oracle is distinguished from its own rerun ({floor['text']}), so this "
                            "budget and these seeds do not separate conditions reliably.")
            elif len(held) == len(every):
                sentence = (f"The paper's ordering ({g['paper_ordering']}) was reproduced at {n} seeds: "
                            f"all {len(every)} of its comparisons hold with intervals excluding zero.")
            else:
                parts = []
                if held:
                    parts.append(f"{len(held)} hold ({'; '.join(label(c['a']) + ' beats ' + label(c['b']) for c in held)})")
                if und:
                    parts.append(f"{len(und)} are not distinguished at {n} seeds "
                                 f"({'; '.join(label(c['a']) + ' vs ' + label(c['b']) for c in und)})")
                if rev:
                    parts.append(f"{len(rev)} are reversed "
                                 f"({'; '.join(label(c['b']) + ' beats ' + label(c['a']) for c in rev)})")
                if unrun:
                    parts.append(f"{unrun} not judged (a condition not run)")
                sentence = (f"The paper's ordering ({g['paper_ordering']}) was not reproduced here: of its "
                            f"{len(every)} comparisons, " + ", ".join(parts) + ".")
            sentence += tie_sentence(g, results, label)
            verdicts.append(sentence)
            lines.append(f"**Verdict.** {sentence}\n")
        elif g.get("paper_ties"):
            sentence = (f"The paper finds {g['paper_ordering']}." + tie_sentence(g, results, label))
            verdicts.append(sentence)
            lines.append(f"**Verdict.** {sentence}\n")
        else:
            lines.append("**Verdict.** The paper reports no ordering for this group; the comparisons above are "
                         "the repository's own.\n")
    lines.append("#### Command\n")
    lines.append("```bash\n" + command_line(study, args) + "\n```\n")
    m = machine()
    lines.append(f"Machine: {m['host']}, {m['cpu']}, {m['cores']} cores; load average during the runs up to "
                 f"{max(loads):.1f}" + (f"; other programs' CPU while a run trained {min(others):.2f}-{max(others):.2f} "
                                        f"cores ({len(others)} runs measured)" if others else "") + "."
                 if loads else "")
    return "\n".join(lines) + "\n", figures, verdicts


def tie_sentence(g, results, label):
    """The pairs the paper finds alike: an interval that excludes zero contradicts it; one that
    does not is consistent with it, which at a few seeds does not show the two are equal."""
    out = []
    for a, b in g.get("paper_ties", []):
        c = compare(results, a, b)
        if c["verdict"] in ("beats", "loses"):
            out.append(f" The paper finds {label(a)} and {label(b)} alike, but here {verdict_words(c, label)[2:-2]} "
                       f"({c['text']}).")
        elif c["n"] >= 2:
            out.append(f" {label(a)} and {label(b)}, alike in the paper, are not distinguished at {c['n']} seeds "
                       f"({c['text']}), which is consistent with it but does not show them equal.")
    return "".join(out)


def reach_table(gruns, label):
    """The curriculum bench's reach table (paired_stats.against_oracle): every source against the
    oracle's run of its seed: no later to eval 0.95, the lag, the difference of the mean eval to
    the budget."""
    recs = [r.result for r in gruns]
    if not recs:
        return []
    budget = recs[0]["budget"]
    table = ps.against_oracle(recs, budget)
    out = ["Reaching eval 0.95, paired with the oracle's run of the same seed (the curriculum bench's "
           "statistics):\n", "| source minus the oracle | seeds | no later than the oracle | reach lag [95%] | "
           "mean eval over the run [95%] |", "|---|---|---|---|---|"]
    for name, t in table.items():
        lag, ev = t["lag_behind_oracle"], t[f"mean_eval_to_{budget}_minus_oracle"]
        lag_s = f"{lag['mean']:+.0f} [{lag['ci95'][0]:+.0f}, {lag['ci95'][1]:+.0f}]" if "ci95" in lag else "-"
        ev_s = f"{ev['mean']:+.3f} [{ev['ci95'][0]:+.3f}, {ev['ci95'][1]:+.3f}]" if "ci95" in ev else "-"
        out.append(f"| {label(name)} | {len(t['seeds'])} | {t['no_later_than_oracle']} | {lag_s} | {ev_s} |")
    out.append("")
    return out


def mean_sd(v):
    m = sum(v) / len(v)
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else 0.0
    return f"{m:.3f} +- {sd:.3f}"


def command_line(study, args):
    cmd = ["deploy/reproduce.sh", study["name"]]
    if args.seeds != FULL_SEEDS:
        cmd += ["--seeds", str(args.seeds)]
    if args.first_seed != 1:
        cmd += ["--first-seed", str(args.first_seed)]
    if args.budget_minutes is not None:
        cmd += ["--budget-minutes", f"{args.budget_minutes:g}"]
    # No --groups: the page shows every group, so the command that makes it runs them all.
    if args.conditions:
        cmd += ["--conditions", ",".join(args.conditions)]
    if args.eval_episodes != 500:
        cmd += ["--eval-episodes", str(args.eval_episodes)]
    for kv in args.set:
        cmd += ["--set", kv]
    return " ".join(shlex.quote(c) for c in cmd)


def write_page(study, block, args):
    path = os.path.join(args.page_dir, "RESULTS.md")
    text = open(path).read() if os.path.exists(path) else header(study)
    if BEGIN in text and END in text:
        head, rest = text.split(BEGIN, 1)
        tail = rest.split(END, 1)[1]
    else:
        head, tail = text.rstrip() + "\n\n## Results (deploy/reproduce.sh)\n\n", "\n"
    with open(path, "w") as fh:
        fh.write(head + BEGIN + "\n" + block + END + tail)
    return path


def header(study):
    """A new page's fixed part, from study.yaml: the question and how the ordering is judged."""
    out = [f"# {study['title']}\n", f"**Question.** {study['question'].strip()}\n",
           "**How the ordering is judged (fixed before the runs).** Every condition runs on the same seeds "
           f"(1..{FULL_SEEDS}; `--seeds 3` is the quick version) to the same budget of env steps, and the runs "
           "of one seed are compared: for each pair of conditions the difference of eval success averaged over "
           "the checkpoints in the last quarter of the budget, seed by seed. \"A beats B\" is written only when "
           "the 95% Student t interval of the mean paired difference excludes zero; otherwise the page says "
           "\"not distinguished at N seeds\". The oracle runs twice on the same seeds: its difference from "
           "itself is the noise floor, reported beside every table. Variants, if any are tuned, are tuned on "
           f"seeds above {FULL_SEEDS}, never on the reported ones.\n", "| condition | config | what |", "|---|---|---|"]
    for g in study["groups"]:
        for c in g["conditions"]:
            out.append(f"| {g['name']}: {c.get('label', c['name'])} | `{c['config']}` | {c.get('what', '')} |")
    out.append("")
    for g in study["groups"]:
        if g.get("notes"):
            out.append(f"**{g.get('title', g['name'])}.** {g['notes'].strip()}\n")
    return "\n".join(out) + "\n"


# ---------------------------------------------------------------------------------------------


def main():
    ap = argparse.ArgumentParser(prog="deploy/reproduce.sh", description=__doc__.split("\n\n")[0],
                                 epilog="studies: " + ", ".join(studies()))
    ap.add_argument("study", help="one of: " + ", ".join(studies()))
    ap.add_argument("--seeds", type=int, default=FULL_SEEDS, help=f"seeds 1..N (default {FULL_SEEDS}; 3: quick)")
    ap.add_argument("--first-seed", type=int, default=1,
                    help=f"seeds K..K+N-1 instead: tuning runs on seeds above {FULL_SEEDS}, never the reported ones "
                         "(give them their own --runs and --page-dir; the page is then marked as not a result)")
    ap.add_argument("--budget-minutes", type=float, default=None,
                    help="budget of every run in minutes of this 2-core machine (default: the study's); converted "
                         "to env steps with the group's frames_per_minute, the same for every condition")
    ap.add_argument("--bin", default=None, help="binaries (default: build/release/bin, else build/ci/bin)")
    ap.add_argument("--actors", type=int, default=2)
    ap.add_argument("--conditions", default="", help="only these conditions (comma-separated)")
    ap.add_argument("--groups", default="", help="run only these groups of the study (comma-separated; the page "
                    "still shows every group's finished runs)")
    ap.add_argument("--eval-episodes", type=int, default=500)
    ap.add_argument("--set", action="append", default=[], help="override for every run, key=value (the page "
                                                                   "is then marked as not a result)")
    ap.add_argument("--runs", default=None, help="run folder (default runs/study-STUDY)")
    ap.add_argument("--page-dir", default=None, help="where RESULTS.md and the figures go (default the study's folder)")
    ap.add_argument("--domain", type=int, default=None, help="DDS domain id of the runs (default the study's)")
    ap.add_argument("--report-only", action="store_true", help="run nothing: the page from the finished runs")
    ap.add_argument("--dry-run", action="store_true", help="print the plan (runs, budgets, what is done) and stop")
    ap.add_argument("--json", action="store_true", help="--dry-run: one JSON line a run (name, dir, group, "
                                                        "condition, seed, run, budget, every, fingerprint or problem)")
    ap.add_argument("--progress-s", type=float, default=15.0, help="seconds between progress lines")
    ap.add_argument("--no-reuse", action="store_true", help="train every run here, even one another study has "
                                                             "finished with the same content (module docstring)")
    args = ap.parse_args()
    study = load_study(args.study)
    os.chdir(REPO)
    args.bin = args.bin or next((d for d in ("build/release/bin", "build/ci/bin")
                                 if os.access(os.path.join(d, "solver_learner"), os.X_OK)), None)
    if not args.bin:
        die("no binaries: build the release preset (cmake --preset release && cmake --build --preset release) "
            "or pass --bin")
    args.bin = os.path.abspath(args.bin)
    for exe in ("solver_learner", "setter_learner", "actor", "solver_eval", "plot_metrics", "plot_curriculum"):
        if not os.access(os.path.join(args.bin, exe), os.X_OK):
            die(f"{os.path.join(args.bin, exe)} is missing (build every target of the preset)")
    args.runs = os.path.abspath(args.runs or os.path.join("runs", f"study-{study['name']}"))
    args.page_dir = os.path.abspath(args.page_dir or study["dir"])
    args.domain = args.domain if args.domain is not None else study["domain_id"]
    groups = [g for g in args.groups.split(",") if g]
    unknown = set(groups) - {g["name"] for g in study["groups"]}
    if unknown:
        die(f"--groups: no group {', '.join(sorted(unknown))} in {study['name']} "
            f"(its groups: {', '.join(g['name'] for g in study['groups'])})")
    # Every group is planned and shown on the page; only these run (a study run group by group
    # keeps the other groups' results on its page).
    args.run_groups = set(groups) or {g["name"] for g in study["groups"]}
    args.conditions = [c for c in args.conditions.split(",") if c]
    known = {c["name"] for g in study["groups"] for c in g["conditions"]}
    if set(args.conditions) - known:
        die(f"--conditions: no condition {', '.join(sorted(set(args.conditions) - known))} in {study['name']} "
            f"(its conditions: {', '.join(sorted(known))})")
    if args.seeds < 1 or args.first_seed < 1 or args.eval_episodes < 1 or args.actors < 1:
        die("--seeds, --first-seed, --eval-episodes and --actors must be >= 1")
    os.makedirs(args.runs, exist_ok=True)
    os.makedirs(args.page_dir, exist_ok=True)
    stop_on_signals("reproduce")

    runs = plan(study, args)
    skipped = []
    problems = {}
    for r in runs:
        prepare(r, args)
        if r.problem:
            problems.setdefault((r.group["name"], r.cond["name"]), r.problem)
    for (gname, cname), p in problems.items():
        msg = f"{gname} / {cname}: {p}"
        skipped.append(msg)
        say(f"skipping condition {msg}")
    runs_ok = [r for r in runs if not r.problem]
    states = {}
    for r in runs_ok:
        res = read_json(os.path.join(r.dir, "result.json"))
        if res and res.get("fingerprint") == r.fingerprint:
            r.result, states[r.name] = res, "done"
            if res.get("content_fingerprint") != r.content_fingerprint and not args.dry_run:
                # Recorded before sharing existed (or by another version of its rule): now a donor.
                res["content_fingerprint"] = r.content_fingerprint
                with open(os.path.join(r.dir, "result.json"), "w") as fh:
                    json.dump(res, fh)
    todo = [r for r in runs_ok if not r.result and r.group["name"] in args.run_groups]
    donors, taken = {}, set()
    for r in todo if not args.no_reuse else []:
        started = read_json(os.path.join(r.dir, "study_run.json"))
        if started and started.get("fingerprint") == r.fingerprint:
            continue  # stopped part-way here: continued, not replaced
        d = find_donor(r, args, taken)
        if d:
            donors[r.name] = d
            taken.add(origin_of(*d))
    for name, (folder, _) in donors.items():
        states[name] = f"to reuse from {rel(folder)}"
    for g in study["groups"]:
        got = {r.budget for r in runs_ok if r.group is g}
        if len(got) > 1:
            die(f"group {g['name']}: its conditions have different budgets ({', '.join(map(fmt_frames, sorted(got)))}); "
                "give the group frames and frames_per_minute in study.yaml")
    selected = [r for r in runs_ok if r.group["name"] in args.run_groups]
    say(f"{study['name']}: {len(selected)} runs ({len(selected) - len(todo)} done, "
        + (f"{len(donors)} to reuse from other studies, " if donors else "")
        + f"{len(todo) - len(donors)} to run) in "
        f"{rel(args.runs)}/; budgets: " + ", ".join(
            f"{g['name']} {fmt_frames(next(r.budget for r in runs_ok if r.group is g))} env steps"
            for g in study["groups"] if any(r.group is g for r in selected)))
    shown = [r for r in runs if r.group["name"] in args.run_groups]
    if args.dry_run and args.json:
        for r in shown:
            rec = {"name": r.name, "dir": r.dir, "group": r.group["name"], "condition": r.cond["name"],
                   "seed": r.seed, "run": r.rerun, "state": states.get(r.name, "to run")}
            rec.update({"problem": r.problem} if r.problem else
                       {"budget": r.budget, "every": r.every, "fingerprint": r.fingerprint,
                        "content_fingerprint": r.content_fingerprint, "eval": r.eval})
            print(json.dumps(rec))
        return
    if args.dry_run:
        for r in shown:
            print(f"{r.name}: " + (f"skipped ({r.problem})" if r.problem else
                                   f"{states.get(r.name, 'to run')}, {fmt_frames(r.budget)} env steps, checkpoint "
                                   f"every {fmt_frames(r.every)}, {r.goal_source} goals"))
        return
    if not args.report_only:
        progress = Progress(len(todo))
        for i, r in enumerate(todo, 1):
            state, res = state_of(r)
            if state == "done":
                r.result = res
                continue
            if state == "fresh" and r.name in donors:
                r.result = adopt(r, donors[r.name], args)
                say(f"[{i}/{len(todo)}] {r.name}: reused {r.result['reused_from']} (the same run of another study), "
                    f"eval success {r.result['final']:.3f} at {fmt_frames(r.budget)}")
                continue
            ckpts = glob.glob(os.path.join(r.dir, "checkpoints", "solver", "ckpt-*.ssc"))
            # Training ended but the evaluation did not: only the evaluation is left.
            if state == "partial" and (read_json(os.path.join(r.dir, "train_time.json")) or {}).get("done"):
                say(f"[{i}/{len(todo)}] {r.name}: trained earlier, evaluating")
            else:
                resume = state == "partial" and bool(ckpts)
                say(f"[{i}/{len(todo)}] {r.name}: " + ("continuing from its newest checkpoint" if resume else "starting"))
                remaining = sum(x.budget for x in todo[i:] if x.name not in donors)
                train(r, i, len(todo), progress, remaining, args, resume)
            r.result = evaluate(r, args, progress.load)
            say(f"[{i}/{len(todo)}] {r.name}: eval success {r.result['final']:.3f} at {fmt_frames(r.budget)} "
                f"(last quarter {r.result['last_quarter']:.3f}), {fmt_s(r.result['train_s'] or 0)} training")
    block, figures, verdicts = page_block(study, runs, args, skipped)
    page = write_page(study, block, args)
    say(f"wrote {rel(page)}" + (f" and {', '.join(rel(f) for f in figures)}" if figures else ""))
    for v in verdicts:
        say(v)
    missing = [r.name for r in selected if not r.result]
    if missing and not args.report_only:
        die(f"runs without a result: {', '.join(missing)}")


def stop_children():
    """An error in this script stops the run it had started (the learners write a checkpoint)."""
    live = [p for p in children._live if p.poll() is None]
    for p in live:
        p.send_signal(signal.SIGINT)
    for p in live:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()


if __name__ == "__main__":
    try:
        main()
    finally:
        stop_children()
