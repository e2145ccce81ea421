#!/usr/bin/env bash
# scripts/study.sh end to end on a tiny study: one mission, both methods at their smallest
# budgets and Habanero with noise injection, K = 2 designs, 20 s runs, 2 runs per design and
# side; reality first the physics profile, then a 2-reality held-out ensemble (the designs
# kept). Checks the report's missions, methods and Friedman ranks, and that the figures exist.
set -euo pipefail
habanero=$1
repo=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() {
  HABANERO=$habanero OUT=$work MISSIONS=stop BUDGET=1008 K=2 RUNS=2 JOBS=2 \
    METHODS="habanero habanero-noise evopheromone" \
    OPTIONS="--duration 20" "$@" bash "$repo/scripts/study.sh"
}
run env REALITY=physics > "$work/first.txt" 2> "$work/first.err" || { cat "$work/first.err"; exit 1; }
for k in 1 2; do
  test -f "$work/designs/stop-habanero-$k/best.txt"
  test -f "$work/designs/stop-evopheromone-$k/best.nn"
  test -f "$work/designs/stop-habanero-noise-$k/draws.csv"
done
report=$work/report-physics/report.json
test -s "$work/report-physics/stop.png"
test -s "$work/report-physics/ranks.png"
python3 - "$report" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
m = r["missions"]
assert len(m) == 1 and m[0]["mission"] == "stop", m
labels = [x["label"] for x in m[0]["methods"]]
assert labels == ["habanero", "habanero-noise", "evopheromone", "hand", "random-walk"], labels
for x in m[0]["methods"]:
    assert x["design_n"] == 4 and x["reality_n"] == 4, x  # K = 2 designs x 2 runs
assert r["friedman"]["blocks"] == 4 and r["friedman"]["on"] == "reality", r["friedman"]
PY
before=$(cat "$work/designs/stop-habanero-1/best.txt")
run env REALITY=ensemble COUNT=2 PERTURB="$repo/models/perturbations/held-out.xml" > /dev/null 2> "$work/second.err" || { cat "$work/second.err"; exit 1; }
[ "$before" = "$(cat "$work/designs/stop-habanero-1/best.txt")" ]
test -f "$work/realities-held-out/reality-002/reality.json"
python3 - "$work/report-ensemble-held-out/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert [x["reality_n"] for x in r["missions"][0]["methods"]] == [4, 4, 4, 4, 4], r
PY
echo "study: physics and held-out ensemble reports of 5 methods; designs kept"
