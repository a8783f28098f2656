#!/usr/bin/env bash
# Do two builds render the same pictures? Renders the course's Test1-3 (the seed's files)
# with the path tracer, Whitted and normals at 320x180, 4 spp, with each binary, and compares
# the PNGs byte for byte. For refactors that must not change a pixel:
#     cp target/release/raytracer /tmp/before     # then change, rebuild
#     bash scripts/same_images.sh /tmp/before target/release/raytracer
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -ne 2 ]; then
  echo "usage: scripts/same_images.sh BIN_A BIN_B" >&2
  exit 2
fi
a=$1 b=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
differ=0
for t in Test1 Test2 Test3; do
  for integrator in path whitted normals; do
    for bin in a b; do
      exe=$a; [ $bin = b ] && exe=$b
      "$exe" render "../shared/scenes/seed-ascii/$t.txt" -o "$work/$t-$integrator-$bin.png" \
        --integrator $integrator --resolution 320x180 --spp 4 --quiet
    done
    if cmp -s "$work/$t-$integrator-a.png" "$work/$t-$integrator-b.png"; then
      echo "same    $t $integrator"
    else
      echo "DIFFER  $t $integrator"
      differ=1
    fi
  done
done
exit $differ
