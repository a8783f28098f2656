#!/usr/bin/env bash
# Create (once) and reuse the Python venv the tests need: Blender as a module (bpy), pytest,
# numpy, NVIDIA's FLIP, OpenEXR (to read multilayer EXRs) and Intel's Open Image Denoise (pyoidn,
# whose libOpenImageDenoise the `denoise` build links) and Dask distributed (the farm driver's
# engine, tests/python/test_farm.py). Prints the venv's python path on stdout.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
venv="${RAYTRACER_VENV:-$root/.venv}"
stamp="$venv/.raytracer-deps-v3"
if [ ! -f "$stamp" ]; then
  python3 -m venv "$venv" >&2
  "$venv/bin/python" -m pip install --quiet --upgrade pip >&2
  "$venv/bin/python" -m pip install --quiet bpy==5.0.1 pytest numpy pillow flip-evaluator OpenEXR pyoidn==2.5.1.0 \
    "dask[distributed]==2026.11.0" >&2
  touch "$stamp"
fi
# The farm driver (farm/raytracer_farm) is importable from the venv, wherever the checkout is.
site=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
echo "$root/farm" > "$site/raytracer-farm.pth"
echo "$venv/bin/python"
