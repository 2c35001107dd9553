#!/usr/bin/env bash
# The facefit vs trimesh comparison of docs/PERFORMANCE.md in one command:
#   benches/compare/run.sh [--quick] [compare.py options]
# Builds facefit (release, no GUI), makes a virtual environment in benches/compare/.venv with trimesh, scipy, rtree,
# numpy and matplotlib from PyPI (once), then runs compare.py, which writes benches/compare/results/, the table of
# docs/PERFORMANCE.md and docs/images/performance-time.png.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"
cargo build --release --no-default-features --quiet
if [ ! -x "$here/.venv/bin/python" ]; then
    python3 -m venv "$here/.venv"
    "$here/.venv/bin/pip" install --quiet -r "$here/requirements.txt"
fi
# One core for every method: facefit's pipeline is single-threaded; pin numpy/scipy's BLAS pools the same way.
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
export FACEFIT="${CARGO_TARGET_DIR:-$root/target}/release/facefit"
doc=()
if [[ " $* " != *" --quick "* ]]; then
    # The full run also measures facefit's per-stage table (15k to 1.9M triangles) for docs/PERFORMANCE.md.
    mkdir -p "$here/results"
    "$FACEFIT" --quiet bench --json > "$here/results/bench.json"
    doc=(--doc docs/PERFORMANCE.md --plot docs/images/performance-time.png --bench "$here/results/bench.json")
fi
exec "$here/.venv/bin/python" "$here/compare.py" "${doc[@]}" "$@"
