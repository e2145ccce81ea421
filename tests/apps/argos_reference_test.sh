#!/usr/bin/env bash
# The abstract profile against the ARGoS3 reference tables (tests/data/argos/, docs/argos.md),
# on a subset of the controllers: every pair must have its median within 10 % of the
# original's (RENDEZVOUS POINT: within 1 point) and a two-sided Mann-Whitney test of the 20
# seeds against the original's 20 that does not reject at 1 %.
set -euo pipefail
habanero=$1
repo=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
HABANERO=$habanero OUT=$work CHECK=1 JOBS=2 LABELS="$ARGOS_LABELS" \
  bash "$repo/scripts/argos-compare.sh" abstract 2> "$work/stderr" | tail -n 3
