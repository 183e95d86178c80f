#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang in build-fuzz and runs each on its seed corpus
# (docs/fuzzing.md):
#
#   scripts/fuzz.sh [--seconds N] [--jobs J] [TARGET...]
#
# N: seconds per target (default 1800; CI runs --seconds 20). J: targets fuzzed at once (default 1).
# TARGET: a fuzzer's name without _fuzzer (sketch, png, ...); default every one built.
# New inputs go to build-fuzz/corpus/TARGET/, never into the repository; a crash is written to
# build-fuzz/crashes/TARGET/ and the script exits non-zero, naming the file. Prints per target:
# executions, time, exec/s, coverage (libFuzzer's cov: edges and ft: features), crashes.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=1800
jobs=1
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    -h | --help) sed -n '2,/^set -e/{/^set -e/d;s/^# \{0,1\}//;p}' "$0"; exit 0 ;;
    -*) echo "fuzz: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[[ "$seconds" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz: --seconds takes a whole number of seconds, not '$seconds'" >&2; exit 2; }
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz: --jobs takes a whole number, not '$jobs'" >&2; exit 2; }

# The build's packages, then the clang whose libFuzzer builds the targets (Debian 12's clang-16:
# fuzz/CMakeLists.txt says why not clang-14) and llvm-16's symbolizer for the crash reports'
# stack traces, installed only where missing.
scripts/setup.sh
clang_packages=(clang-16 libclang-rt-16-dev llvm-16)
missing=()
for p in "${clang_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "fuzz: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
    sudo="sudo"
  fi
  echo "fuzz: installing ${missing[*]}"
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

build=build-fuzz
build_start=$(date +%s)
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang-16 -DCMAKE_CXX_COMPILER=clang++-16 \
  -DSCANSTATION_FUZZ=ON -DSCANSTATION_TESTS=OFF -DSCANSTATION_BENCHMARKS=OFF >/dev/null
cmake --build "$build" --target fuzz_all -j"$(nproc)"
echo "fuzz: built in $(($(date +%s) - build_start)) s"

if [ ${#targets[@]} -eq 0 ]; then
  for f in "$build"/fuzz/*_fuzzer; do targets+=("$(basename "$f" _fuzzer)"); done
fi
for t in "${targets[@]}"; do
  [ -x "$build/fuzz/${t}_fuzzer" ] || { echo "fuzz: no target '$t' (fuzz/CMakeLists.txt lists them)" >&2; exit 2; }
done

# The fuzzers' scratch folders (fuzz/targets.cpp writes the documents it reads back there), on
# memory where there is /dev/shm, removed however the runs end.
scratch=$(mktemp -d /dev/shm/scanstation-fuzz.XXXXXX 2>/dev/null || mktemp -d)
trap 'rm -rf "$scratch"' EXIT

# Fuzzes one target for $seconds; its log is $build/logs/TARGET.log, its figures TARGET.result.
fuzz_one() {
  local t=$1 corpus="$build/corpus/$1" crashes="$build/crashes/$1" log="$build/logs/$1.log"
  mkdir -p "$corpus" "$crashes" "$scratch/$t"
  local options=(-max_total_time="$seconds" -print_final_stats=1 -timeout=10 -artifact_prefix="$crashes/")
  [ -f "fuzz/dict/$t.dict" ] && options+=(-dict="fuzz/dict/$t.dict")
  # New inputs go to the first folder; the repository's seeds and past crashes are only read.
  local inputs=("$corpus" "fuzz/corpus/$t")
  [ -d "fuzz/regressions/$t" ] && inputs+=("fuzz/regressions/$t")
  local start rc=0
  start=$(date +%s)
  TMPDIR="$scratch/$t" ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-16/bin/llvm-symbolizer UBSAN_OPTIONS=print_stacktrace=1 \
    "$build/fuzz/${t}_fuzzer" "${options[@]}" "${inputs[@]}" >"$log" 2>&1 || rc=$?
  local elapsed=$(($(date +%s) - start))
  local execs rate cov ft crash
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2 || true)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | cut -d' ' -f2 || true)
  crash=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -1)
  # A crash ends the run before the final stats: its executions are the last status line's.
  [ -n "$execs" ] || execs=$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#' || true)
  [ -n "$rate" ] || rate=$((${execs:-0} / (elapsed > 0 ? elapsed : 1)))
  if [ "$rc" -ne 0 ] && [ -z "$crash" ]; then crash="(failed, exit $rc, no crash file: see $log)"; fi
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$t" "${execs:-0}" "$elapsed" "${rate:-0}" "${cov:--}" "${ft:--}" "$crash" >"$build/logs/$t.result"
}

mkdir -p "$build/logs"
rm -f "$build"/logs/*.result
echo "fuzz: ${#targets[@]} targets, $seconds s each, $jobs at a time"
running=0
for t in "${targets[@]}"; do
  if [ "$running" -ge "$jobs" ]; then
    wait -n || true
    running=$((running - 1))
  fi
  fuzz_one "$t" &
  running=$((running + 1))
done
wait

printf '%-24s %12s %7s %9s %7s %8s  %s\n' target executions time exec/s cov ft crashes
crashed=()
for t in "${targets[@]}"; do
  IFS=$'\t' read -r name execs elapsed rate cov ft crash <"$build/logs/$t.result"
  printf '%-24s %12s %5s s %9s %7s %8s  %s\n' "$name" "$execs" "$elapsed" "$rate" "$cov" "$ft" "${crash:-0}"
  [ -z "$crash" ] || crashed+=("$t: $crash")
done
if [ ${#crashed[@]} -gt 0 ]; then
  echo "fuzz: ${#crashed[@]} targets crashed or failed (logs in $build/logs/; docs/fuzzing.md: make each a regression test):" >&2
  printf '  %s\n' "${crashed[@]}" >&2
  exit 1
fi
echo "fuzz: no crashes"
