#!/usr/bin/env bash
# Adds to conformance/suite.tsv every stream of golden.list that streams/ does not hold yet
# (made with p25enc, its MD5 from p25dec --md5), and a row for each Open3DGC reference stream in
# ../shared/reference/o3dgc not listed yet. Existing rows and stream files are never changed
# (docs/conformance.md, "Policy for format changes").
# Usage: conformance/make_golden.sh [BUILD_DIR]   (default build/release)
set -euo pipefail
# COLLADA descriptions of inputs without dates carry the writer's time: make it the epoch.
export SOURCE_DATE_EPOCH=0
cd "$(dirname "$0")"
build="$(cd .. && realpath "${1:-build/release}")"
enc="$build/tools/p25enc"
dec="$build/tools/p25dec"
shared="${P25_SHARED:-$(cd ../.. && pwd)/shared}"
mkdir -p streams
[ -f suite.tsv ] || printf '# file\tmd5\tsource\tflags\texercises\n' > suite.tsv
cp suite.tsv suite.tsv.tmp
listed() { cut -f1 suite.tsv | grep -qxF "$1"; }
added=0
while IFS='|' read -r out src flags what; do
  case "$out" in ''|'#'*) continue ;; esac
  listed "streams/$out" && continue
  if [ -e "streams/$out" ]; then echo "streams/$out exists but is not in suite.tsv" >&2; exit 1; fi
  # shellcheck disable=SC2086
  "$enc" -q --no-progress -i "$src" -o "streams/$out" $flags
  md5=$("$dec" -q -i "streams/$out" --md5 | cut -d" " -f1)
  printf '%s\t%s\t%s\t%s\t%s\n' "streams/$out" "$md5" "$src" "$flags" "$what" >> suite.tsv.tmp
  added=$((added + 1))
done < golden.list
if [ -d "$shared/reference/o3dgc" ]; then
  for f in "$shared"/reference/o3dgc/*.s3d; do
    name="shared:reference/o3dgc/$(basename "$f")"
    listed "$name" && continue
    md5=$("$dec" -q -i "$f" --md5 | cut -d" " -f1)
    printf '%s\t%s\t%s\t%s\t%s\n' "$name" "$md5" "-" "-" \
      "Open3DGC reference stream (decodes to the listed triangles: sc3dmc_interop_test)" >> suite.tsv.tmp
    added=$((added + 1))
  done
fi
mv suite.tsv.tmp suite.tsv
echo "conformance/suite.tsv: $added added, $(grep -vc '^#' suite.tsv) streams"
