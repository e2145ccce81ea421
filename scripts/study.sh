#!/usr/bin/env bash
# The paper's protocol as one command (docs/study.md): for every mission and method, K designs
# made in the design profile; every design, the hand-made FSM of models/designs/ and Random-Walk
# assessed in the design model and in "reality"; then `habanero report`: per mission notched box
# plots (thin: design model, thick: reality) and paired Wilcoxon tests, across missions the
# Friedman ranks (Fig. 5e), and the drop of each method.
#
# Environment (defaults in brackets):
#   MISSIONS  [aggregation decision-making rendezvous-point stop]
#   METHODS   [habanero evopheromone]  a method with the suffix -noise (habanero-noise) is
#                          designed with noise injection: design --perturb INJECT
#   INJECT    [models/perturbations/mild.xml]  the perturbation file of -noise methods
#   K         [3]          designs per method and mission (design seeds 1..K)
#   BUDGET    [5000]       simulation runs per design
#   PROFILE   [abstract]   the design model's fidelity profile
#   RUNS      [1]          assessment runs per design and side (the paper: 1)
#   REALITY   [physics]    physics | abstract (the other profile) | ensemble (pseudo-realities)
#   PERTURB   [models/perturbations/mild.xml]  with REALITY=ensemble (a held-out ensemble:
#                          another file than INJECT, e.g. models/perturbations/held-out.xml)
#   COUNT     [10]         realities with REALITY=ensemble
#   JOBS      [nproc]      parallel simulations
#   OUT       [out/study]  (the report: OUT/report-physics/, OUT/report-ensemble-NAME/ with
#                          NAME the perturbation file's name)
#   OPTIONS   []           mission options for every run (e.g. "--robots 4")
#   HABANERO  [build/release/apps/habanero] the program (built if it is the default and missing)
# Design k of a method is assessed on seeds 100000 k + 1 .. 100000 k + RUNS (the hand FSM and
# Random-Walk count as K "designs" too, so every method has K x RUNS values per side). Finished
# designs and assessments in OUT are kept: run it again to continue.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${HABANERO:-build/release/apps/habanero}
[ -x "$bin" ] || bash scripts/build.sh >&2
read -r -a extra <<< "${OPTIONS:-}"
missions=${MISSIONS:-aggregation decision-making rendezvous-point stop}
methods=${METHODS:-habanero evopheromone}
K=${K:-3}
budget=${BUDGET:-5000}
profile=${PROFILE:-abstract}
runs=${RUNS:-1}
reality=${REALITY:-physics}
perturb=${PERTURB:-models/perturbations/mild.xml}
inject=${INJECT:-models/perturbations/mild.xml}
rname=$(basename "$perturb" .xml)
count=${COUNT:-10}
jobs=${JOBS:-$(nproc)}
out=${OUT:-out/study}
case "$reality" in
  physics|abstract|ensemble) ;;
  *) echo "study: REALITY must be physics, abstract or ensemble, not '$reality'" >&2; exit 2 ;;
esac
if [ "$reality" = "$profile" ]; then
  echo "study: REALITY=$reality is the design profile itself" >&2; exit 2
fi
mkdir -p "$out/designs" "$out/assess"
started=$(date +%s)

# 1. Designs.
for m in $missions; do
  for method in $methods; do
    for k in $(seq 1 "$K"); do
      d=$out/designs/$m-$method-$k
      base=${method%-noise}
      noise=()
      [ "$base" != "$method" ] && noise=(--perturb "$inject")
      best=$d/best.txt
      [ "$base" = evopheromone ] && best=$d/best.nn
      if [ -f "$best" ]; then continue; fi
      echo "study: designing $m $method $k/$K ($budget runs, $profile profile)" >&2
      if [ -f "$d/design.json" ]; then
        "$bin" design --resume "$d" -j "$jobs" --quiet > /dev/null
      else
        "$bin" design --mission "$m" --method "$base" --budget "$budget" --seed "$k" \
          -j "$jobs" --profile "$profile" --quiet "${noise[@]}" "${extra[@]}" --out "$d" > /dev/null
      fi
    done
  done
done

realities=$out/realities-$rname
if [ "$reality" = ensemble ] && [ ! -f "$realities/realities.json" ]; then
  "$bin" realities --perturb "$perturb" --count "$count" --seed 1 --out "$realities"
fi

# 2. Assessment: one controllers file per (mission, method, k), labelled with the method.
for m in $missions; do
  for method in $methods hand random-walk; do
    for k in $(seq 1 "$K"); do
      name=$m-$method-$k
      list=$out/assess/$name.txt
      case "$method" in
        evopheromone*) echo "$method: nn:../designs/$name/best.nn" > "$list" ;;
        hand) echo "hand: $(grep -v '^#' "models/designs/$m.txt" | grep -v '^ *$' | head -n 1)" > "$list" ;;
        random-walk) echo "random-walk: random-walk" > "$list" ;;
        *) echo "$method: $(grep -v '^#' "$out/designs/$name/best.txt" | head -n 1)" > "$list" ;;
      esac
      seeds=$((100000 * k + 1))..$((100000 * k + runs))
      if [ "$reality" = ensemble ]; then
        g=$out/assess/$name-$rname
        [ -f "$g/gap.csv" ] && continue
        resume=()
        [ -f "$g/gap.json" ] && resume=(--resume)
        "$bin" gap --mission "$m" --profile "$profile" --controllers "$list" \
          --realities "$realities" --seeds "$seeds" -j "$jobs" --quiet "${extra[@]}" \
          --out "$g" "${resume[@]}"
      else
        for side in design reality; do
          csv=$out/assess/$name-$side.csv
          [ -f "$csv" ] && continue
          p=$profile
          [ "$side" = reality ] && p=$reality
          "$bin" evaluate --mission "$m" --profile "$p" --controllers "$list" --seeds "$seeds" \
            -j "$jobs" --quiet "${extra[@]}" --out "$csv"
        done
      fi
    done
  done
done

# 3. The report.
args=()
for m in $missions; do
  for method in $methods hand random-walk; do
    for k in $(seq 1 "$K"); do
      name=$m-$method-$k
      if [ "$reality" = ensemble ]; then
        args+=(--gap "$out/assess/$name-$rname")
      else
        args+=(--design "$out/assess/$name-design.csv" --reality "$out/assess/$name-reality.csv")
      fi
    done
  done
done
report=$out/report-$reality
[ "$reality" = ensemble ] && report=$out/report-ensemble-$rname
"$bin" report "${args[@]}" --out "$report" --force
echo "study: $(( $(date +%s) - started )) s; $report/report.md" >&2
