"""The effective value of config keys (the YAML, the --set overrides, the schema's defaults),
asked of a process (--get): the benchmark scripts do not parse YAML themselves."""
import os
import subprocess
import sys


def config_values(bin_dir, config, keys, sets=(), who="bench"):
    """Values of `keys`, as strings, in order; exits with a one-line error naming the problem."""
    cmd = [os.path.join(bin_dir, "solver_learner"), "--config", config]
    for kv in sets:
        cmd += ["--set", kv]
    for key in keys:
        cmd += ["--get", key]
    if not os.access(cmd[0], os.X_OK):
        sys.exit(f"{who}: {cmd[0]} not found (build the release preset or pass --bin)")
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{who}: reading {', '.join(keys)} of {config}: {r.stderr.strip()}")
    return r.stdout.split("\n")[:len(keys)]
