#!/usr/bin/env bash
# `mwarp batch --resume` after SIGKILL at random moments ends with exactly the outputs of an
# uninterrupted run and no temporary file; and resume reruns exactly the jobs whose inputs,
# options or outputs changed.
# Usage: kill_resume_test.sh MWARP SOURCE_DIR MOCAP_DIR WORK [KILLS=16] [BUDGET_SECONDS=50]
# The batch: the shared human clips x 3 constraint sets (75 jobs, make_library.py), --jobs 2.
# Half of the kills land at a uniformly random moment of a run (0 to 1.2 x an uninterrupted run);
# the other half once a temporary output file exists (plus 0-9 ms), so commits are hit. Every run
# after a kill resumes the one before. Stops killing early (still checking) at the time budget.
set -uo pipefail
mwarp=$1 src=$2 mocap=$3 work=$4 kills=${5:-16} budget=${6:-50}
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
python3 "$src/tests/batch/make_library.py" "$mwarp" "$mocap" lib >/dev/null || fail "make_library"
mkdir ref k && cp lib/manifest.jsonl ref/ && cp lib/manifest.jsonl k/
start=$SECONDS
ms() { echo $(($(date +%s%N) / 1000000)); }

t0=$(ms)
"$mwarp" batch ref/manifest.jsonl --jobs 2 --results ref/results.jsonl -q
want=$?
duration=$(($(ms) - t0))
((want == 0 || want == 4)) || fail "the uninterrupted run exited $want"
echo "kill_resume_test: an uninterrupted run of 75 jobs takes ${duration} ms (exit $want)"

run() { "$mwarp" batch k/manifest.jsonl --jobs 2 --results k/results.jsonl --resume "$@"; }
landed=0 done_kills=0
for ((i = 1; i <= kills; ++i)); do
  if ((SECONDS - start > budget)); then echo "kill_resume_test: time budget reached"; break; fi
  # The binary itself in the background ($! is its pid, not a subshell's).
  "$mwarp" batch k/manifest.jsonl --jobs 2 --results k/results.jsonl --resume -q 2>/dev/null &
  pid=$!
  if ((i % 2 == 0)); then
    for _ in $(seq 1 1000); do
      [[ -n $(find k -name '.*.mwarp-*' -print -quit 2>/dev/null) ]] && break
      sleep 0.002
    done
    sleep "0.00$((RANDOM % 10))"
  else
    delay=$((RANDOM % (duration + duration / 5 + 1)))
    sleep "$(printf '%d.%03d' $((delay / 1000)) $((delay % 1000)))"
  fi
  kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  [[ -n $(find k -name '.*.mwarp-*' -print -quit) ]] && landed=$((landed + 1))
  done_kills=$i
done
((done_kills >= 6)) || fail "only $done_kills kills within the budget"
((landed > 0)) || fail "no kill left a temporary file: the test never hit a commit"

run 2>k/final.err
rc=$?
((rc == want)) || fail "the resumed run exited $rc, want $want: $(cat k/final.err)"
diff -r ref/out k/out >/dev/null || { diff -rq ref/out k/out | head >&2; fail "outputs differ from the uninterrupted run"; }
left=$(find k -name '.*.mwarp-*')
[[ -z $left ]] || fail "temporary files left: $left"
python3 - k/results.jsonl ref/results.jsonl <<'EOF' || fail "the results file after resuming"
import json, sys
got = [json.loads(l) for l in open(sys.argv[1])]
ref = [json.loads(l) for l in open(sys.argv[2])]
assert [r["key"] for r in got] == [r["key"] for r in ref], "jobs differ"
for g, r in zip(got, ref):
    for k in ("exit", "met", "unmet", "output_sha256", "report_sha256", "inputs"):
        assert g[k] == r[k], (g["key"], k, g[k], r[k])
EOF
echo "ok: $done_kills kills ($landed inside a commit), the resumed batch equals the uninterrupted one"

# A complete batch resumed runs nothing.
run 2>k/again.err || [[ $? == 4 ]] || fail "resuming a complete batch failed"
grep -qE "^batch: 75 jobs: .* \(75 resumed\);" k/again.err || fail "a complete batch ran again: $(cat k/again.err)"
# One changed input, one damaged output: exactly those two jobs run again.
c=$(python3 -c 'import json; print(json.loads(open("k/manifest.jsonl").readline())["constraints"])')
python3 - "$c" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
d["constraints"][0]["offset"][0] *= 1.5
json.dump(d, open(sys.argv[1], "w"))
EOF
first_out=$(python3 -c 'import json; print(json.loads(open("k/manifest.jsonl").readline())["output"])')
damaged=$(python3 -c 'import json; print([json.loads(l)["output"] for l in open("k/manifest.jsonl")][5])')
printf 'x' >>"k/$damaged"
list=$(run --dry-run | awk '$1 == "run" { print $2 }' | tr '\n' ' ')
[[ $list == "$first_out $damaged " ]] || fail "--dry-run would run: '$list', want '$first_out $damaged '"
run 2>k/changed.err || [[ $? == 4 ]] || fail "the run after the change failed"
grep -qE "^batch: 75 jobs: .* \(73 resumed\);" k/changed.err || fail "not 2 jobs rerun: $(cat k/changed.err)"
cmp -s "ref/$damaged" "k/$damaged" || fail "the damaged output was not restored"
cmp -s "ref/$first_out" "k/$first_out" && fail "the changed input's output did not change"
# Another option for every job (--k on the command line): every job without its own k runs.
n=$(run --dry-run --k 7 | grep -c '^run')
((n == 50)) || fail "--k 7 would rerun $n jobs, want 50 (the 25 feet jobs set their own k)"
echo "ok: resume reruns exactly the changed jobs ($((SECONDS - start)) s)"
