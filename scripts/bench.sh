#!/usr/bin/env bash
# Builds and runs the benchmarks (not part of the tests): synthesising recordings, and the cloud
# pipeline against the textbook PCL one. Extra arguments go to both Google Benchmark programs,
# e.g. scripts/bench.sh --benchmark_filter=ours
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
build/bin/scanstation_bench "$@"
build/bin/scanstation_cloud_bench "$@"
