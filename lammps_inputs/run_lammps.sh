#!/usr/bin/env bash
# Runs a deck folder rendered by `hopper-fit deck` with the PyPI LAMMPS, in that folder
# (by convention run/<system>/<seed>/), so that log.lammps, count.txt and dumps land next to
# the deck.
#
#   run_lammps.sh DECK_DIR [-np N] [-omp T] [-- extra lmp arguments]
#
#   -np N    MPI ranks (mpirun from the venv's mpich); default 1, run without mpirun
#   -omp T   OpenMP threads per rank with the OMP suffix styles (-sf omp -pk omp T)
#   HOPPER_FIT_LAMMPS_VENV  venv folder (default <repo>/.venv-lammps); installed if missing
#   HOPPER_FIT_NICE         nice level for the run (default 10)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/.." && pwd)"
venv="${HOPPER_FIT_LAMMPS_VENV:-$repo/.venv-lammps}"
nice_level="${HOPPER_FIT_NICE:-10}"

usage() { echo "usage: $0 DECK_DIR [-np N] [-omp T] [-- lmp args]" >&2; exit 2; }
[ $# -ge 1 ] || usage
deck_dir="$1"; shift
np=1; omp=0; extra=()
while [ $# -gt 0 ]; do
    case "$1" in
        -np) [ $# -ge 2 ] || usage; np="$2"; shift 2 ;;
        -omp) [ $# -ge 2 ] || usage; omp="$2"; shift 2 ;;
        --) shift; extra=("$@"); break ;;
        *) usage ;;
    esac
done
[[ "$np" =~ ^[1-9][0-9]*$ ]] || { echo "error: -np wants a positive integer, got '$np'" >&2; exit 2; }
[[ "$omp" =~ ^[0-9]+$ ]] || { echo "error: -omp wants a non-negative integer, got '$omp'" >&2; exit 2; }

deck=""
for name in wedge.in chute.in; do
    if [ -f "$deck_dir/$name" ]; then deck="$name"; break; fi
done
[ -n "$deck" ] || { echo "error: $deck_dir has no wedge.in or chute.in (render one with hopper-fit deck)" >&2; exit 1; }
[ -f "$deck_dir/params.in" ] || { echo "error: $deck_dir/params.in is missing" >&2; exit 1; }

bash "$here/install_lammps.sh" >/dev/null
# shellcheck source=lammps_env.sh
source "$here/lammps_env.sh"
lammps_setenv "$venv"

args=(-in "$deck" -log log.lammps -nocite)
if [ "$omp" -gt 0 ]; then
    export OMP_NUM_THREADS="$omp"
    args+=(-sf omp -pk omp "$omp")
else
    export OMP_NUM_THREADS=1
fi
args+=("${extra[@]}")

cd "$deck_dir"
start=$(date +%s.%N)
if [ "$np" -gt 1 ]; then
    nice -n "$nice_level" mpirun -np "$np" lmp "${args[@]}"
else
    nice -n "$nice_level" lmp "${args[@]}"
fi
end=$(date +%s.%N)
echo "wall time: $(awk -v a="$start" -v b="$end" 'BEGIN{printf "%.1f", b-a}') s ($deck in $deck_dir, np=$np, omp=$omp)"
