#!/usr/bin/env bash
# Stock irace (Debian r-cran-irace 3.5) drives `habanero target-runner` through the files of
# `habanero irace-setup` for the smallest budget irace accepts with the Habanero space (1008
# runs), to completion; the best configuration it reports must parse and run.
set -euo pipefail
habanero=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
irace_home=$(Rscript -e "cat(system.file(package = 'irace'))")
[ -x "$irace_home/bin/irace" ] || { echo "irace not installed (r-cran-irace)"; exit 1; }
"$habanero" irace-setup --mission aggregation --out "$work/design" --budget 1008 --seed 3 \
  --parallel 2 --profile abstract --duration 5
cd "$work/design"
"$irace_home/bin/irace" --scenario scenario.txt > irace.log 2>&1 || { tail -30 irace.log; exit 1; }
grep -q "Best configurations as commandlines" irace.log || { tail -30 irace.log; exit 1; }
best=$(grep -A1 "Best configurations as commandlines" irace.log | tail -n 1 | sed 's/^[0-9]* *//')
echo "best: $best"
cost=$(./target-runner 1 1 7 aggregation $best)
echo "cost of the best on seed 7: $cost"
