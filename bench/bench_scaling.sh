#!/usr/bin/env bash
# Cost per robot-step against the number of robots (issue 22): the physics profile on the open
# 20 x 20 m floor, every robot exploring and laying the thick trail, 60 s, seed 1, placed
#   free: in a disc of 2.5 m radius (they rarely meet),
#   pile: in a disc whose floor they cover a quarter of (the densest the start placement fills
#         reliably): they meet and push each other from the start.
# Prints microseconds per robot-step and the ratio to 8 robots (1.0 = linear cost). Plain timed
# runs, best of 3 (a shared machine slows some runs); not a test.
#   bash bench/bench_scaling.sh [BUILD_DIR]
set -euo pipefail
bin="${1:-build/release}/apps/habanero"
[ -x "$bin" ] || { echo "bench_scaling: no $bin (build first)" >&2; exit 2; }
fsm="--nstates 1 --s0 0 --rwm0 50 --phe0 2"
printf '%-5s %6s %14s %9s\n' layout robots us/robot-step vs-8
for layout in free pile; do
  base=""
  for n in 8 25 50 100; do
    if [ "$layout" = free ]; then r=2.5; else r=$(python3 -c "import math; print(round(math.sqrt($n * 0.0043 / 0.25 / math.pi), 3))"); fi
    best=""
    for k in 1 2 3; do
      w=$("$bin" simulate --mission open --robots "$n" --duration 60 --fsm "$fsm" --seed 1 \
            --set mission.start.half_x="$r" --set mission.start.half_y="$r" --json |
          python3 -c "import json,sys; d=json.load(sys.stdin); print(1e6 * d['wall_seconds'] / (d['steps'] * d['robots']))")
      best=$(python3 -c "print(min(float('$w'), float('${best:-inf}')))")
    done
    [ -n "$base" ] || base=$best
    printf '%-5s %6d %14.2f %9.2f\n' "$layout" "$n" "$best" "$(python3 -c "print($best / $base)")"
  done
done
