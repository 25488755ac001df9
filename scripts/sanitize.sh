#!/usr/bin/env bash
# `make test-asan` / `make test-tsan` (docs/RELIABILITY.md, "Sanitizers"):
#   scripts/sanitize.sh asan [ctest args...]   build-asan, JUSTASK_SANITIZE=address,undefined, the whole suite
#   scripts/sanitize.sh tsan [ctest args...]   build-tsan, JUSTASK_SANITIZE=thread, the multi-threaded tests
# Configures and builds the folder, runs ctest under the sanitizer's options (stop at the first
# report, leak detection on, the suppressions of scripts/sanitizers/), and fails when a test
# fails or when any process of the run (a test binary, the justask program a test runs, the
# Python interpreter) wrote a sanitizer report: every report goes to a file under
# <build>/sanitizer-reports/, so that a report in a child whose exit status a test does not look
# at still fails the run. Environment: JOBS (default nproc), BUILD (default build-asan / build-tsan).
set -euo pipefail
kind=${1:?usage: scripts/sanitize.sh asan|tsan [ctest args...]}
shift
root=$(cd "$(dirname "$0")/.." && pwd)
supp=$root/scripts/sanitizers
jobs=${JOBS:-$(nproc)}

# The multi-threaded parts run under TSan: the renderer's tests (tiles, render threads, the
# skybox and panorama workers), the features' (extraction, precompute, render-dataset) and the
# web app's (server threads, sessions, the rollout thread of a session, the browser test). Each
# test carries its module's label (tests/CMakeLists.txt).
tsan_labels='^(renderer|features|serve)$'

case $kind in
  asan)
    build=${BUILD:-build-asan}
    sanitize=address,undefined
    targets=""
    ;;
  tsan)
    build=${BUILD:-build-tsan}
    sanitize=thread
    targets="--target justask_renderer_tests justask_features_tests justask_serve_tests"
    ;;
  *)
    echo "scripts/sanitize.sh: unknown kind '$kind' (asan or tsan)" >&2
    exit 2
    ;;
esac
cd "$root"
reports=$root/$build/sanitizer-reports

cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DJUSTASK_SANITIZE=$sanitize > "$build.configure.log" 2>&1 ||
  { cat "$build.configure.log"; exit 1; }
# shellcheck disable=SC2086  # $targets: words
cmake --build "$build" -j "$jobs" $targets

rm -rf "$reports"
mkdir -p "$reports"
# exitcode=66: a process stopped by a sanitizer does not exit with 1, the status a test may expect
# of the justask program given bad input.
common="exitcode=66:halt_on_error=1:print_suppressions=0"
export UBSAN_OPTIONS="$common:print_stacktrace=1:suppressions=$supp/ubsan.supp:log_path=$reports/ubsan"
export ASAN_OPTIONS="$common:detect_leaks=1:strict_init_order=1:check_initialization_order=1:detect_stack_use_after_return=0:suppressions=$supp/asan.supp:log_path=$reports/asan"
export LSAN_OPTIONS="$common:suppressions=$supp/lsan.supp:log_path=$reports/lsan"
export TSAN_OPTIONS="$common:second_deadlock_stack=1:suppressions=$supp/tsan.supp:log_path=$reports/tsan"

start=$(date +%s)
status=0
if [ "$kind" = tsan ]; then
  (cd "$build" && ctest --output-on-failure -j "$jobs" -L "$tsan_labels" "$@") || status=$?
else
  (cd "$build" && ctest --output-on-failure -j "$jobs" "$@") || status=$?
fi
echo "sanitize.sh $kind: ctest took $(( $(date +%s) - start )) s"
(cd "$build" && bash "$root/scripts/skip-summary.sh" Testing/Temporary/LastTest.log)

found=$(find "$reports" -type f | sort)
if [ -n "$found" ]; then
  echo "sanitize.sh $kind: sanitizer reports ($(echo "$found" | wc -l) files):"
  for f in $found; do
    echo "==== $f"
    cat "$f"
  done
  exit 1
fi
echo "sanitize.sh $kind: no sanitizer report"
exit $status
