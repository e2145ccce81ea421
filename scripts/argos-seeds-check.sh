#!/usr/bin/env bash
# The abstract profile against ARGoS3 on a second set of seeds (docs/argos.md, "Another 20
# seeds"): for each pair of tests/data/argos/seeds-21-40/scores.csv, ours on seeds 1-40 (with the
# comparison's overrides, as scripts/argos-compare.sh), then, per pair, the ratio of medians (the
# difference in RENDEZVOUS POINT) and the two-sided Mann-Whitney p on seeds 1-20 (the tables),
# on seeds 21-40, ARGoS3 21-40 against ARGoS3 1-20, and all 40. Needs R (Rscript).
#   bash scripts/argos-seeds-check.sh [build/release/apps/habanero]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/release/apps/habanero}
data=tests/data/argos
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
grep -v '^#' "$data/seeds-21-40/scores.csv" > "$work/argos.csv"
for m in decision-making rendezvous-point aggregation stop; do
  grep -v '^#' "$data/$m.csv" | tail -n +2 | awk -F, -v m="$m" '{print $1 "," m "," $2 "," $3}'
done >> "$work/argos.csv"
overrides() {
  case $1 in
    aggregation) echo "--set mission.objective.normalisation=robots" ;;
    decision-making) echo "--set mission.lights.group[0].off_min=85 --set mission.lights.group[1].off_min=85" ;;
  esac
}
echo "label,mission,seed,score" > "$work/ours.csv"
grep -v '^#' "$data/seeds-21-40/scores.csv" | tail -n +2 | cut -d, -f1,2 | sort -u | while IFS=, read -r label mission; do
  fsm=$(grep "^$label: " "$data/controllers.txt" | cut -d' ' -f2-)
  for seed in $(seq 1 40); do
    # shellcheck disable=SC2046
    score=$("$bin" simulate --mission "$mission" --profile abstract --seed "$seed" --fsm "$fsm" \
      $(overrides "$mission") --json 2> /dev/null | sed -n 's/.*"score":\([^,}]*\).*/\1/p')
    echo "$label,$mission,$seed,$score"
  done
done >> "$work/ours.csv"
Rscript - "$work/argos.csv" "$work/ours.csv" <<'R'
args <- commandArgs(TRUE)
a <- read.csv(args[1]); o <- read.csv(args[2])
f <- function(x) sprintf("%.3g", x)
cat("label,mission,1-20 ours/argos,p,21-40 ours/argos,p,argos 21-40/argos 1-20,p,1-40 ours/argos,p\n")
for (k in unique(paste(o$label, o$mission))) {
  lab <- sub(" .*", "", k); m <- sub(".* ", "", k)
  A <- a[a$label == lab & a$mission == m, ]; O <- o[o$label == lab & o$mission == m, ]
  a1 <- A$score[A$seed <= 20]; a2 <- A$score[A$seed > 20]
  o1 <- O$score[O$seed <= 20]; o2 <- O$score[O$seed > 20]
  cmp <- function(x, y) if (m == "rendezvous-point") f(median(y) - median(x)) else f(median(y) / median(x))
  p <- function(x, y) f(suppressWarnings(wilcox.test(x, y, exact = FALSE)$p.value))
  cat(paste(lab, m, cmp(a1, o1), p(a1, o1), cmp(a2, o2), p(a2, o2), cmp(a1, a2), p(a1, a2),
            cmp(c(a1, a2), c(o1, o2)), p(c(a1, a2), c(o1, o2)), sep = ","), "\n")
}
R
