#!/usr/bin/env bash
# The cost of a real design's runs (issue: speed): for each mission, a seed-1 Habanero design
# of BUDGET runs (default 5,000: the first 5,000 runs of the paper's 100,000) at the mission's
# 8 robots and 180 s, in one profile; prints the CPU seconds per run (user + system of the whole
# design, so racing and sampling are included) and the projected CPU and 2-core wall time of a
# 100,000-run design. Targets: physics <= 0.15 s, abstract <= 0.03 s of CPU per run.
# Run it on an idle machine:
#   bash bench/bench_design_cost.sh [PROFILE] [BUDGET] [build/release/apps/habanero]
set -euo pipefail
profile=${1:-abstract}
budget=${2:-5000}
bin=${3:-build/release/apps/habanero}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "profile $profile, $budget runs per design, seed 1, -j 2, $("$bin" --version)"
echo "mission,runs,cpu_s,wall_s,cpu_per_run_s,projected_100k_cpu_h,projected_100k_wall_2cores_h"
total_cpu=0
total_runs=0
for mission in aggregation decision-making rendezvous-point stop; do
  out="$work/$mission"
  /usr/bin/time -f "%U %S %e" -o "$work/time" \
    "$bin" design --mission "$mission" --profile "$profile" --budget "$budget" --seed 1 -j 2 \
    --quiet --out "$out" > /dev/null 2> "$work/$mission.log"
  read -r user sys wall < "$work/time"
  runs=$(($(wc -l < "$out/evaluations.csv") - 1))
  cpu=$(echo "$user + $sys" | bc)
  per=$(echo "scale=5; $cpu / $runs" | bc)
  echo "$mission,$runs,$cpu,$wall,$per,$(echo "scale=2; $per * 100000 / 3600" | bc),$(echo "scale=2; $per * 100000 / 7200" | bc)"
  total_cpu=$(echo "$total_cpu + $cpu" | bc)
  total_runs=$((total_runs + runs))
done
per=$(echo "scale=5; $total_cpu / $total_runs" | bc)
echo "all,$total_runs,$total_cpu,,$per,$(echo "scale=2; $per * 100000 / 3600" | bc),$(echo "scale=2; $per * 100000 / 7200" | bc)"
