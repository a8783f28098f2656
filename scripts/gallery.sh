#!/usr/bin/env bash
# Renders the README gallery (docs/gallery) with the current build: the course scenes
# exported by our exporter, then rendered by the path tracer (64 spp), Whitted (16 spp) and
# the normals integrator at 480x270, and the built-in default scene. The Cycles column
# (`TestN-cycles.png`) is the course's expected renders reduced to 480x270 and is left as it
# is. Run it after any change that alters the pictures (shading, film, view transform).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
python=$(bash scripts/venv.sh)
cargo build --release --quiet
rt=target/release/raytracer
out=docs/gallery
work=target/gallery
mkdir -p "$work" "$out"
size=480x270
for t in Test1 Test2 Test3; do
  "$python" blender/export_cli.py "../shared/scenes/course/$t.blend" "$work/$t.txt" --primitives analytic >/dev/null
  "$rt" render "$work/$t.txt" --integrator path --spp 64 --resolution $size -o "$out/$t-path.png" --quiet
  "$rt" render "$work/$t.txt" --integrator whitted --spp 16 --resolution $size -o "$out/$t-whitted.png" --quiet
  "$rt" render "$work/$t.txt" --integrator normals --resolution $size -o "$out/$t-normals.png" --quiet
done
"$rt" render --resolution $size -o "$out/default.png" --quiet
echo "gallery written to $out" >&2
