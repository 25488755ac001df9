#!/usr/bin/env bash
# `make fuzz`: builds the libFuzzer harnesses (fuzz/targets.h) with clang-14, AddressSanitizer
# and UndefinedBehaviorSanitizer into build-fuzz/, then runs each for a set time or number of
# runs, growing a working corpus from fuzz/corpus/<harness>/ (the repository's seeds are not
# changed). A crash, leak, timeout or a single allocation above the memory limit stops that
# harness and leaves its input in build-fuzz/findings/<harness>/; the script then fails.
# A table of runs and times per harness goes to build-fuzz/fuzz-summary.md.
#
#   scripts/fuzz.sh [--seconds S] [--runs N] [--jobs J] [--no-build] [harness ...]
#   FUZZ_SECONDS=60 (per harness; default); FUZZ_RUNS=1000000 stops a harness at N runs
#   (FUZZ_SECONDS then caps it only when set too)
#
# Every finding becomes a regression input: copy it to fuzz/regressions/<harness>/ and the
# suite (tests/fuzz, `make test`) replays it.
set -euo pipefail

ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${FUZZ_BUILD:-$ROOT/build-fuzz}"
SECONDS_EACH="${FUZZ_SECONDS:-}"
RUNS="${FUZZ_RUNS:-}"
JOBS="${JOBS:-$(nproc)}"
names=()
NO_BUILD="${NO_BUILD:-}"
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) SECONDS_EACH="$2"; shift 2 ;;
    --runs) RUNS="$2"; shift 2 ;;
    --jobs) JOBS="$2"; shift 2 ;;
    --no-build) NO_BUILD=1; shift ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) names+=("$1"); shift ;;
  esac
done

for tool in clang-14 clang++-14; do
  command -v "$tool" > /dev/null || { echo "fuzz.sh: $tool is missing (scripts/install-deps.sh installs it)" >&2; exit 1; }
done

if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  CC=clang-14 CXX=clang++-14 cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DJUSTASK_FUZZ=ON \
    -DJUSTASK_PYTHON=OFF -DBUILD_TESTING=OFF > "$BUILD.configure.log" 2>&1 || { cat "$BUILD.configure.log"; exit 1; }
fi
[ -n "${NO_BUILD:-}" ] || cmake --build "$BUILD" -j "$JOBS" --target justask_fuzz
FUZZER="$BUILD/fuzz/justask_fuzz"

if [ ${#names[@]} -eq 0 ]; then
  # Every harness, in the order of fuzz/targets.cpp.
  mapfile -t names < <(JUSTASK_FUZZ_TARGET=none "$FUZZER" 2>&1 | sed -n 's/^set JUSTASK_FUZZ_TARGET to one of: //p' | tr ' ' '\n')
fi

# Third-party leaks only, each with its reason (fuzz/lsan.supp).
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1:abort_on_error=1:symbolize=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$ROOT/fuzz/lsan.supp:print_suppressions=0}"
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1

SUMMARY="$BUILD/fuzz-summary.md"
{
  echo "| harness | runs | seconds | runs/s | result |"
  echo "|---|---:|---:|---:|---|"
} > "$SUMMARY"
failed=0
for name in "${names[@]}"; do
  [ -n "$name" ] || continue
  seeds="$ROOT/fuzz/corpus/$name"
  [ -d "$seeds" ] || { echo "fuzz.sh: no seed corpus $seeds" >&2; exit 1; }
  work="$BUILD/fuzz-corpus/$name"
  findings="$BUILD/findings/$name"
  mkdir -p "$work" "$findings"
  limit=()
  if [ -n "$RUNS" ]; then limit+=(-runs="$RUNS"); fi
  if [ -n "$SECONDS_EACH" ] || [ -z "$RUNS" ]; then limit+=(-max_total_time="${SECONDS_EACH:-60}"); fi
  log="$BUILD/fuzz-$name.log"
  echo "fuzz: $name (${limit[*]}) ..."
  start=$(date +%s.%N)
  set +e
  JUSTASK_FUZZ_TARGET="$name" "$FUZZER" "${limit[@]}" -timeout=10 -rss_limit_mb=2560 -malloc_limit_mb=2048 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$findings/" "$work" "$seeds" > "$log" 2>&1
  status=$?
  set -e
  end=$(date +%s.%N)
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  runs=${runs:-0}
  secs=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.0f", b - a }')
  rate=$(awk -v r="$runs" -v s="$secs" 'BEGIN { printf "%.0f", (s > 0 ? r / s : 0) }')
  result="clean"
  if [ $status -ne 0 ]; then
    result="FINDING (exit $status): $(ls "$findings" | head -1) — see $log"
    failed=1
  fi
  echo "| $name | $runs | $secs | $rate | $result |" >> "$SUMMARY"
  echo "fuzz: $name: $runs runs in $secs s: $result"
done
cat "$SUMMARY"
exit $failed
