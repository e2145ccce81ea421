#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, runs every CTest test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --preset release "$@"
