#!/usr/bin/env bash
# Configures and builds p25. Usage: scripts/build.sh [--asan] [extra cmake args...]
#   default: build/release (RelWithDebInfo); --asan: build/asan with -fsanitize=address,undefined
set -euo pipefail
cd "$(dirname "$0")/.."
dir=build/release
args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo)
if [ "${1:-}" = "--asan" ]; then
  shift
  dir=build/asan
  args=(-DCMAKE_BUILD_TYPE=Debug -DP25_SANITIZE=address,undefined -DP25_BUILD_BENCH=OFF)
fi
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B "$dir" -G Ninja "${args[@]}" "$@" >/dev/null
ninja -C "$dir" -j"$jobs"
echo "$dir"
