#!/usr/bin/env bash
# The main job on a small default: installs what is missing, builds, then runs a small design
# campaign: Iterated F-race designs AutoMoDe-Habanero control software for AGGREGATION with
# 1008 simulation runs of 60 s (the smallest budget irace allows for the Habanero space) on
# 8 physics-accurate e-pucks, assesses the design and Random-Walk on 10 held-out seeds of the
# full 180 s mission, prints both mean scores, and writes a video and a picture of the design.
# A few minutes on 2 cores. Environment: MISSION (default aggregation), BUDGET (1008), JOBS.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >&2
mission=${MISSION:-aggregation}
budget=${BUDGET:-1008}
jobs=${JOBS:-$(nproc)}
bin=build/release/apps/habanero
out=out/demo-$mission
rm -rf "$out"
mkdir -p "$out"
"$bin" design --mission "$mission" --budget "$budget" --seed 1 -j "$jobs" --duration 60 \
  --out "$out/design" > /dev/null
best=$(grep -v '^#' "$out/design/best.txt" | head -n 1)
printf '# designed by habanero design (%s)\ndesign: %s\nrandom-walk: random-walk\n' \
  "$out/design" "$best" > "$out/controllers.txt"
"$bin" evaluate --mission "$mission" --controllers "$out/controllers.txt" --seeds 1001..1010 \
  -j "$jobs" --out "$out/held-out.csv"
sense=$("$bin" simulate --mission "$mission" --controller random-walk --duration 0.1 --json |
        sed 's/.*"sense":"\([a-z]*\)".*/\1/')
awk -F, -v sense="$sense" -v mission="$mission" '
  NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
  { s[$col["label"]] += $col["score"]; n[$col["label"]]++ }
  END { printf "%s, held-out seeds 1001..1010, mean score (%s):\n", mission, sense;
        printf "  designed by Iterated F-race: %.1f\n  Random-Walk:                 %.1f\n",
               s["design"] / n["design"], s["random-walk"] / n["random-walk"] }' \
  "$out/held-out.csv"
"$bin" simulate --mission "$mission" --fsm "$best" --seed 1001 --video "$out/design.mp4" \
  --snapshot "$out/design.png" --json > "$out/design-run.json"
echo "design: $out/design/best.txt; video: $out/design.mp4; picture: $out/design.png" >&2
