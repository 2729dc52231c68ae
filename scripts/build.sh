#!/usr/bin/env bash
# Configures and builds p25. Usage: scripts/build.sh [--asan] [extra cmake args...]
#   default: build/release (RelWithDebInfo); --asan: build/asan with -fsanitize=address,undefined
#   at -O1 (AddressSanitizer's recommended level; asserts stay on): the sanitized suite took
#   291 s on 2 cores in session 13, against 1,493 s at -O0 in session 12's CI run
set -euo pipefail
cd "$(dirname "$0")/.."
dir=build/release
args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo)
if [ "${1:-}" = "--asan" ]; then
  shift
  dir=build/asan
  args=(-DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-g -O1" "-DCMAKE_C_FLAGS_DEBUG=-g -O1"
        -DP25_SANITIZE=address,undefined -DP25_BUILD_BENCH=OFF)
fi
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B "$dir" -G Ninja "${args[@]}" "$@" >/dev/null
ninja -C "$dir" -j"$jobs"
echo "$dir"
