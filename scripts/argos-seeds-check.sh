#!/usr/bin/env bash
# The abstract profile against ARGoS3 on a second set of seeds (docs/argos.md, "Another 20
# seeds"): for every pair of tests/data/argos/seeds-21-40/scores.csv (ARGoS3 on seeds 21-40),
# ours on seeds 1-40 (with the comparison's overrides, as scripts/argos-compare.sh), then per
# pair the ratio of medians (the difference in RENDEZVOUS POINT) and the two-sided Mann-Whitney
# p on seeds 1-20 (the tables), on seeds 21-40, ARGoS3 21-40 against ARGoS3 1-20, and all 40;
# and per comparison how many pairs meet the abstract profile's two criteria (medians within
# 10 %, RENDEZVOUS POINT within 1 point; p >= 0.01). Needs R (Rscript).
#   bash scripts/argos-seeds-check.sh [build/release/apps/habanero]
# Environment: JOBS (2), OUT (a temporary folder, removed; set it to keep the tables:
# OUT/pairs.csv, OUT/summary.csv), SET (space-separated model overrides passed as --set to every
# run of ours, e.g. SET="profile.dynamics.enabled=true"), LABELS (a space-separated subset of
# the controllers' labels).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/release/apps/habanero}
data=tests/data/argos
jobs=${JOBS:-2}
[ -x "$bin" ] || bash scripts/build.sh
command -v Rscript > /dev/null || { echo "argos-seeds-check: needs Rscript (r-base-core)" >&2; exit 2; }
if [ -n "${OUT:-}" ]; then
  work=$OUT
  mkdir -p "$work"
else
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi
# The second set of seeds, restricted to LABELS if given.
grep -v '^#' "$data/seeds-21-40/scores.csv" > "$work/seeds-21-40.csv"
if [ -n "${LABELS:-}" ]; then
  for l in $LABELS; do
    grep -q "^$l," "$work/seeds-21-40.csv" || { echo "argos-seeds-check: no pair of '$l' in $data/seeds-21-40/scores.csv" >&2; exit 2; }
  done
  # (unquoted: the labels' spaces become one each)
  # shellcheck disable=SC2086
  { head -n 1 "$work/seeds-21-40.csv"
    grep -E "^($(echo $LABELS | tr ' ' '|'))," "$work/seeds-21-40.csv"; } > "$work/subset.csv"
  mv "$work/subset.csv" "$work/seeds-21-40.csv"
fi
cp "$work/seeds-21-40.csv" "$work/argos.csv"
for m in decision-making rendezvous-point aggregation stop; do
  grep -v '^#' "$data/$m.csv" | tail -n +2 | awk -F, -v m="$m" '{print $1 "," m "," $2 "," $3}'
done >> "$work/argos.csv"
# shellcheck source=scripts/argos-overrides.sh
source scripts/argos-overrides.sh
extra=()
for s in ${SET:-}; do extra+=(--set "$s"); done
# Ours: per mission, the pairs' controllers on seeds 1-40 in one evaluate call.
echo "label,mission,seed,score" > "$work/ours.csv"
for mission in $(tail -n +2 "$work/argos.csv" | cut -d, -f2 | sort -u); do
  awk -F, -v m="$mission" 'NR > 1 && $2 == m {print $1}' "$work/seeds-21-40.csv" |
    sort -u > "$work/labels-$mission.txt"
  [ -s "$work/labels-$mission.txt" ] || continue
  while read -r label; do grep "^$label: " "$data/controllers.txt"; done \
    < "$work/labels-$mission.txt" > "$work/controllers-$mission.txt"
  # shellcheck disable=SC2046
  "$bin" evaluate --mission "$mission" --profile abstract --controllers "$work/controllers-$mission.txt" \
    --seeds 1..40 -j "$jobs" --robots 8 --duration 180 $(argos_overrides "$mission") "${extra[@]}" \
    --out "$work/ours-$mission.csv" 2> "$work/evaluate-$mission.log" ||
    { grep -v '^evaluate: ' "$work/evaluate-$mission.log" >&2; exit 1; }
  # evaluate's columns: label, controller, seed, score, ...
  tail -n +2 "$work/ours-$mission.csv" | awk -F, -v m="$mission" '{print $1 "," m "," $3 "," $4}' \
    >> "$work/ours.csv"
done
Rscript - "$work/argos.csv" "$work/ours.csv" "$work" <<'R'
args <- commandArgs(TRUE)
a <- read.csv(args[1]); o <- read.csv(args[2]); out <- args[3]
source("scripts/argos-criteria.R")
a$score <- suppressWarnings(as.numeric(a$score))
f <- function(x) sprintf("%.3g", x)
pairs <- unique(paste(a$label[a$seed > 20], a$mission[a$seed > 20]))
rows <- list()
for (k in pairs) {
  lab <- sub(" .*", "", k); m <- sub(".* ", "", k)
  A <- a[a$label == lab & a$mission == m & !is.na(a$score), ]
  O <- o[o$label == lab & o$mission == m, ]
  a1 <- A$score[A$seed <= 20]; a2 <- A$score[A$seed > 20]
  o1 <- O$score[O$seed <= 20]; o2 <- O$score[O$seed > 20]
  # (x: the reference, y: the one compared with it)
  cmp <- function(x, y) if (m == "rendezvous-point") median(y) - median(x) else
    ifelse(median(x) == 0, NA, median(y) / median(x))
  ok <- function(x, y) {  # cmp() is the difference in RENDEZVOUS POINT, else the ratio
    v <- cmp(x, y)
    argos_median_ok(m, v, v)
  }
  p <- function(x, y) {
    q <- suppressWarnings(wilcox.test(x, y, exact = FALSE)$p.value)
    ifelse(is.na(q), 1, q)
  }
  r <- data.frame(label = lab, mission = m)
  for (c in list(list("s1_20", a1, o1), list("s21_40", a2, o2), list("argos", a1, a2),
                 list("s1_40", c(a1, a2), c(o1, o2)))) {
    r[[paste0(c[[1]], "_median")]] <- cmp(c[[2]], c[[3]])
    r[[paste0(c[[1]], "_p")]] <- p(c[[2]], c[[3]])
    r[[paste0(c[[1]], "_median_ok")]] <- ok(c[[2]], c[[3]])
    r[[paste0(c[[1]], "_test_ok")]] <- argos_test_ok(p(c[[2]], c[[3]]))
  }
  rows[[length(rows) + 1]] <- r
}
t <- do.call(rbind, rows)
write.csv(t, file.path(out, "pairs.csv"), row.names = FALSE)
cat("label,mission,1-20 ours/argos,p,21-40 ours/argos,p,argos 21-40/argos 1-20,p,1-40 ours/argos,p\n")
for (i in seq_len(nrow(t))) {
  cat(paste(t$label[i], t$mission[i], f(t$s1_20_median[i]), f(t$s1_20_p[i]), f(t$s21_40_median[i]),
            f(t$s21_40_p[i]), f(t$argos_median[i]), f(t$argos_p[i]), f(t$s1_40_median[i]),
            f(t$s1_40_p[i]), sep = ","), "\n")
}
names <- c(s1_20 = "ours vs ARGoS3, seeds 1-20 (the tables)", s21_40 = "ours vs ARGoS3, seeds 21-40",
           argos = "ARGoS3 21-40 vs ARGoS3 1-20", s1_40 = "ours vs ARGoS3, seeds 1-40")
s <- data.frame(comparison = character(), pairs = integer(), median_ok = integer(), test_ok = integer())
cat(sprintf("\n%d pairs; per comparison, pairs with medians within tolerance / Mann-Whitney not rejected at 1 %%:\n", nrow(t)))
for (c in names(names)) {
  mo <- sum(t[[paste0(c, "_median_ok")]]); to <- sum(t[[paste0(c, "_test_ok")]])
  cat(sprintf("  %-42s %3d / %3d, %3d / %3d\n", names[[c]], mo, nrow(t), to, nrow(t)))
  s[nrow(s) + 1, ] <- list(names[[c]], nrow(t), mo, to)
}
write.csv(s, file.path(out, "summary.csv"), row.names = FALSE)
R
