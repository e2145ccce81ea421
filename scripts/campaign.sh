#!/usr/bin/env bash
# A design campaign as issue 5 measures it: for each mission, a Habanero design (Iterated F-race)
# and an EvoPheromone design (EvoStick) with the same budget, then each design, the hand-made
# FSM of models/designs/ and Random-Walk assessed on held-out seeds in both fidelity profiles.
# Designs already in OUT are kept (a campaign stopped half-way continues where it was; an
# interrupted design resumes from its journal), so the script can simply be run again.
#
# Environment (defaults in brackets):
#   MISSIONS  [aggregation decision-making rendezvous-point stop]
#   METHODS   [habanero evopheromone]
#   BUDGET    [5000]      simulation runs per design
#   PROFILE   [abstract]  fidelity profile the designs are made in
#   SEED      [1]         design seed
#   SEEDS     [1001..1020] held-out assessment seeds (design instances are 64-bit hashes: disjoint)
#   JOBS      [nproc]     parallel simulations
#   OUT       [out/campaign]
#   OPTIONS   []          mission options for every design and assessment (e.g. "--robots 4")
#   HABANERO  [build/release/apps/habanero] the program (built if it is the default and missing)
# Writes OUT/<mission>-<method>-<profile>/ (design folders), OUT/<mission>-controllers.txt,
# OUT/<mission>-assess-<profile>.csv (evaluate's rows) and prints, and writes to
# OUT/summary.csv, the mean score per mission, controller and assessment profile.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${HABANERO:-build/release/apps/habanero}
[ -x "$bin" ] || bash scripts/build.sh >&2
read -r -a extra <<< "${OPTIONS:-}"
missions=${MISSIONS:-aggregation decision-making rendezvous-point stop}
methods=${METHODS:-habanero evopheromone}
budget=${BUDGET:-5000}
profile=${PROFILE:-abstract}
seed=${SEED:-1}
seeds=${SEEDS:-1001..1020}
jobs=${JOBS:-$(nproc)}
out=${OUT:-out/campaign}
mkdir -p "$out"

for m in $missions; do
  for method in $methods; do
    d=$out/$m-$method-$profile
    best=$d/best.txt
    [ "$method" = evopheromone ] && best=$d/best.nn
    if [ -f "$best" ]; then
      echo "$d: done" >&2
      continue
    fi
    echo "$d: designing ($method, $budget runs, $profile profile)" >&2
    start=$(date +%s)
    if [ -f "$d/design.json" ]; then
      "$bin" design --resume "$d" -j "$jobs" > /dev/null
    else
      "$bin" design --mission "$m" --method "$method" --budget "$budget" --seed "$seed" \
        -j "$jobs" --profile "$profile" "${extra[@]}" --out "$d" > /dev/null
    fi
    echo "$d: $(( $(date +%s) - start )) s" >&2
  done
done

summary=$out/summary.csv
echo "mission,controller,design_profile,assessment_profile,seeds,mean_score,sense" > "$summary.tmp"
for m in $missions; do
  list=$out/$m-controllers.txt
  names=()
  {
    echo "# $m: designs ($profile profile, budget $budget, seed $seed), hand FSM, Random-Walk"
    # Each line labelled with its controller's name: evaluate's rows carry the label.
    for method in $methods; do
      if [ "$method" = evopheromone ]; then
        echo "$method: nn:$m-$method-$profile/best.nn"
      else
        echo "$method: $(grep -v '^#' "$out/$m-$method-$profile/best.txt" | head -n 1)"
      fi
    done
    echo "hand: $(grep -v '^#' "models/designs/$m.txt" | grep -v '^ *$' | head -n 1)"
    echo "random-walk: random-walk"
  } > "$list"
  for method in $methods; do names+=("$method"); done
  names+=(hand random-walk)
  sense=$("$bin" simulate --mission "$m" --controller random-walk --duration 0.1 --json |
          sed 's/.*"sense":"\([a-z]*\)".*/\1/')
  for assess in abstract physics; do
    csv=$out/$m-assess-$assess.csv
    echo "$m: assessing on seeds $seeds in the $assess profile" >&2
    "$bin" evaluate --mission "$m" --controllers "$list" --seeds "$seeds" -j "$jobs" \
      --profile "$assess" "${extra[@]}" --out "$csv"
    # evaluate's columns found by name in its header (label, score, ...).
    awk -F, -v m="$m" -v names="${names[*]}" -v dp="$profile" -v ap="$assess" -v sense="$sense" \
      'BEGIN { k = split(names, name, " ") }
       NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
       { s[$col["label"]] += $col["score"]; n[$col["label"]]++ }
       END { for (c = 1; c <= k; c++)
               if (name[c] in n)
                 printf "%s,%s,%s,%s,%d,%.2f,%s\n", m, name[c],
                        (name[c] == "hand" || name[c] == "random-walk") ? "-" : dp,
                        ap, n[name[c]], s[name[c]] / n[name[c]], sense }' \
      "$csv" >> "$summary.tmp"
  done
done
mv "$summary.tmp" "$summary"
column -s, -t "$summary"
if command -v Rscript > /dev/null; then
  Rscript scripts/campaign-plot.R "$out" "$methods hand random-walk" > /dev/null
  echo "box plots: $out/<mission>.png; paired Wilcoxon tests: $out/tests.csv" >&2
fi
