#!/usr/bin/env bash
# SIGKILL at random moments never leaves temporaries behind for good: after every kill, the next
# run on the same outputs leaves no ".mwarp-" file, and its report names its BVH (sha256sum).
# Usage: kill_test.sh MWARP CLIP CONSTRAINTS WORK [KILLS=24] [BUDGET_SECONDS=40]
# The clip is made ~20 MB (its frames repeated) so that writing and fsync() take long enough for
# kills to land inside the commit. Half of the kills come at a uniformly random moment of a run;
# the other half when a temporary file has appeared (plus 0-9 ms), so the commit is always hit;
# every fourth kill stops three concurrent runs. Stops early (still checking) at the time budget.
set -uo pipefail
mwarp=$1 clip=$2 constraints=$3 work=$4 kills=${5:-24} budget=${6:-40}
fail() { echo "FAIL: $*" >&2; ls -la "$work/out" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work/out"
out=$work/out/edited.bvh report=$work/out/report.json
start=$SECONDS

# The big clip: the header, then the frames 140 times over.
big=$work/big.bvh
awk -v times=140 '
  /^Frames:/ { frames = $2; header = header "Frames: @FRAMES@\n"; next }
  !motion { header = header $0 "\n"; if ($0 ~ /^Frame Time:/) motion = 1; next }
  { lines[n++] = $0 }
  END {
    sub("@FRAMES@", n * times, header); printf "%s", header
    for (t = 0; t < times; ++t) for (i = 0; i < n; ++i) print lines[i]
  }' "$clip" > "$big"
ms() { echo $(( $(date +%s%N) / 1000000 )); }
run() { "$mwarp" edit "$big" "$constraints" -o "$out" --report "$report" -q "$@"; }

t0=$(ms); run || fail "a plain run failed"; t1=$(ms)
duration=$((t1 - t0))
echo "kill_test: one run of a $(stat -c %s "$big")-byte clip takes ${duration} ms"

check_next_run() {  # the next run leaves only the outputs, and a report that names the BVH
  local stale
  stale=$(ls -A "$work/out" | grep -c '\.mwarp-')
  stale_total=$((stale_total + stale))
  run || fail "the run after kill $1 failed"
  local left
  left=$(ls -A "$work/out" | sort | tr '\n' ' ')
  [[ $left == "edited.bvh report.json " ]] || fail "after kill $1 the folder holds: $left"
  local want got
  want=$(sha256sum < "$out" | cut -c1-64)
  got=$(grep -o '"sha256": "[0-9a-f]*"' "$report" | cut -d'"' -f4)
  [[ $got == "$want" ]] || fail "after kill $1 the report names $got, the BVH is $want"
}

stale_total=0 landed=0 done_kills=0
for ((k = 1; k <= kills; ++k)); do
  if ((SECONDS - start > budget)); then echo "kill_test: time budget reached"; break; fi
  n=1
  ((k % 4 == 0)) && n=3
  pids=()
  for ((j = 0; j < n; ++j)); do  # the binary itself in the background ($! is its pid)
    "$mwarp" edit "$big" "$constraints" -o "$out" --report "$report" -q & pids+=($!)
  done
  if ((k % 2 == 0)); then
    # When a temporary exists: the run is inside its commit.
    # (A shell glob, not ls | grep: a commit's temporaries live ~40 ms, less than two forks take
    # on a loaded machine; and no more waiting once every run has ended.)
    for _ in $(seq 1 2000); do
      compgen -G "$work/out/.*.mwarp-*[0-9]" >/dev/null && break
      alive=0
      for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
      ((alive)) || break
      sleep 0.002
    done
    sleep "0.00$((RANDOM % 10))"
  else
    delay=$((RANDOM % (duration + duration / 5 + 1)))
    sleep "$(printf '%d.%03d' $((delay / 1000)) $((delay % 1000)))"
  fi
  kill -KILL "${pids[@]}" 2>/dev/null
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  ls -A "$work/out" | grep -q '\.mwarp-' && landed=$((landed + 1))
  done_kills=$k
  check_next_run "$k"
done
((done_kills >= 8)) || fail "only $done_kills kills within the budget"
((landed > 0)) || fail "no kill left a temporary: the test did not reach a commit"
echo "ok: kill_test: $done_kills kills ($landed left files), $stale_total stale files removed" \
     "by the next runs, nothing left ($((SECONDS - start)) s)"
