#!/usr/bin/env bash
# A report always belongs to its BVH: rounds of concurrent `mwarp edit -o X --report Y` on one
# destination pair, each run with a different constraint file (so every run's outputs differ),
# some runs SIGKILLed at exact places of their commit (through the LD_PRELOAD library KILL_LIB:
# after the commit point before the first rename, between the two renames, after both renames
# before the commit record is removed; a killed run's successor may itself be killed inside its
# roll-forward) and one at a random moment. After each round:
#  1. with no commit record in the folder (no interrupted commit), Y's output.sha256 must already
#     be sha256sum X, and every other ".mwarp-" file must be a stale temporary or lock file;
#  2. then mwarp_io_recover X Y (what the next run does before writing: io::Recover) must leave
#     exactly X and Y, with Y naming X's hash.
# Usage: pair_test.sh MWARP RECOVER KILL_LIB CLIP CONSTRAINTS_DIR WORK [ROUNDS=20] [RUNS=8]
#        [BUDGET_SECONDS=55]
set -uo pipefail
mwarp=$1 recover=$2 kill_lib=$3 clip=$4 constraints_dir=$5 work=$6
rounds=${7:-20} runs=${8:-8} budget=${9:-55}
fail() { echo "FAIL: round $round: $*" >&2; ls -la "$work/out" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work/out"
x=$work/out/edited.bvh y=$work/out/edited.report.json
mapfile -t examples < <(ls "$constraints_dir"/*.json)
((${#examples[@]} >= 2)) || { echo "FAIL: need constraint files in $constraints_dir" >&2; exit 1; }
# A sanitizer runtime must come first in the library list; the test library is loaded before it.
export ASAN_OPTIONS="${ASAN_OPTIONS:-}${ASAN_OPTIONS:+:}verify_asan_link_order=0"
start=$SECONDS

hash_named_by() { grep -o '"sha256": "[0-9a-f]*"' "$1" | head -1 | cut -d'"' -f4; }
sha() { sha256sum < "$1" | cut -c1-64; }
kills=("rename:1" "rename:2" "record-removal")
interrupted=0 consistent_without_help=0 killed=0 round=0
for ((round = 1; round <= rounds; ++round)); do
  if ((SECONDS - start > budget)); then fail "time budget of $budget s exceeded"; fi
  pids=()
  for ((i = 0; i < runs; ++i)); do
    example=${examples[$(((i + round) % ${#examples[@]}))]}
    # Runs 0..2 of odd rounds stop at one of the three places (rotating), run 3 of every round
    # at a random moment; the others run to the end.
    if ((round % 2 == 1 && i < 3)); then
      LD_PRELOAD=$kill_lib MWARP_TEST_KILL_AT=${kills[$(((i + round) % 3))]} \
        "$mwarp" edit "$clip" "$example" -o "$x" --report "$y" -q 2>/dev/null &
    else
      "$mwarp" edit "$clip" "$example" -o "$x" --report "$y" -q &
    fi
    pids+=($!)
  done
  sleep "0.0$((RANDOM % 4))"
  kill -KILL "${pids[3]}" 2>/dev/null
  for p in "${pids[@]}"; do
    wait "$p" 2>/dev/null
    rc=$?
    if ((rc == 137)); then killed=$((killed + 1)); elif ((rc != 0)); then fail "a run exited $rc"; fi
  done
  # 1. Without an interrupted commit the pair is consistent as it stands.
  if ls -A "$work/out" | grep -q '\.commit$'; then
    interrupted=$((interrupted + 1))
  else
    [[ -f $y ]] || fail "no report"
    [[ $(hash_named_by "$y") == "$(sha "$x")" ]] || fail "the report names another BVH"
    consistent_without_help=$((consistent_without_help + 1))
  fi
  # 2. What the next run does first.
  "$recover" "$x" "$y" || fail "recovery failed"
  left=$(ls -A "$work/out" | sort | tr '\n' ' ')
  [[ $left == "edited.bvh edited.report.json " ]] || fail "after recovery the folder holds: $left"
  [[ $(hash_named_by "$y") == "$(sha "$x")" ]] || fail "after recovery the report names another BVH"
done
((killed > 0)) || fail "no run was killed"
echo "ok: pair_test: $rounds rounds x $runs runs, $killed killed, $interrupted rounds ended in an" \
     "interrupted commit (rolled forward by the next run), $consistent_without_help consistent" \
     "as they stood; report hash = sha256sum of the BVH after every round ($((SECONDS - start)) s)"
