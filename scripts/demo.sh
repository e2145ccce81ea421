#!/usr/bin/env bash
# The main job on a small default: installs what is missing, builds, and runs the hand-designed
# control software of DECISION MAKING (models/designs/) on 8 physics-accurate e-pucks for the
# mission's 180 s, then Random-Walk for comparison. Writes a top-down picture of the end of the
# run and the robots' trajectories to out/, and prints each run's JSON result.
# Extra arguments go to both runs (e.g. --seed 7, --profile abstract, --mission stop needs a
# matching --fsm: see models/designs/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >&2
mkdir -p out
fsm=$(grep -v '^#' models/designs/decision-making.txt | head -n 1)
bin=build/release/apps/habanero
"$bin" simulate --mission decision-making --fsm "$fsm" --seed 1 --json \
  --snapshot out/demo-decision-making.png --trace out/demo-trace.csv "$@"
"$bin" simulate --mission decision-making --controller random-walk --seed 1 --json "$@"
echo "picture: out/demo-decision-making.png, trajectories: out/demo-trace.csv" >&2
