#!/usr/bin/env bash
# The main job on the bundled example (examples/duck, a real COLLADA scene): set up, build,
# show the scene tree and its stream split, encode it to one MPEG-4 Part 25 MP4 (SC3DMC mesh
# stream, PNG texture stream, gzip'd COLLADA scene description), list the MP4's tracks, decode the
# scene straight from the streams, write it back as X3D and glTF, draw it with p25play (headless,
# out/demo/duck.png; the README's picture), and print the sizes, the ratio and the geometric
# error of the round trip.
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
echo
echo "== p25enc -i $in -o $out/duck.mp4"
"$bin/p25enc" -i "$in" -o "$out/duck.mp4" --report "$out/duck.report.json"
echo
echo "== p25info $out/duck.mp4"
"$bin/p25info" "$out/duck.mp4"
echo
echo "== p25dec -i $out/duck.mp4 -o $out/duck.x3d -o $out/duck.gltf --md5"
"$bin/p25dec" -i "$out/duck.mp4" -o "$out/duck.x3d" -o "$out/duck.gltf" --md5
echo
if [ -x "$bin/p25play" ]; then
  echo "== p25play $out/duck.mp4 --output $out/duck.png   (the scene rebuilt from the streams, drawn headless)"
  "$bin/p25play" "$out/duck.mp4" --output "$out/duck.png"
  echo
fi
echo "== p25diff $in $out/duck.mp4   (surface distance of the round trip)"
"$bin/p25diff" --samples 200000 "$in" "$out/duck.mp4"
echo
xml=$(stat -c %s "$in"); png=$(stat -c %s examples/duck/duckCM.png); mp4=$(stat -c %s "$out/duck.mp4")
awk -v x="$xml" -v p="$png" -v m="$mp4" 'BEGIN {
  printf "sizes: COLLADA %d bytes + PNG %d bytes = %d bytes -> MP4 %d bytes (%.1f:1; %.1f:1 without the texture, which travels unchanged)\n",
    x, p, x + p, m, (x + p) / m, x / (m - p) }'
