#!/usr/bin/env bash
# Builds and runs the benchmarks (not part of the tests). Extra arguments go to Google Benchmark,
# e.g. scripts/bench.sh --benchmark_filter=test_rig
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
build/bin/scanstation_bench "$@"
