#!/usr/bin/env bash
# Speed against the original (issue 22), per controller of the ARGoS3 reference tables: one
# `habanero simulate` process per run (as the harness ran automode_main), seeds 1..SEEDS (5),
# 8 robots, 180 s, one run at a time; prints per controller and mission the median wall time of
# ours, the median wall_seconds the table recorded for ARGoS3 (tests/data/argos/, docs/argos.md)
# and their ratio, then the smallest and median ratio. Targets: abstract >= 15x, physics >= 3x
# on every controller. ARGOS_TIMES=FILE takes the ARGoS3 times from FILE instead, rows
# `label,mission,seed,score,wall_seconds` (`#` lines skipped): the reference stack timed in the
# same sitting (docs/argos.md says how it is built; docs/speed.md how it was timed).
#   bash bench/bench_argos_speed.sh [PROFILE] [build/release/apps/habanero]
set -euo pipefail
cd "$(dirname "$0")/.."
profile=${1:-abstract}
bin=${2:-build/release/apps/habanero}
seeds=${SEEDS:-5}
data=tests/data/argos
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
grep -v '^[[:space:]]*#' "$data/controllers.txt" | grep -v '^[[:space:]]*$' > "$work/controllers"
echo "label,mission,ours_median_s,argos_median_s,ratio"
for table in "$data"/*.csv; do
  mission=$(basename "$table" .csv)
  [ "$mission" = controllers ] && continue
  while IFS= read -r line; do
    label=${line%%:*}
    fsm=${line#*: }
    grep -q "^$label," "$table" || continue
    for seed in $(seq 1 "$seeds"); do
      # Bash's own clock (no process started to read it, as the ARGoS3 times were taken around
      # the run's process only); $(date) would add the fork of a subshell, about 10 ms.
      s=$EPOCHREALTIME
      "$bin" simulate --mission "$mission" --profile "$profile" --seed "$seed" --fsm "$fsm" \
        > /dev/null 2>&1
      e=$EPOCHREALTIME
      echo "$e - $s" | bc
    done > "$work/t"
    ours=$(sort -g "$work/t" | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}')
    if [ -n "${ARGOS_TIMES:-}" ]; then
      times=$(grep -v '^#' "$ARGOS_TIMES" | grep "^$label,$mission," | cut -d, -f5)
    else
      times=$(grep "^$label," "$table" | cut -d, -f4)
    fi
    argos=$(echo "$times" | grep -v NA | sort -g |
      awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}')
    echo "$label,$mission,$ours,$argos,$(echo "scale=1; $argos / $ours" | bc)"
  done < "$work/controllers"
done | tee "$work/rows"
tail -n +1 "$work/rows" | cut -d, -f5 | sort -g | awk '{a[NR] = $1} END {print "ratio: smallest " a[1] ", median " ((NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2) ", largest " a[NR] " over " NR " controller-mission pairs"}'
