#!/usr/bin/env bash
# Sets up, builds and runs every test: once in a normal build, once under
# AddressSanitizer + UndefinedBehaviorSanitizer. Tests that need ../shared skip when it is absent
# (and fail under CI=true). Exit status is non-zero if any test fails.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)

echo "== build (RelWithDebInfo)"
bash scripts/build.sh >/dev/null
echo "== tests (RelWithDebInfo)"
ctest --test-dir build/release --output-on-failure -j"$jobs"

echo "== build (ASan + UBSan)"
bash scripts/build.sh --asan >/dev/null
echo "== tests (ASan + UBSan)"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build/asan --output-on-failure -j"$jobs"
