#!/usr/bin/env python3
"""Every alchemy config carries the shared alchemy settings: the effective config (as
solver_learner --print-config gives it: file, then defaults) of each CONFIG equals that of
deploy/experiments/alchemy/settings.yaml on every key except the ones a condition may choose
(experiment.*, transport.*, actor.goal_source, and the --allow prefixes). The config loader has
no include, so oracle.yaml, uniform.yaml and the studies' alchemy conditions copy the settings'
blocks; this fails when a copy drifts. Exit 1 lists each differing key.

  check_alchemy_configs.py BIN_DIR [--allow PREFIX ...] [CONFIG ...]   (default: every
      deploy/experiments/alchemy/*.yaml but settings.yaml)
"""
import argparse
import glob
import os
import subprocess
import sys

repo = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", ".."))
settings = os.path.join(repo, "deploy", "experiments", "alchemy", "settings.yaml")
ap = argparse.ArgumentParser()
ap.add_argument("bin")
ap.add_argument("--allow", action="append", default=[], help="key prefix a condition may set differently")
ap.add_argument("configs", nargs="*")
args = ap.parse_args()
allowed = ("experiment.", "transport.", "actor.goal_source") + tuple(args.allow)


def effective(config):
    r = subprocess.run([os.path.join(args.bin, "solver_learner"), "--config", config, "--print-config"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"check_alchemy_configs: {config}: {r.stderr.strip()}")
    out = {}
    for line in r.stdout.splitlines():
        key, sep, rest = line.partition(": ")
        if sep:
            out[key] = rest.split("  # ")[0].strip()
    if not out:
        sys.exit(f"check_alchemy_configs: {config}: --print-config printed no keys")
    return out


base = effective(settings)
configs = args.configs or sorted(c for c in glob.glob(os.path.join(os.path.dirname(settings), "*.yaml"))
                                 if os.path.basename(c) != "settings.yaml")
if not configs:
    sys.exit("check_alchemy_configs: no configs to check")
bad = []
for config in configs:
    cfg = effective(config)
    for key in sorted(set(base) | set(cfg)):
        if key.startswith(allowed):
            continue
        if base.get(key) != cfg.get(key):
            bad.append(f"{os.path.relpath(config, repo)}: {key} = {cfg.get(key)!r}, settings.yaml has {base.get(key)!r}")
print("\n".join(bad) if bad else f"check_alchemy_configs: {len(configs)} configs carry settings.yaml's values")
sys.exit(1 if bad else 0)
