#!/usr/bin/env bash
# Builds the libFuzzer harnesses (clang, -DMWARP_FUZZ=ON: libFuzzer + ASan + UBSan) in build-fuzz
# and runs each for a bounded time. Fails on any crash, leak, timeout, out-of-memory or sanitizer
# report, leaving the input that caused it in build-fuzz/fuzz-runs/<harness>/artifacts/.
# Usage: scripts/fuzz.sh [SECONDS per harness, default 60] [HARNESS...]
#          (bvh constraints edit json json_large heightmap manifest)
#        scripts/fuzz.sh 3600          an hour each
# json_large is the large-input mode: each small input is expanded to up to 4 MiB (repetition,
# nesting; tests/fuzz/targets.h ExpandLarge) and must be read within 5 s, so a reader whose cost
# grows faster than its input (the old JSON reader took minutes on 4 MiB of "{},") fails as a
# timeout; its inputs are at most 4 KiB before expansion.
# The build is CMakePresets.json's fuzz preset (whose tests, ctest --preset fuzz, run each harness
# once over its seeds and crashers).
# Environment: MWARP_FUZZ_BUILD_DIR (default build-fuzz), MWARP_FUZZ_JOBS (parallel fuzzing
# processes per harness, default 1).
# New inputs found go to build-fuzz/fuzz-runs/<harness>/corpus (kept between runs, so a long run
# continues where the last one stopped); the committed seeds in tests/fuzz/corpus/ are only read.
# A crasher worth keeping: minimise it (build-fuzz/tests/fuzz/fuzz_<h> -minimize_crash=1 -runs=10000
# FILE), fix the bug, and commit it to tests/fuzz/regressions/<h>/ (replayed by fuzz_replay_test).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
seconds=${1:-60}
shift || true
harnesses=("$@")
((${#harnesses[@]})) || harnesses=(bvh constraints edit json json_large heightmap manifest)
build_dir=${MWARP_FUZZ_BUILD_DIR:-build-fuzz}
jobs=${MWARP_FUZZ_JOBS:-1}

command -v clang++ >/dev/null || { echo "fuzz: clang++ is missing: run scripts/setup.sh" >&2; exit 1; }
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++ -DMWARP_FUZZ=ON -DMWARP_BUILD_TESTS=OFF -DMWARP_BUILD_BENCH=OFF \
  >/dev/null
targets=()
for h in "${harnesses[@]}"; do targets+=("fuzz_$h"); done
cmake --build "$build_dir" -j "$(nproc)" --target "${targets[@]}"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
failed=0
for h in "${harnesses[@]}"; do
  run="$build_dir/fuzz-runs/$h"
  mkdir -p "$run/corpus" "$run/artifacts"
  rm -f "$run"/artifacts/* "$run"/log*.txt
  extra=()
  timeout=10 max_len=8192
  [[ $h == json_large ]] && timeout=5 max_len=4096
  [[ -f tests/fuzz/$h.dict ]] && extra+=(-dict="tests/fuzz/$h.dict")
  ((jobs > 1)) && extra+=(-jobs="$jobs" -workers="$jobs")
  status=0
  "$build_dir/tests/fuzz/fuzz_$h" -max_total_time="$seconds" -timeout="$timeout" -rss_limit_mb=2048 \
    -max_len="$max_len" -print_final_stats=1 -artifact_prefix="$run/artifacts/" "${extra[@]}" \
    "$run/corpus" "tests/fuzz/corpus/$h" \
    >"$run/log.txt" 2>&1 || status=$?
  # With -jobs > 1 each worker logs to fuzz-<n>.log in the current folder.
  for worker_log in fuzz-*.log; do
    [[ -f $worker_log ]] && cat "$worker_log" >>"$run/log.txt" && rm -f "$worker_log"
  done
  execs=$(grep -ho 'stat::number_of_executed_units: *[0-9]*' "$run/log.txt" |
            awk '{s += $2} END {print s + 0}')
  artifacts=$(ls -A "$run/artifacts")
  if ((status != 0)) || [[ -n $artifacts ]] ||
     grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|libFuzzer)|runtime error:' \
       "$run/log.txt"; then
    echo "fuzz: $h: FAILED after $execs executions (exit $status); log: $run/log.txt" >&2
    [[ -n $artifacts ]] && echo "fuzz: $h: inputs: $run/artifacts/$artifacts" >&2
    tail -n 40 "$run/log.txt" >&2
    failed=1
  else
    echo "fuzz: $h: $execs executions in ${seconds} s, no finding (corpus $(ls "$run/corpus" | wc -l) files)"
  fi
done
exit $failed
