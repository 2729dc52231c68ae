#!/usr/bin/env bash
# The main job on the bundled example (examples/duck, a real COLLADA scene): set up, build, read
# the scene, print its node tree and its split into elementary streams, and write it back as X3D
# and glTF under out/demo/. (When the SC3DMC codec and the MP4 muxer land, this encodes the scene
# to MP4 and decodes it again.)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
echo "== build"
bash scripts/build.sh -DP25_BUILD_BENCH=OFF >/dev/null
bin=build/release/tools
in=examples/duck/duck.dae
out=out/demo
mkdir -p "$out"
echo "== p25info $in"
"$bin/p25info" "$in"
echo "== p25dec -i $in -o $out/duck.x3d -o $out/duck.gltf"
"$bin/p25dec" -i "$in" -o "$out/duck.x3d" -o "$out/duck.gltf"
echo "== sizes"
ls -l "$in" "$out"/duck.x3d "$out"/duck.gltf "$out"/*.bin 2>/dev/null | awk '{print $5, $9}'
