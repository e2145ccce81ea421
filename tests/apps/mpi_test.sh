#!/usr/bin/env bash
# The MPI backend on one machine: `mpirun -np 3 --oversubscribe habanero design` (rank 0 races,
# ranks 1-2 simulate) gives the same design and the same evaluation log as `-j 1`; a reality-gap
# study (`habanero gap`) under MPI writes the same gap.csv and report as with -j 1.
set -euo pipefail
habanero=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# CI runs as root; OpenMPI refuses root unless told otherwise.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# Under the sanitize preset, the ranks' leak check is off: Open MPI's plugins allocate and are
# unloaded before LeakSanitizer runs, so their leaks have no module name a suppression could
# match. Memory errors are still checked; the -j 1 run below keeps the leak check.
mpi_env=()
if [[ -n "${ASAN_OPTIONS:-}" ]]; then mpi_env=(-x "ASAN_OPTIONS=$ASAN_OPTIONS:detect_leaks=0"); fi
args=(design --mission stop --budget 1008 --seed 11 --profile abstract --duration 10 --quiet)
mpirun -np 3 --oversubscribe "${mpi_env[@]}" "$habanero" "${args[@]}" --out "$work/mpi" > /dev/null
"$habanero" "${args[@]}" -j 1 --out "$work/threads" > /dev/null
cmp "$work/mpi/evaluations.csv" "$work/threads/evaluations.csv"
cmp "$work/mpi/best.txt" "$work/threads/best.txt"
echo "mpirun -np 3 and -j 1: identical designs ($(($(wc -l < "$work/mpi/evaluations.csv") - 1)) evaluations)"
printf 'walk: random-walk\nexplore: --nstates 1 --s0 0 --rwm0 5 --phe0 0\n' > "$work/controllers.txt"
gap=(gap --mission aggregation --profile abstract --controllers "$work/controllers.txt"
     --perturb "$(dirname "$0")/../../models/perturbations/mild.xml" --count 3 --seeds 1..3
     --duration 20 --quiet)
mpirun -np 3 --oversubscribe "${mpi_env[@]}" "$habanero" "${gap[@]}" --out "$work/gap-mpi" > /dev/null
"$habanero" "${gap[@]}" -j 1 --out "$work/gap-threads" > /dev/null
cmp "$work/gap-mpi/gap.csv" "$work/gap-threads/gap.csv"
cmp "$work/gap-mpi/report.json" "$work/gap-threads/report.json"
echo "gap: mpirun -np 3 and -j 1: identical gap.csv ($(($(wc -l < "$work/gap-mpi/gap.csv") - 1)) runs)"
# Noise injection under MPI: the same design as one thread.
perturbed=(design --mission stop --budget 1008 --seed 11 --profile abstract --duration 10 --quiet
           --perturb "$(dirname "$0")/../../models/perturbations/mild.xml")
mpirun -np 3 --oversubscribe "${mpi_env[@]}" "$habanero" "${perturbed[@]}" --out "$work/pmpi" > /dev/null
"$habanero" "${perturbed[@]}" -j 1 --out "$work/pthreads" > /dev/null
cmp "$work/pmpi/evaluations.csv" "$work/pthreads/evaluations.csv"
cmp "$work/pmpi/draws.csv" "$work/pthreads/draws.csv"
echo "design --perturb: mpirun -np 3 and -j 1: identical designs"
