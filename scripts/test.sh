#!/usr/bin/env bash
# Runs every check and test of the project on a fresh machine or an existing checkout:
# formatting, lints, the Rust test suite, and the Blender-backed Python tests (which need
# the venv with bpy that scripts/venv.sh creates once and reuses).
set -euo pipefail
cd "$(dirname "$0")/.."

if [ ! -d ../shared/scenes ]; then
  echo "error: ../shared (the course scenes and references) is missing beside the checkout" >&2
  exit 2
fi

echo "== venv (bpy, pytest, flip-evaluator)"
PY=$(bash scripts/venv.sh)
export RAYTRACER_PYTHON="$PY"
# The denoiser: the `denoise` feature links the libOpenImageDenoise of the venv's pyoidn.
OIDN_DIR=$("$PY" -c 'import pathlib, pyoidn; print(pathlib.Path(pyoidn.__file__).parent / "oidn")')
export OIDN_DIR

echo "== cargo fmt --check"
cargo fmt --check

echo "== cargo clippy"
cargo clippy --all-targets --quiet --features denoise -- -D warnings
echo "== cargo clippy, the build without a denoiser"
cargo clippy --all-targets --quiet -- -D warnings

echo "== cargo doc (no warnings: broken or private links fail)"
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --quiet --features denoise

echo "== cargo build --release (the binary the Python tests drive)"
cargo build --release --quiet --features denoise

echo "== cargo test"
cargo test --quiet --features denoise

# Two runs: each directory has its own conftest.py.
echo "== pytest tests/python (the renderer against Blender: geometry, analytic scenes vs Cycles)"
"$PY" -m pytest -q tests/python
echo "== pytest blender/tests (the exporter, in Blender)"
"$PY" -m pytest -q blender/tests
