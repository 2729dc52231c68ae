#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan+UBSan) and runs each for a while.
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]     (default 60 s, every target)
# Seeds: fuzz/corpus/<target>/ or fuzz/<name>_seeds/ in the repository plus, when ../shared exists, the corpus files of
# the target's format. New inputs go to build/fuzz/corpus/<target>/; crashes to
# build/fuzz/crashes/<target>/ (turn each into a tests/regress/ case with its fix).
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${1:-60}"
shift || true
shared="${P25_SHARED:-$(cd .. && pwd)/shared}"
CC=clang CXX=clang++ cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DP25_BUILD_FUZZERS=ON -DP25_SANITIZE=address,undefined -DP25_BUILD_TESTS=OFF \
  -DP25_BUILD_TOOLS=OFF -DP25_BUILD_BENCH=OFF >/dev/null
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in fuzz/*_fuzzer.cc; do targets+=("$(basename "$f" .cc)"); done
fi
ninja -C build/fuzz -j"$(nproc)" "${targets[@]}" >/dev/null

seed_glob() {  # format-specific seed files from the shared corpus
  case "$1" in
    x3d_*) find "$shared/corpus/x3d" -iname '*.x3d' 2>/dev/null ;;
    collada_*) find "$shared/corpus/collada" -iname '*.dae' -size -200k 2>/dev/null ;;
    gltf_*) find "$shared/corpus/gltf" \( -name '*.gltf' -o -name '*.glb' \) 2>/dev/null ;;
    xmt_*) find "$shared/corpus/xmt" -name '*.xmt' 2>/dev/null ;;
    meshio_*) find "$shared/corpus/meshes" -name '*.obj' -size -2M 2>/dev/null ;;
    sc3dmc_*) find "$shared/reference/o3dgc" -name '*.s3d' -size -24k 2>/dev/null ;;
    bvh_*) find "$shared/corpus/bvh" -name '*.bvh' -size -200k 2>/dev/null ;;
    bba_*) find tests/data/bba -name '*.bba' 2>/dev/null ;;
    player_*) find fuzz/part25_decoder_seeds fuzz/mp4_demuxer_seeds -name '*.mp4' 2>/dev/null ;;
    *) ;;
  esac
}

status=0
for t in "${targets[@]}"; do
  work=build/fuzz/corpus/$t
  crashes=build/fuzz/crashes/$t
  mkdir -p "$work" "$crashes"
  for seeds in "fuzz/corpus/$t" "fuzz/${t%_fuzzer}_seeds"; do
    [ -d "$seeds" ] && cp -n "$seeds"/* "$work"/ 2>/dev/null || true
  done
  while IFS= read -r f; do cp -n "$f" "$work/" 2>/dev/null || true; done < <(seed_glob "$t")
  dict=()
  [ -f "fuzz/$t.dict" ] && dict=(-dict="fuzz/$t.dict")
  # Mesh-stream targets mutate faster on small inputs (session 2: 21 exec/s with 80 KB seeds and
  # a 262 KB cap, 216 exec/s for the round-trip target): cap them at 32 KB.
  max_len=262144
  case "$t" in sc3dmc_* | sva_* | qbcr_*) max_len=32768 ;; esac
  echo "== $t: ${secs}s"
  if ! ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1 \
      build/fuzz/fuzz/"$t" "$work" "${dict[@]}" -max_total_time="$secs" -rss_limit_mb=2048 \
      -max_len="$max_len" -timeout=20 -artifact_prefix="$crashes/" -print_final_stats=1 \
      2>build/fuzz/"$t".log; then
    echo "FAILED: $t (see build/fuzz/$t.log and $crashes)"
    tail -30 build/fuzz/"$t".log
    status=1
  fi
  grep -E "stat::number_of_executed_units|cov:" build/fuzz/"$t".log | tail -2 || true
done
exit $status
