#!/usr/bin/env bash
# The whole test suite, four ways:
#  1. scripts/setup.sh (install what is missing, Release build in build/), then CTest (also the
#     io scripts: tests/io/kill_test.sh and pair_test.sh, each bounded to about a minute);
#  2. the same suite built with clang++ (Debian 12's clang 14, so both compilers build every file
#     warning-free) and AddressSanitizer + UndefinedBehaviorSanitizer (-DMWARP_SANITIZE=ON,
#     RelWithDebInfo; without the header check, which stage 1 compiles) in build-asan/, under CTest;
#  3. the io, hash, edit-job and batch tests (threads, signals, processes; 8 edits at once in one
#     process, a batch on 8 threads) built with ThreadSanitizer
#     (-DMWARP_TSAN=ON, only those targets) in build-tsan/, run with TSAN_OPTIONS=halt_on_error=1;
#  4. each libFuzzer harness for MWARP_FUZZ_SECONDS seconds (default 60) via scripts/fuzz.sh.
# Any failure, sanitizer report, leak, data race or fuzzing finding fails the script. Each stage
# prints its own time and the time so far. CMakePresets.json has the same builds (dev, clang, asan,
# tsan, fuzz).
# The tests read real clips from ../shared/mocap (beside the checkout) and fail if it is missing.
# Environment: MWARP_BUILD_DIR (default build), MWARP_ASAN_BUILD_DIR (default build-asan),
# MWARP_SANITIZE_SUITE (default 1; 0 skips 2.), MWARP_TSAN_BUILD_DIR (default build-tsan),
# MWARP_TSAN_SUITE (default 1; 0 skips 3.), MWARP_FUZZ_SECONDS (default 60; 0 skips fuzzing),
# MWARP_INFRA_TESTS (1 runs tests/infra/run.sh after 1.: the Slurm, GNU parallel and headless
# Chromium self-tests, whose packages setup.sh then installs; default 1 in CI as root, else 0).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
start=$SECONDS
stage_start=$SECONDS
# passed <what>: the stage's time and the total so far.
passed() {
  echo "test: $1 passed ($((SECONDS - stage_start)) s; $((SECONDS - start)) s in all)"
  stage_start=$SECONDS
}
# suite <build dir> <configure arguments> [VAR=value...]: scripts/setup.sh builds the project in
# that folder with those arguments, then CTest runs the whole suite there (with those variables).
suite() {
  MWARP_BUILD_DIR=$1 MWARP_CMAKE_ARGS=$2 scripts/setup.sh
  env "${@:3}" ctest --test-dir "$1" --output-on-failure -j "$(nproc)" --timeout 900
}
if [[ -z ${MWARP_INFRA_TESTS:-} ]]; then
  MWARP_INFRA_TESTS=0
  if [[ ${CI:-} == true && $(id -u) -eq 0 ]]; then MWARP_INFRA_TESTS=1; fi
fi
export MWARP_INFRA_TESTS
scripts/setup.sh
ctest --test-dir "${MWARP_BUILD_DIR:-build}" --output-on-failure -j "$(nproc)" --timeout 900
passed "release suite"

if [[ $MWARP_INFRA_TESTS == 1 ]]; then
  tests/infra/run.sh
  passed "infra self-tests"
fi

if [[ ${MWARP_SANITIZE_SUITE:-1} != 0 ]]; then
  suite "${MWARP_ASAN_BUILD_DIR:-build-asan}" \
    "-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMWARP_SANITIZE=ON
     -DMWARP_BUILD_BENCH=OFF -DMWARP_HEADER_CHECK=OFF" \
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1 \
    UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
  passed "clang sanitizer suite"
fi

if [[ ${MWARP_TSAN_SUITE:-1} != 0 ]]; then
  tsan_dir=${MWARP_TSAN_BUILD_DIR:-build-tsan}
  tsan_tests=(tests/io/io_test tests/io/io_kill_test tests/hash/hash_test tests/edit/job_test
    tests/batch/batch_test)
  cmake -S . -B "$tsan_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMWARP_TSAN=ON \
    -DMWARP_BUILD_BENCH=OFF >/dev/null
  cmake --build "$tsan_dir" -j "$(nproc)" --target "${tsan_tests[@]##*/}"
  for t in "${tsan_tests[@]}"; do
    TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 "$tsan_dir/$t" --gtest_brief=1
  done
  passed "ThreadSanitizer io/hash/job tests"
fi

fuzz_seconds=${MWARP_FUZZ_SECONDS:-60}
if [[ $fuzz_seconds != 0 ]]; then
  scripts/fuzz.sh "$fuzz_seconds"
  passed "fuzzing"
fi
