#!/usr/bin/env bash
# Compares this project's profiles with the ARGoS3 reference tables (tests/data/argos/).
#
#   bash scripts/argos-compare.sh [PROFILE...]        (default: abstract physics)
#
# Runs every controller of tests/data/argos/controllers.txt on seeds 1..20 of every mission that
# has a table, 8 robots, 180 s, with the original loop functions' mission code reproduced by
# overrides (AGGREGATION: pair distances summed and divided by N; DECISION MAKING: lights off at
# U[85, 90] s), and prints per controller and mission: the ARGoS median, ours, their ratio, the
# difference, and the p-value of a two-sided Mann-Whitney test (R's wilcox.test, normal
# approximation with continuity and tie correction). Writes OUT/<profile>.csv (default OUT:
# out/argos-compare) and a summary of the acceptance counts. Environment: JOBS (2), OUT,
# MISSIONS (the tables present), LABELS (a space-separated subset of the controllers' labels),
# CHECK=1 (exit 1 unless every pair meets the abstract profile's tolerances), DATA (the tables'
# folder, tests/data/argos), HABANERO (build/release/apps/habanero), SET (space-separated
# model overrides passed as --set to every run, e.g. SET="profile.dynamics.enabled=true").
set -euo pipefail
cd "$(dirname "$0")/.."
profiles=("$@")
[ ${#profiles[@]} -gt 0 ] || profiles=(abstract physics)
bin=${HABANERO:-build/release/apps/habanero}
jobs=${JOBS:-2}
out=${OUT:-out/argos-compare}
data=${DATA:-tests/data/argos}
[ -x "$bin" ] || bash scripts/build.sh
command -v Rscript > /dev/null || { echo "argos-compare: needs Rscript (r-base-core)" >&2; exit 2; }
mkdir -p "$out"
missions=${MISSIONS:-$(for f in "$data"/*.csv; do basename "$f" .csv; done | grep -v '^controllers$' || true)}

# shellcheck source=scripts/argos-overrides.sh
source scripts/argos-overrides.sh

# The labelled controllers (evaluate names each row by its label).
grep -v '^[[:space:]]*#' "$data/controllers.txt" | grep -v '^[[:space:]]*$' > "$out/labelled.txt"
if [ -n "${LABELS:-}" ]; then
  for l in $LABELS; do
    grep -q "^$l: " "$out/labelled.txt" || { echo "argos-compare: no controller '$l'" >&2; exit 2; }
  done
  grep -E "^($(echo $LABELS | tr ' ' '|')): " "$out/labelled.txt" > "$out/subset.txt"
  mv "$out/subset.txt" "$out/labelled.txt"
fi
sed 's/: .*$//' "$out/labelled.txt" > "$out/labels.txt"

for profile in "${profiles[@]}"; do
  extra=()
  for s in ${SET:-}; do extra+=(--set "$s"); done
  for mission in $missions; do
    csv="$out/$profile-$mission.csv"
    if [ ! -s "$csv" ]; then
      # shellcheck disable=SC2046
      "$bin" evaluate --mission "$mission" --profile "$profile" --controllers "$out/labelled.txt" \
        --seeds 1..20 -j "$jobs" --robots 8 --duration 180 $(argos_overrides "$mission") \
        "${extra[@]}" --out "$csv" >&2
    fi
  done
  Rscript scripts/argos-compare.R "$data" "$out" "$profile" "$missions" "${CHECK:-0}"
done
