#!/usr/bin/env python3
"""Every key the config schema declares is read somewhere in the processes' code: a key that
no code reads would be accepted and silently ignored (`--set x=y` doing nothing).

  schema_keys_read_test.py SOURCE_DIR

Reads common/base/config_schema.cc, then looks for each key as a string literal ("a.b") in the
C++ sources of the processes and the libraries they link (tests and the schema itself excluded).
"""
import os
import re
import sys

root = sys.argv[1]
schema = open(os.path.join(root, "common/base/config_schema.cc")).read()
keys = re.findall(r'\{\s*"([a-z0-9_]+\.[a-z0-9_.]+)",\s*T::', schema)
if len(keys) < 20:
    sys.exit(f"FAIL: found only {len(keys)} keys in config_schema.cc; the pattern no longer matches it")

code = []
for top in ("actor", "solver_learner", "setter_learner", "common", "env", "deploy"):
    for dirpath, _, files in os.walk(os.path.join(root, top)):
        for f in files:
            if f.endswith((".cc", ".h")) and f != "config_schema.cc":
                code.append(open(os.path.join(dirpath, f)).read())
text = "\n".join(code)

unread = [k for k in keys if f'"{k}"' not in text]
if unread:
    print("FAIL: config keys declared in the schema but read by no process:", file=sys.stderr)
    for k in unread:
        print(f"  {k}", file=sys.stderr)
    sys.exit(1)
print(f"PASS: all {len(keys)} schema keys are read")
