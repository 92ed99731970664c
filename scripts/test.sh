#!/usr/bin/env bash
# The whole test suite, four ways:
#  1. scripts/setup.sh (install what is missing, Release build in build/), then CTest (also the
#     io scripts: tests/io/kill_test.sh and pair_test.sh, each bounded to about a minute);
#  2. the same suite built with AddressSanitizer + UndefinedBehaviorSanitizer (-DMWARP_SANITIZE=ON,
#     RelWithDebInfo) in build-asan/, under CTest;
#  3. the io, hash and edit-job tests (threads, signals, processes; 8 edits at once in one
#     process) built with ThreadSanitizer
#     (-DMWARP_TSAN=ON, only those targets) in build-tsan/, run with TSAN_OPTIONS=halt_on_error=1;
#  4. each libFuzzer harness for MWARP_FUZZ_SECONDS seconds (default 60) via scripts/fuzz.sh.
# Any failure, sanitizer report, leak, data race or fuzzing finding fails the script.
# The tests read real clips from ../shared/mocap (beside the checkout) and fail if it is missing.
# Environment: MWARP_BUILD_DIR (default build), MWARP_ASAN_BUILD_DIR (default build-asan),
# MWARP_FUZZ_SECONDS (default 60; 0 skips fuzzing), MWARP_SANITIZE_SUITE (default 1; 0 skips 2.),
# MWARP_TSAN_BUILD_DIR (default build-tsan), MWARP_TSAN_SUITE (default 1; 0 skips 3.),
# MWARP_INFRA_TESTS (1 runs tests/infra/run.sh after 1.: the Slurm, GNU parallel and headless
# Chromium self-tests, whose packages setup.sh then installs; default 1 in CI as root, else 0).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
start=$SECONDS
if [[ -z ${MWARP_INFRA_TESTS:-} ]]; then
  MWARP_INFRA_TESTS=0
  if [[ ${CI:-} == true && $(id -u) -eq 0 ]]; then MWARP_INFRA_TESTS=1; fi
fi
export MWARP_INFRA_TESTS
scripts/setup.sh
ctest --test-dir "${MWARP_BUILD_DIR:-build}" --output-on-failure -j "$(nproc)" --timeout 900
echo "test: release suite passed ($((SECONDS - start)) s)"

if [[ $MWARP_INFRA_TESTS == 1 ]]; then
  tests/infra/run.sh
  echo "test: infra self-tests passed ($((SECONDS - start)) s)"
fi

if [[ ${MWARP_SANITIZE_SUITE:-1} != 0 ]]; then
  asan_dir=${MWARP_ASAN_BUILD_DIR:-build-asan}
  MWARP_BUILD_DIR=$asan_dir \
    MWARP_CMAKE_ARGS="-DCMAKE_BUILD_TYPE=RelWithDebInfo -DMWARP_SANITIZE=ON -DMWARP_BUILD_BENCH=OFF" \
    scripts/setup.sh
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1 \
    UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    ctest --test-dir "$asan_dir" --output-on-failure -j "$(nproc)" --timeout 900
  echo "test: sanitizer suite passed ($((SECONDS - start)) s)"
fi

if [[ ${MWARP_TSAN_SUITE:-1} != 0 ]]; then
  tsan_dir=${MWARP_TSAN_BUILD_DIR:-build-tsan}
  tsan_tests=(tests/io/io_test tests/io/io_kill_test tests/hash/hash_test tests/edit/job_test)
  cmake -S . -B "$tsan_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMWARP_TSAN=ON \
    -DMWARP_BUILD_BENCH=OFF >/dev/null
  cmake --build "$tsan_dir" -j "$(nproc)" --target "${tsan_tests[@]##*/}"
  for t in "${tsan_tests[@]}"; do
    TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 "$tsan_dir/$t" --gtest_brief=1
  done
  echo "test: ThreadSanitizer io/hash tests passed ($((SECONDS - start)) s)"
fi

fuzz_seconds=${MWARP_FUZZ_SECONDS:-60}
if [[ $fuzz_seconds != 0 ]]; then
  scripts/fuzz.sh "$fuzz_seconds"
  echo "test: fuzzing passed ($((SECONDS - start)) s)"
fi
