#!/usr/bin/env bash
# Installs the PyPI LAMMPS (lammps[mpi], GRANULAR + OPENMP) into a virtualenv and prints where
# its `lmp` is. Idempotent: a second call with a working install returns at once.
#
#   HOPPER_FIT_LAMMPS_VENV   venv folder (default: <repo>/.venv-lammps)
#   HOPPER_FIT_LAMMPS_SPEC   pip requirement (default: lammps[mpi]==2025.7.22.4.0)
#                            (2025.7.22.0.0 is yanked: "MPI is broken", no mpi extra)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/.." && pwd)"
venv="${HOPPER_FIT_LAMMPS_VENV:-$repo/.venv-lammps}"
spec="${HOPPER_FIT_LAMMPS_SPEC:-lammps[mpi]==2025.7.22.4.0}"

# shellcheck source=lammps_env.sh
source "$here/lammps_env.sh"

if lammps_works "$venv"; then
    echo "lmp: $venv/bin/lmp (already installed)"
    exit 0
fi

python="${PYTHON:-python3}"
if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet "$spec"

if ! lammps_works "$venv"; then
    echo "error: $venv/bin/lmp was installed but does not run (LD_LIBRARY_PATH=$LD_LIBRARY_PATH)" >&2
    exit 1
fi
echo "lmp: $venv/bin/lmp"
