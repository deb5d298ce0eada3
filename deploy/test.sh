#!/usr/bin/env bash
# The test command: installs what is missing, configures and builds the `ci` preset, runs
# ctest. Extra arguments go to ctest (e.g. `deploy/test.sh -L unit`).
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install_deps.sh
cmake --preset ci
cmake --build --preset ci
ctest --preset ci "$@"
