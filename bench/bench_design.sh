#!/usr/bin/env bash
# Design-loop costs (issue: automatic design): racing and sampling overhead as a fraction of the
# simulation time, parallel efficiency with 2 threads and with 2 MPI worker ranks, and the
# projected wall time of the paper's 100,000-run design on this machine. Run it on an idle
# machine: bash bench/bench_design.sh [build/release/apps/habanero]
set -euo pipefail
bin=${1:-build/release/apps/habanero}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
args=(design --mission aggregation --budget 1008 --seed 3 --duration 20 --quiet)
t() { local s=$(date +%s.%N); "$@" > /dev/null; echo "$(date +%s.%N) - $s" | bc; }
t1=$(t "$bin" "${args[@]}" -j 1 --out "$work/j1")
t2=$(t "$bin" "${args[@]}" -j 2 --out "$work/j2")
tm=$(t mpirun -np 3 --oversubscribe "$bin" "${args[@]}" --out "$work/mpi")
runs=$(($(wc -l < "$work/j1/evaluations.csv") - 1))
grep overhead "$work/j1/summary.txt"
echo "runs: $runs (physics profile, 8 robots, 20 s each)"
echo "wall -j 1: $t1 s; -j 2: $t2 s; mpirun -np 3 (2 workers): $tm s"
echo "parallel efficiency -j 2: $(echo "scale=3; $t1 / (2 * $t2)" | bc)"
echo "parallel efficiency 2 MPI workers: $(echo "scale=3; $t1 / (2 * $tm)" | bc)"
echo "per run, -j 1: $(echo "scale=4; $t1 / $runs" | bc) s (20 s missions; a 180 s run costs ~9x)"
echo "projected 100,000-run design of 180 s runs on 2 cores: $(echo "scale=1; 9 * $t2 / $runs * 100000 / 3600" | bc) h"
