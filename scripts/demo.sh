#!/usr/bin/env bash
# The main job on a small default: installs what is missing, builds, and runs an 8-robot
# simulation in the missions' octagon, writing a trace to out/ and printing the JSON result.
# Extra arguments are passed to `habanero simulate` (e.g. --seed 7 --duration 60).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >&2
mkdir -p out
exec build/release/apps/habanero simulate --mission octagon --wheels 0.1,0.08 --duration 30 \
  --seed 1 --trace out/demo-trace.csv --json "$@"
