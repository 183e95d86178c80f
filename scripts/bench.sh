#!/usr/bin/env bash
# Builds and runs the benchmarks (not part of the tests): synthesising recordings, the cloud
# pipeline against the textbook PCL one, the semantic body against PCL's Poisson, and the daemon
# under load. Extra arguments go to every Google Benchmark program, e.g.
# scripts/bench.sh --benchmark_filter=ours
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
build/bin/scanstation_bench "$@"
build/bin/scanstation_cloud_bench "$@"
build/bin/scanstation_body_bench "$@"
build/bin/scanstation_refinement_bench "$@"
build/bin/scanstation_garment_bench "$@"
build/bin/scanstation_daemon_bench
