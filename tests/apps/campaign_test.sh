#!/usr/bin/env bash
# scripts/campaign.sh end to end on a tiny campaign: one mission, both methods at their
# smallest budgets, 20 s runs, two held-out seeds. Checks the summary (4 controllers x 2
# assessment profiles), the tests and plots, and that a second run keeps the finished designs.
set -euo pipefail
habanero=$1
repo=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() {
  HABANERO=$habanero OUT=$work MISSIONS=stop BUDGET=1008 SEEDS=1..2 JOBS=2 \
    OPTIONS="--duration 20" bash "$repo/scripts/campaign.sh"
}
run > "$work/first.txt" 2> "$work/first.err"
test -f "$work/stop-habanero-abstract/best.txt"
test -f "$work/stop-evopheromone-abstract/best.nn"
rows=$(($(wc -l < "$work/summary.csv") - 1))
[ "$rows" -eq 8 ] || { echo "summary has $rows rows, expected 8"; cat "$work/summary.csv"; exit 1; }
for c in habanero evopheromone hand random-walk; do
  [ "$(grep -c "^stop,$c," "$work/summary.csv")" -eq 2 ] || { echo "no rows for $c"; exit 1; }
done
if command -v Rscript > /dev/null; then
  test -s "$work/stop.png"
  [ "$(($(wc -l < "$work/tests.csv") - 1))" -eq 8 ]  # 2 designs x 2 opponents x 2 profiles
fi
before=$(cat "$work/stop-habanero-abstract/best.txt")
run > /dev/null 2> "$work/second.err"
grep -q "stop-habanero-abstract: done" "$work/second.err"
[ "$before" = "$(cat "$work/stop-habanero-abstract/best.txt")" ]
echo "campaign: $(tail -n +2 "$work/summary.csv" | wc -l) summary rows; designs kept on a second run"
