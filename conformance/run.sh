#!/usr/bin/env bash
# Checks every stream of conformance/suite.tsv: p25dec --verify MD5 (canonical decode) and, for
# p25 golden streams, that p25enc still writes the same bytes from the same source and flags.
# With --external DIR it also decodes every .s3d/.mp4 in DIR and prints its MD5 (compared with
# DIR/<name>.md5 when that file exists). Fails loudly on any mismatch.
# Usage: conformance/run.sh [BUILD_DIR] [--external DIR]
set -uo pipefail
# COLLADA descriptions of inputs without dates carry the writer's time: make it the epoch.
export SOURCE_DATE_EPOCH=0
cd "$(dirname "$0")"
build="$(cd .. && realpath "${1:-build/release}")"
shift || true
external=""
if [ "${1:-}" = "--external" ]; then external="$2"; fi
dec="$build/tools/p25dec"
enc="$build/tools/p25enc"
shared="${P25_SHARED:-$(cd ../.. && pwd)/shared}"
fail=0; ok=0; skipped=0
tmpdir=$(mktemp -d); trap 'rm -rf "$tmpdir"' EXIT
while IFS=$'\t' read -r file md5 src flags what; do
  case "$file" in ''|'#'*) continue ;; esac
  path="$file"
  if [[ "$file" == shared:* ]]; then
    path="$shared/${file#shared:}"
    if [ ! -f "$path" ]; then
      if [ "${CI:-}" = "true" ]; then echo "MISSING (CI): $path"; fail=$((fail + 1)); else skipped=$((skipped + 1)); fi
      continue
    fi
  fi
  if ! "$dec" -q -i "$path" --verify "$md5" >/dev/null; then
    echo "MISMATCH: $file ($what)"; fail=$((fail + 1)); continue
  fi
  if [ "$src" != "-" ]; then
    out="$tmpdir/$(basename "$file")"
    # shellcheck disable=SC2086
    if ! "$enc" -q --no-progress -i "$src" -o "$out" $flags || ! cmp -s "$out" "$path"; then
      echo "ENCODER CHANGED: $file no longer re-encodes byte for byte ($src $flags)"; fail=$((fail + 1)); continue
    fi
  fi
  ok=$((ok + 1))
done < suite.tsv
if [ -n "$external" ]; then
  for f in "$external"/*.s3d "$external"/*.mp4; do
    [ -f "$f" ] || continue
    got=$("$dec" -q -i "$f" --md5 | cut -d" " -f1) && [ -n "$got" ] || { echo "DECODE FAILED: $f"; fail=$((fail + 1)); continue; }
    if [ -f "$f.md5" ] && [ "$(tr -d ' \n' < "$f.md5")" != "$got" ]; then
      echo "MISMATCH: $f"; fail=$((fail + 1))
    else
      echo "$got  $f"
    fi
  done
fi
echo "conformance: $ok ok, $fail failed, $skipped skipped (no ../shared)"
[ "$fail" -eq 0 ]
