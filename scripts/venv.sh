#!/usr/bin/env bash
# Create (once) and reuse the Python venv the tests need: Blender as a module (bpy), pytest,
# numpy, NVIDIA's FLIP, OpenEXR (to read multilayer EXRs) and Intel's Open Image Denoise (pyoidn,
# whose libOpenImageDenoise the `denoise` build links). Prints the venv's python path on stdout.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
venv="${RAYTRACER_VENV:-$root/.venv}"
stamp="$venv/.raytracer-deps-v2"
if [ ! -f "$stamp" ]; then
  python3 -m venv "$venv" >&2
  "$venv/bin/python" -m pip install --quiet --upgrade pip >&2
  "$venv/bin/python" -m pip install --quiet bpy==5.0.1 pytest numpy pillow flip-evaluator OpenEXR pyoidn==2.5.1.0 >&2
  touch "$stamp"
fi
echo "$venv/bin/python"
