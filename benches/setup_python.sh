#!/usr/bin/env bash
# Makes .venv-bench (at the repo root, git-ignored) with the Python readers the benchmark compares against (OVITO and
# MDAnalysis from PyPI). Usage: benches/setup_python.sh [python3]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
py="${1:-python3}"
"$py" -m venv "$here/../.venv-bench"
"$here/../.venv-bench/bin/python" -m pip install --upgrade pip
"$here/../.venv-bench/bin/python" -m pip install -r "$here/requirements.txt"
"$here/../.venv-bench/bin/python" -c 'import ovito, MDAnalysis; print("ovito", ovito.version_string, "MDAnalysis", MDAnalysis.__version__)'
