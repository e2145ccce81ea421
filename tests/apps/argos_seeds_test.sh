#!/usr/bin/env bash
# scripts/argos-seeds-check.sh on two controllers (docs/argos.md, "Another 20 seeds"):
# - the abstract profile starts the robots where ARGoS3 does for every seed, so `stop` in
#   DECISION MAKING (robots that never move) scores the original's value on each of the 40 seeds;
# - with the original's acceleration lag (profile.dynamics.enabled=true), `sampled-16` in STOP,
#   3-4 % below the original over 40 seeds without it, agrees with it: median within 10 % and a
#   two-sided Mann-Whitney test of 40 against 40 seeds that does not reject at 1 %.
set -euo pipefail
habanero=$1
repo=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() {  # OUT-name, then environment assignments
  local name=$1; shift
  if ! env "$@" OUT="$work/$name" JOBS=2 bash "$repo/scripts/argos-seeds-check.sh" "$habanero" \
    > "$work/$name.txt" 2> "$work/$name.err"; then
    cat "$work/$name.txt" "$work/$name.err"
    exit 1
  fi
}
# A label without a pair is refused, by name, before any run.
if LABELS="stop no-such-controller" OUT="$work/bad" bash "$repo/scripts/argos-seeds-check.sh" \
  "$habanero" > /dev/null 2> "$work/bad.err"; then
  echo "a label without a pair was accepted"; exit 1
fi
grep -q "no pair of 'no-such-controller'" "$work/bad.err" || { cat "$work/bad.err"; exit 1; }
[ ! -e "$work/bad/ours.csv" ] || { echo "runs started for a refused label"; exit 1; }
run plain LABELS="stop sampled-16"
grep -q '^8 pairs;' "$work/plain.txt" || { echo "expected 8 pairs:"; cat "$work/plain.txt"; exit 1; }
# argos.csv and ours.csv: label,mission,seed,score
awk -F, 'FNR == 1 { next }
  NR == FNR { if ($1 == "stop" && $2 == "decision-making") a[$3] = $4; next }
  $1 == "stop" && $2 == "decision-making" {
    n++
    if (!($3 in a) || a[$3] + 0 != $4 + 0) { bad++; print "seed " $3 ": ours " $4 ", ARGoS3 " a[$3] }
  }
  END { print n + 0 " seeds of stop in DECISION MAKING compared, " bad + 0 " differ"; if (n != 40 || bad) exit 1 }' \
  "$work/plain/argos.csv" "$work/plain/ours.csv"
run lag LABELS="sampled-16" SET="profile.dynamics.enabled=true"
# shellcheck disable=SC2016  # R code, not shell
Rscript -e '
t <- read.csv(commandArgs(TRUE)[1]); r <- t[t$label == "sampled-16" & t$mission == "stop", ]
cat(sprintf("sampled-16 in STOP with the lag, 40 seeds: ours/ARGoS3 %.3f, p %.3g\n", r$s1_40_median, r$s1_40_p))
if (nrow(r) != 1 || !r$s1_40_median_ok || !r$s1_40_test_ok) quit(status = 1)' "$work/lag/pairs.csv"
