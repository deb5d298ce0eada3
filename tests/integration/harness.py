"""Shared harness of the integration tests: real processes (solver_learner, setter_learner,
actor) on localhost over DDS, each test in its own experiment (DDS partition), domain and run
root. Every wait is for a count (updates, versions, episodes); timeouts only guard against hangs.
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time


def read_metrics(path):
    """The JSON records of a metrics file; [] while it does not exist, a half-written line skipped."""
    out = []
    if os.path.exists(path):
        with open(path) as fh:
            for line in fh:
                try:
                    out.append(json.loads(line))
                except json.JSONDecodeError:
                    pass  # a line being written
    return out


class Harness:
    def __init__(self, bin_dir, config, case, domain, prefix):
        self.bin, self.config, self.case, self.domain = bin_dir, config, case, domain
        self.root = tempfile.mkdtemp(prefix=f"ssc_{prefix}_{case}_")
        self.base_name = f"{prefix}_it_{case}_{os.getpid()}"
        self.name = self.base_name
        self.procs = []

    @property
    def run(self):
        return os.path.join(self.root, self.name)

    def set_experiment(self, name):
        """Later processes join experiment `name` (its own partition and run directory)."""
        self.name = name

    def fail(self, msg):
        """Kills every process, prints the tail of every log of the run and exits 1."""
        print(f"FAIL [{self.case}]: {msg}", file=sys.stderr)
        for p in self.procs:
            if p.poll() is None:
                p.kill()
        for f in sorted(os.listdir(self.run)) if os.path.isdir(self.run) else []:
            if f.endswith(".log"):
                print(f"--- {f} (tail)", file=sys.stderr)
                with open(os.path.join(self.run, f)) as fh:
                    print("".join(fh.readlines()[-15:]), file=sys.stderr)
        print(f"run directories kept in {self.root}", file=sys.stderr)
        sys.exit(1)

    def passed(self):
        """Prints PASS and removes the test's run root (logs, metrics, checkpoints)."""
        print(f"PASS [{self.case}]")
        shutil.rmtree(self.root, ignore_errors=True)

    def common_sets(self, extra=()):
        s = [f"experiment.name={self.name}", f"experiment.run_root={self.root}", f"transport.domain_id={self.domain}",
             "metrics.report_interval_s=1", "transport.lease_s=2"] + list(extra)
        return sum([["--set", kv] for kv in s], [])

    def start(self, exe, args, extra=()):
        log = open(os.path.join(self.root, f"{self.name}_{exe}_{len(self.procs)}.stderr"), "w")
        p = subprocess.Popen([os.path.join(self.bin, exe), "--config", self.config] + self.common_sets(extra) + args,
                             stdout=log, stderr=subprocess.STDOUT)
        self.procs.append(p)
        return p

    def records(self, process):
        return read_metrics(os.path.join(self.run, f"{process}.metrics.jsonl"))

    def read_log(self, process):
        path = os.path.join(self.run, f"{process}.log")
        return open(path).read() if os.path.exists(path) else ""

    def wait_until(self, pred, timeout, what):
        t0 = time.time()
        while time.time() - t0 < timeout:
            if pred():
                return
            for p in self.procs:
                if p.poll() not in (None, 0):
                    self.fail(f"{p.args[0]} exited with {p.returncode} while waiting for {what}")
            time.sleep(0.5)
        self.fail(f"timed out after {timeout} s waiting for {what}")

    def stop_all(self, sig=signal.SIGTERM, limit=5.0, require_zero=False):
        """Signals every live process and waits for all (a hang guard of `limit` seconds);
        with require_zero every process must have exited 0. Returns the seconds it took."""
        live = [p for p in self.procs if p.poll() is None]
        for p in live:
            p.send_signal(sig)
        t0 = time.time()
        for p in live:
            try:
                p.wait(timeout=max(0.1, limit - (time.time() - t0)))
            except subprocess.TimeoutExpired:
                self.fail(f"{p.args[0]} still running {limit} s after {sig.name}")
        if require_zero:
            for p in self.procs:
                if p.returncode != 0:
                    self.fail(f"{' '.join(p.args[:1] + p.args[-2:])} exited with {p.returncode}")
        return time.time() - t0


def _fnv64(data):
    h = 0xcbf29ce484222325
    for b in data:
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h


def checkpoint_problem(path):
    """None when `path` is a whole checkpoint (common/nn/checkpoint.cc: magic, format version,
    payload size, FNV-1a 64 of the payload), else what is wrong with it."""
    with open(path, "rb") as fh:
        b = fh.read()
    if len(b) < 28 or b[:8] != b"SSCCKPT1":
        return "truncated or bad magic"
    version, size, checksum = int.from_bytes(b[8:12], "little"), int.from_bytes(b[12:20], "little"), int.from_bytes(b[20:28], "little")
    if version != 1 or size != len(b) - 28:
        return f"format {version}, payload {size} of {len(b) - 28} bytes"
    if _fnv64(b[28:]) != checksum:
        return "checksum mismatch"
    return None
