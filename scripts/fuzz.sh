#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan+UBSan) and runs each for a while.
# Usage: scripts/fuzz.sh [--ci] [SECONDS_PER_TARGET] [TARGET...]
#   (default 60 s, every target; as many targets at once as the machine has cores, P25_FUZZ_JOBS)
#   campaign (default): a random seed, inputs kept in build/fuzz/corpus/<target>/ between runs;
#     every run appends a line per target to build/fuzz/ledger.tsv (date, target, seconds,
#     executions, edges) -- docs/fuzzing.md keeps the totals.
#   --ci: seed 1, no corpus reloading, and a fresh corpus of the repository's (and ../shared's)
#     seeds only, so every CI run starts alike. It is not fully reproducible (measured in session 5:
#     meshio_reader_fuzzer reaches 1,108-1,225 edges in the same 265,067 executions; pointer-keyed
#     containers and libxml2's randomised hashes steer coverage), so a CI run can still find a
#     new crash: run the campaigns before landing.
# Seeds: fuzz/corpus/<target>/ or fuzz/<name>_seeds/ in the repository plus, when ../shared
# exists, the corpus files of the target's format. Crashes go to build/fuzz/crashes/<target>/
# (turn each into a regression test with its fix).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=campaign
if [ "${1:-}" = "--ci" ]; then mode=ci; shift; fi
secs="${1:-60}"
shift || true
shared="${P25_SHARED:-$(cd .. && pwd)/shared}"
jobs="${P25_FUZZ_JOBS:-$(nproc 2>/dev/null || echo 1)}"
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
    collada_*) find "$shared/corpus/collada" \( -iname '*.dae' -o -iname '*.zae' \) -size -200k 2>/dev/null ;;
    gltf_*) find "$shared/corpus/gltf" \( -name '*.gltf' -o -name '*.glb' \) 2>/dev/null ;;
    xmt_*) find "$shared/corpus/xmt" -name '*.xmt' 2>/dev/null ;;
    meshio_*) find "$shared/corpus/meshes" -name '*.obj' -size -2M 2>/dev/null ;;
    sc3dmc_*) find "$shared/reference/o3dgc" conformance/streams -name '*.s3d' -size -24k 2>/dev/null ;;
    part25_*) find conformance/streams -name '*.mp4' -size -64k 2>/dev/null ;;
    bvh_*) find "$shared/corpus/bvh" -name '*.bvh' -size -200k 2>/dev/null ;;
    bba_*) find tests/data/bba -name '*.bba' 2>/dev/null ;;
    player_*) find fuzz/part25_decoder_seeds fuzz/mp4_demuxer_seeds conformance/streams -name '*.mp4' -size -64k 2>/dev/null ;;
    *) ;;
  esac
}

# Runs one target; its log is build/fuzz/<tag><t>.log, its result line build/fuzz/<tag><t>.result
# (tag "ci-" in --ci mode, so a CI-style run beside a campaign touches none of its files).
tag=""
[ $mode = ci ] && tag="ci-"
run_target() {
  local t=$1 work crashes opts=()
  work=build/fuzz/corpus/$t
  crashes=build/fuzz/crashes/$t
  if [ $mode = ci ]; then
    work=build/fuzz/ci-corpus/$t
    rm -rf "$work"
    opts=(-seed=1 -reload=0)
  fi
  mkdir -p "$work" "$crashes"
  for seeds in "fuzz/corpus/$t" "fuzz/${t%_fuzzer}_seeds"; do
    [ -d "$seeds" ] && cp -n "$seeds"/* "$work"/ 2>/dev/null || true
  done
  while IFS= read -r f; do cp -n "$f" "$work/" 2>/dev/null || true; done < <(seed_glob "$t")
  local dict=()
  [ -f "fuzz/$t.dict" ] && dict=(-dict="fuzz/$t.dict")
  # Mesh-stream targets mutate faster on small inputs (session 2: 21 exec/s with 80 KB seeds and
  # a 262 KB cap, 216 exec/s for the round-trip target): cap them at 32 KB.
  local max_len=262144
  case "$t" in sc3dmc_* | sva_* | qbcr_*) max_len=32768 ;; esac
  local start=$SECONDS rc=0
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1 \
    build/fuzz/fuzz/"$t" "$work" "${dict[@]}" "${opts[@]}" -max_total_time="$secs" \
    -rss_limit_mb=2048 -max_len="$max_len" -timeout=20 -artifact_prefix="$crashes/" \
    -print_final_stats=1 2>build/fuzz/"$tag$t".log || rc=$?
  local execs edges
  execs=$(awk '/stat::number_of_executed_units/ { print $2 }' build/fuzz/"$tag$t".log | tail -1)
  edges=$(grep -oE "cov: [0-9]+" build/fuzz/"$tag$t".log | tail -1 | awk '{ print $2 }')
  printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$t" "$rc" "$((SECONDS - start))" "${execs:-0}" "${edges:-0}" \
    "${opts[*]}" >build/fuzz/"$tag$t".result
}

running=0
for t in "${targets[@]}"; do
  rm -f build/fuzz/"$tag$t".result
  run_target "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait -n || true
    running=$((running - 1))
  fi
done
wait || true

status=0
for t in "${targets[@]}"; do
  rc=missing took=0 execs=0 edges=0 opts=""
  if [ -f build/fuzz/"$tag$t".result ]; then
    IFS=$'\t' read -r _ rc took execs edges opts <build/fuzz/"$tag$t".result
  fi
  echo "== $t: ${took}s ${opts} -- ${execs} executions, ${edges} edges"
  if [ "$rc" != 0 ]; then
    echo "FAILED: $t (exit $rc; see build/fuzz/$tag$t.log and build/fuzz/crashes/$t)"
    grep -E "ERROR|runtime error|SUMMARY|Test unit written|^Base64" build/fuzz/"$tag$t".log 2>/dev/null | head -20 || true
    status=1
  fi
  if [ $mode = campaign ]; then
    printf '%s\t%s\t%s\t%s\t%s\n' "$(date -u +%F)" "$t" "$took" "$execs" "$edges" \
      >>build/fuzz/ledger.tsv
  fi
done
exit $status
