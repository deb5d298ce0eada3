#!/usr/bin/env python3
"""Every config key that fills no struct is read somewhere in the processes' code: a key that no
code reads would be accepted and silently ignored (`--set x=y` doing nothing). Keys bound to a
struct member (ConfigTable::Field / Enum) are read by the table itself.

  schema_keys_read_test.py SOURCE_DIR

Collects every table's plain keys (`.Key("a.b", ...)` and `.OpenMap("a.b", ...)` in the
ConfigTables of the processes' and libraries' sources: the *_keys.cc files and the setter's loss
terms), then looks for each as a string literal ("a.b") in the C++ sources of the processes and
the libraries they link (tests and the file that declares the key excluded).
"""
import os
import re
import sys

root = sys.argv[1]
sources = {}
for top in ("actor", "solver_learner", "setter_learner", "common", "env", "deploy"):
    for dirpath, _, files in os.walk(os.path.join(root, top)):
        for f in files:
            if f.endswith((".cc", ".h")):
                path = os.path.join(dirpath, f)
                sources[path] = open(path).read()

declared = {}  # key -> the file declaring it
bound = 0
for path, text in sources.items():
    if "ConfigTable" not in text or not path.endswith(".cc") or "common/base/config" in path:
        continue
    for k in re.findall(r'\.(?:Key|OpenMap)\(\s*"([a-z0-9_]+\.[a-z0-9_.]+)"', text):
        declared[k] = path
    bound += len(re.findall(r'\.(?:Field|Enum)\(\s*"([a-z0-9_]+\.[a-z0-9_.]+)"', text))
if len(declared) < 10 or bound < 80:
    sys.exit(f"FAIL: found only {len(declared)} plain table keys and {bound} bound ones; the patterns no longer "
             "match the tables")

unread = [k for k, owner in sorted(declared.items())
          if not any(f'"{k}"' in text for path, text in sources.items() if path != owner)]
if unread:
    print("FAIL: config keys declared without a struct member and read by no process:", file=sys.stderr)
    for k in unread:
        print(f"  {k} ({os.path.relpath(declared[k], root)})", file=sys.stderr)
    sys.exit(1)
print(f"PASS: all {len(declared)} keys that fill no struct are read ({bound} more fill one)")
