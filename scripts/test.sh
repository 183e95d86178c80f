#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds everything and runs every test:
# the Release build, then the same tests again under AddressSanitizer + UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
# The Khronos glTF validator that the scene export's test runs, exactly as locked.
(cd tools/gltf-validator && npm ci --no-audit --no-fund)
# The touch UI's three.js, and playwright-core for its browser tests, exactly as locked.
(cd ui && npm ci --no-audit --no-fund)
scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"

echo "== the same tests under ASan + UBSan =="
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSCANSTATION_SANITIZE=ON \
  -DSCANSTATION_BENCHMARKS=OFF >/dev/null
cmake --build build-asan -j"$(nproc)"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j"$(nproc)"

echo "== the parsers under libFuzzer, 20 s each (long runs: scripts/fuzz.sh) =="
scripts/fuzz.sh --seconds 20 --jobs "$(nproc)"
