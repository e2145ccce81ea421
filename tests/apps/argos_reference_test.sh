#!/usr/bin/env bash
# The abstract profile against the ARGoS3 reference tables (tests/data/argos/, docs/argos.md),
# on the subset of controllers in ARGOS_LABELS: every pair must have its median within 10 % of
# the original's (RENDEZVOUS POINT: within 1 point) and a two-sided Mann-Whitney test of the 20
# seeds against the original's 20 that does not reject at 1 %.
set -euo pipefail
habanero=$1
repo=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if HABANERO=$habanero OUT=$work CHECK=1 JOBS=2 LABELS="$ARGOS_LABELS" \
  bash "$repo/scripts/argos-compare.sh" abstract > "$work/out" 2> "$work/err"; then
  tail -n 1 "$work/out"
else
  cat "$work/out"
  grep -v '^evaluate: ' "$work/err" || true
  exit 1
fi
