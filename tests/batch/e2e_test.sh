#!/usr/bin/env bash
# End-to-end tests of `mwarp batch` through the real binary, against independent truth: one
# `mwarp edit` process per job (the reference), sha256sum, and the jobs' own list.
# Usage: e2e_test.sh MWARP SOURCE_DIR MOCAP_DIR WORK CASE
#   same_as_edit: the shared human clips x 3 constraint sets (75 jobs, tests/batch/make_library.py)
#     run with --jobs 1, 2 and 8: every output and report byte for byte that of `mwarp edit` of the
#     same job; the results file has one line per job with the exit `mwarp edit` gave and the
#     SHA-256 of the files; the batch's exit is 4 when some edit exited 4, else 0.
#   csv_and_folder: the same jobs as a CSV manifest give the same bytes; the folder form over a
#     tree of clips keeps relative paths, and equals `mwarp edit` per clip.
#   bad_jobs: a malformed clip, a missing clip, a frame out of range, an output naming its own
#     input and an output on /dev/full mixed with good jobs: each fails with its exact error and
#     exit in the results, the good ones are written (and equal `mwarp edit`), batch exit 8.
#   manifest_errors: a bad manifest line is an error naming file:line and nothing runs (exit 3).
#   shards: --shard I/4 for I = 0..3: disjoint, union the whole batch, outputs equal the
#     unsharded run; --merge of the four results files: 75 jobs, exit as the whole batch; a
#     missing shard: exit 8 naming the missing jobs; a shard given twice: exit 3.
#   dry_run_and_progress: --dry-run lists the jobs and writes nothing; a progress bar appears on a
#     terminal (script(1)) and never in a pipe.
set -uo pipefail
mwarp=$1 src=$2 mocap=$3 work=$4 case=$5
fail() { echo "FAIL: $case: $*" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work"
cd "$work" || exit 1
python3 "$src/tests/batch/make_library.py" "$mwarp" "$mocap" lib >/dev/null || fail "make_library"
jobs=$(wc -l <lib/manifest.jsonl)
((jobs == 75)) || fail "the library has $jobs jobs, want 75 (25 human clips x 3 sets)"

# reference DIR MANIFEST: one `mwarp edit` per line of MANIFEST, run in DIR; exit codes in DIR/rc.
reference() {
  local dir=$1 manifest=$2
  mkdir -p "$dir/out"
  python3 - "$manifest" >"$dir/cmds" <<'EOF'
import json, shlex, sys
for line in open(sys.argv[1]):
    j = json.loads(line)
    args = ["edit", j["clip"], j["constraints"], "-o", j["output"]]
    if "report" in j: args += ["--report", j["report"]]
    if "k" in j: args += ["--k", str(j["k"])]
    if "swivel" in j: args += ["--swivel", j["swivel"]]
    print(j["output"] + "\t" + " ".join(shlex.quote(a) for a in args))
EOF
  (cd "$dir" && while IFS=$'\t' read -r output cmd; do
     eval "\"$mwarp\" $cmd -q"
     echo "$output $?"
   done <cmds >rc)
}

# same_tree A B: the same files with the same bytes (temporary files would differ too).
same_tree() { diff -r "$1" "$2" >/dev/null || { diff -rq "$1" "$2" | head -5 >&2; return 1; }; }

no_temporaries() { [[ -z $(find "$1" -name '.*.mwarp-*') ]]; }

expected_exit() {  # the batch exit implied by the reference's exit codes
  if grep -qv ' [04]$' "$1/rc"; then echo 8; elif grep -q ' 4$' "$1/rc"; then echo 4; else echo 0; fi
}

case $case in
  same_as_edit)
    mkdir ref && cp lib/manifest.jsonl ref/
    reference ref ref/manifest.jsonl
    want=$(expected_exit ref)
    for n in 1 2 8; do
      mkdir "j$n" && cp lib/manifest.jsonl "j$n/"
      "$mwarp" batch "j$n/manifest.jsonl" --jobs "$n" --results "j$n/results.jsonl" 2>"j$n/stderr"
      rc=$?
      ((rc == want)) || fail "--jobs $n exit $rc, want $want"
      same_tree ref/out "j$n/out" || fail "--jobs $n: outputs differ from mwarp edit's"
      no_temporaries "j$n" || fail "--jobs $n left temporary files"
      python3 - "j$n/results.jsonl" ref/rc <<'EOF' || fail "--jobs $n: results file"
import hashlib, json, os, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
rc = dict(l.split() for l in open(sys.argv[2]))
here = os.path.dirname(sys.argv[1])  # the manifest's folder: the jobs name their files from it
assert len(rows) == len(rc), (len(rows), len(rc))
assert [r["index"] for r in rows] == list(range(len(rows))), "results not in job order"
for r in rows:
    key = r["key"]
    assert r["exit"] == int(rc[key]), (key, r["exit"], rc[key])
    assert r["status"] == {0: "ok", 4: "unmet"}[r["exit"]], r
    assert r["met"] + len(r["unmet"]) == r["constraints_total"], r
    for what, path in (("output_sha256", r["output"]), ("report_sha256", r["report"])):
        assert r["base"] == ".", r["base"]
        digest = hashlib.sha256(open(os.path.join(here, path), "rb").read()).hexdigest()
        assert r[what] == digest, (key, what)
    assert r["seconds"] > 0 and not r["resumed"] and r["error"] is None, r
EOF
      summary=$(tail -n 1 "j$n/stderr")
      [[ $summary =~ ^batch:\ 75\ jobs:\ [0-9]+\ ok,\ [0-9]+\ unmet,\ 0\ failed\;\ [0-9.]+\ s,\ [0-9.]+\ jobs/s$ ]] ||
        fail "--jobs $n summary line: $summary"
    done
    echo "ok: 75 jobs at --jobs 1, 2, 8 equal mwarp edit byte for byte (exit $want)"
    ;;

  csv_and_folder)
    mkdir ref csv && cp lib/manifest.jsonl ref/
    reference ref ref/manifest.jsonl
    python3 - lib/manifest.jsonl >csv/manifest.csv <<'EOF'
import csv, json, sys
w = csv.writer(sys.stdout, lineterminator="\r\n")
cols = ["output", "clip", "constraints", "report", "k", "swivel"]
w.writerow(cols)
for line in open(sys.argv[1]):
    j = json.loads(line)
    w.writerow([j.get(c, "") for c in cols])
EOF
    "$mwarp" batch csv/manifest.csv --jobs 2 -q
    rc=$?
    ((rc == $(expected_exit ref))) || fail "CSV manifest exit $rc"
    same_tree ref/out csv/out || fail "CSV manifest: outputs differ from mwarp edit's"
    # Folder form: a tree of clips (symbolic links to the shared ones), one constraint file.
    mkdir -p tree/cmu tree/other/deep fref
    ln -s "$mocap/cmu_02_01_walk.bvh" tree/cmu/walk.bvh
    ln -s "$mocap/cmu_10_01_soccer_kick_cs.bvh" tree/cmu/kick.BVH
    ln -s "$mocap/bandai2_wave_right_hand_normal_001.bvh" tree/other/deep/wave.bvh
    ln -s "$mocap/mixamorig_test_freebvh.bvh" tree/mixamo.bvh
    echo "not a clip" >tree/notes.txt
    c=$PWD/lib/constraints/mixamorig_test_freebvh.hand.json  # frame 23: inside every clip here
    # The reference: mwarp edit per clip into the same paths, moved aside before the batch.
    for rel in cmu/kick.BVH cmu/walk.bvh mixamo.bvh other/deep/wave.bvh; do
      mkdir -p "fout/$(dirname "$rel")" "freports/$(dirname "$rel")"
      # The constraints named relatively: the batch below gets them absolute and names them the
      # same (a path inside the current folder is named from it, however it is spelt).
      "$mwarp" edit "tree/$rel" "${c#"$PWD"/}" -o "fout/$rel" --report "freports/${rel%.*}.report.json" -q
    done
    mv fout fref/fout && mv freports fref/freports
    "$mwarp" batch --clips tree --constraints "$c" --out fout --reports freports --jobs 2 \
      --results folder.jsonl -q
    rc=$?
    ((rc == 0 || rc == 4)) || fail "folder form exit $rc"
    got=$(cd fout && find . -type f | sort | tr '\n' ' ')
    [[ $got == "./cmu/kick.BVH ./cmu/walk.bvh ./mixamo.bvh ./other/deep/wave.bvh " ]] ||
      fail "folder form wrote: $got"
    same_tree fref/fout fout || fail "folder form: outputs differ from mwarp edit's"
    same_tree fref/freports freports || fail "folder form: reports differ from mwarp edit's"
    keys=$(python3 -c 'import json,sys; print(" ".join(json.loads(l)["key"] for l in open(sys.argv[1])))' folder.jsonl)
    [[ $keys == "cmu/kick.BVH cmu/walk.bvh mixamo.bvh other/deep/wave.bvh" ]] || fail "folder keys: $keys"
    echo "ok: CSV manifest and folder form equal mwarp edit"
    ;;

  bad_jobs)
    m=bad/manifest.jsonl
    mkdir -p bad
    walk=$mocap/cmu_02_01_walk.bvh
    good=$PWD/lib/constraints/cmu_02_01_walk.hand.json
    cat >"$m" <<EOF
{"clip": "$walk", "constraints": "$good", "output": "out/good1.bvh", "report": "out/good1.report.json"}
{"clip": "$src/tests/bad/clips/missing_value.bvh", "constraints": "$good", "output": "out/malformed.bvh"}
{"clip": "missing.bvh", "constraints": "$good", "output": "out/missing.bvh"}
{"clip": "$walk", "constraints": "$src/tests/cli/data/cmu_02_01_frame_out_of_range.json", "output": "out/range.bvh"}
{"clip": "self.bvh", "constraints": "$good", "output": "self.bvh"}
{"clip": "$walk", "constraints": "$good", "output": "/dev/full"}
{"clip": "$mocap/cmu_10_01_soccer_kick_cs.bvh", "constraints": "$good", "output": "out/good2.bvh"}
EOF
    cp "$walk" bad/self.bvh
    # --contain /: one job writes /dev/full, outside the manifest's folder.
    "$mwarp" batch "$m" --jobs 2 --contain / --results bad/results.jsonl 2>bad/stderr
    rc=$?
    ((rc == 8)) || fail "exit $rc, want 8 (some jobs failed)"
    for want in \
      "$src/tests/bad/clips/missing_value.bvh:20:17: error: expected 9 channel values, found 8 (job out/malformed.bvh)" \
      "bad/missing.bvh: error: cannot open for reading: No such file or directory (job out/missing.bvh)" \
      "$src/tests/cli/data/cmu_02_01_frame_out_of_range.json: error: constraints[1].frame = 900 is outside [0, 342] (the clip has 343 frames) (job out/range.bvh)" \
      "error: -o would overwrite the input 'bad/self.bvh' (bad/self.bvh); choose another output path (job self.bvh)" \
      "/dev/full: error: cannot write: No space left on device (job /dev/full)"; do
      grep -qxF -- "$want" bad/stderr || { cat bad/stderr >&2; fail "no error line: $want"; }
    done
    python3 - bad/results.jsonl <<'EOF' || fail "results of the bad jobs"
import json, sys
rows = {r["key"]: r for r in map(json.loads, open(sys.argv[1]))}
want = {"out/good1.bvh": 0, "out/malformed.bvh": 3, "out/missing.bvh": 5, "out/range.bvh": 3,
        "self.bvh": 2, "/dev/full": 5, "out/good2.bvh": None}
assert set(rows) == set(want), sorted(rows)
for k, e in want.items():
    if e is None: assert rows[k]["exit"] in (0, 4), rows[k]; continue
    assert rows[k]["exit"] == e, (k, rows[k]["exit"], e)
    if e: assert rows[k]["status"] == "failed" and rows[k]["error"] and rows[k]["output_sha256"] is None, rows[k]
EOF
    got=$(cd bad && find out -type f | sort | tr '\n' ' ')
    [[ $got == "out/good1.bvh out/good1.report.json out/good2.bvh " ]] || fail "written: $got"
    cmp -s "$walk" bad/self.bvh || fail "the input named as output was touched"
    mkdir -p bref/bad/out
    # A job names its files as the manifest writes them, lexically normalised ("a/../b" is "b").
    (cd bref && "$mwarp" edit "$(realpath -s "$walk")" "$good" -o bad/out/good1.bvh --report bad/out/good1.report.json -q)
    cmp -s bref/bad/out/good1.bvh bad/out/good1.bvh || fail "good1 differs from mwarp edit's"
    cmp -s bref/bad/out/good1.report.json bad/out/good1.report.json || fail "good1's report differs"
    no_temporaries bad || fail "temporary files left"
    summary=$(tail -n 1 bad/stderr)
    [[ $summary =~ ^batch:\ 7\ jobs:\ [12]\ ok,\ [01]\ unmet,\ 5\ failed\; ]] || fail "summary: $summary"
    echo "ok: 5 bad jobs fail alone with their errors, the 2 good ones are written"
    ;;

  manifest_errors)
    mkdir -p me
    check() {  # check EXIT STDERR-LINE FILE-CONTENT
      printf '%s' "$3" >me/m.jsonl
      "$mwarp" batch me/m.jsonl 2>me/stderr
      local rc=$?
      ((rc == $1)) || fail "exit $rc, want $1 for: $3"
      grep -qxF -- "$2" me/stderr || { cat me/stderr >&2; fail "want: $2"; }
      [[ ! -e me/out ]] || fail "a job ran despite the manifest error"
    }
    ok='"clip": "a.bvh", "constraints": "c.json"'
    check 3 "me/m.jsonl:2: error: output: missing; expected a string" \
      "{$ok, \"output\": \"out/a.bvh\"}"$'\n'"{$ok}"$'\n'
    check 3 "me/m.jsonl:1: error: colour: unknown key; expected one of clip, constraints, output, report, roles, limits, k, swivel, soft_reach, strict, position_channels, numbers, out_of_range, far_targets, to, map" \
      "{$ok, \"output\": \"out/a.bvh\", \"colour\": 1}"
    check 3 "me/m.jsonl:3:53: error: invalid JSON: syntax error while parsing value - unexpected '}'; expected '[', '{', or a literal" \
      "{$ok, \"output\": \"out/a.bvh\"}"$'\n\n'"{$ok, \"output\":}"
    check 3 "me/m.jsonl:2: error: output 'out/a.bvh' is also the output of line 1" \
      "{$ok, \"output\": \"out/a.bvh\"}"$'\n'"{$ok, \"output\": \"out/./a.bvh\"}"
    check 3 "me/m.jsonl:1: error: swivel: expected one of keep, relative, table, learned, found string \"twist\"" \
      "{$ok, \"output\": \"out/a.bvh\", \"swivel\": \"twist\"}"
    check 3 "me/m.jsonl:1: error: soft_reach: expected a number from 0 to 0.5, found 0.7" \
      "{$ok, \"output\": \"out/a.bvh\", \"soft_reach\": 0.7}"
    check 3 "me/m.jsonl:1: error: strict: expected true or false, found string \"yes\"" \
      "{$ok, \"output\": \"out/a.bvh\", \"strict\": \"yes\"}"
    check 3 "me/m.jsonl:2: error: input 'me/out/a.bvh' is written by line 1" \
      "{$ok, \"output\": \"out/a.bvh\"}"$'\n'"{\"clip\": \"out/a.bvh\", \"constraints\": \"c.json\", \"output\": \"out/b.bvh\"}"
    printf 'clip,constraints,output,colour\na.bvh,c.json,o.bvh,1\n' >me/m.csv
    "$mwarp" batch me/m.csv 2>me/stderr; rc=$?
    ((rc == 3)) && grep -qF "me/m.csv:1: error: column 4 'colour': unknown column" me/stderr ||
      fail "CSV unknown column: exit $rc $(cat me/stderr)"
    printf 'clip,constraints,output\na.bvh,c.json\n' >me/m.csv
    "$mwarp" batch me/m.csv 2>me/stderr; rc=$?
    ((rc == 3)) && grep -qxF "me/m.csv:2: error: expected 3 fields (as the header), found 2" me/stderr ||
      fail "CSV short row: exit $rc $(cat me/stderr)"
    printf 'clip,constraints,output,k\na.bvh,c.json,o.bvh,-1\n' >me/m.csv
    "$mwarp" batch me/m.csv 2>me/stderr; rc=$?
    ((rc == 3)) && grep -qxF "me/m.csv:2: error: k: expected an integer >= 0, found -1" me/stderr ||
      fail "CSV bad k: exit $rc $(cat me/stderr)"
    "$mwarp" batch me/m.csv --clips me 2>me/stderr; rc=$?
    ((rc == 2)) || fail "manifest and --clips together: exit $rc"
    "$mwarp" batch me/m.csv --shard 4/4 2>me/stderr; rc=$?
    ((rc == 2)) && grep -qF "expected I/N with 0 <= I < N" me/stderr || fail "--shard 4/4: exit $rc"
    "$mwarp" batch me/m.csv --resume 2>me/stderr; rc=$?
    ((rc == 2)) && grep -qF -- "--resume needs --results FILE" me/stderr || fail "--resume alone: exit $rc"
    echo "ok: manifest errors name file:line and run nothing"
    ;;

  shards)
    mkdir all && cp lib/manifest.jsonl all/
    "$mwarp" batch all/manifest.jsonl --jobs 2 --results all/results.jsonl -q
    want=$?
    for i in 0 1 2 3; do
      mkdir -p "s/$i" && cp lib/manifest.jsonl "s/$i/"
      "$mwarp" batch "s/$i/manifest.jsonl" --shard "$i/4" --jobs 2 --results "res/results-$i.jsonl" -q
      rc=$?
      ((rc == 0 || rc == 4)) || fail "shard $i exit $rc"
    done
    # Disjoint, and together the whole batch: every output exactly once, bytes of the full run.
    mkdir union
    for i in 0 1 2 3; do
      (cd "s/$i/out" 2>/dev/null && find . -type f) | while read -r f; do
        [[ -e union/$f ]] && { echo "twice: $f"; continue; }
        mkdir -p "union/$(dirname "$f")" && cp "s/$i/out/$f" "union/$f"
      done
    done >twice.txt
    [[ ! -s twice.txt ]] || fail "outputs in two shards: $(head -3 twice.txt)"
    same_tree all/out union || fail "the shards' union differs from the unsharded run"
    n=$(cat res/results-*.jsonl | wc -l)
    ((n == 75)) || fail "the shards' results hold $n lines, want 75"
    # The shard of a job is the hash of its key, not of its line: independent of the others.
    python3 - res <<'EOF' || fail "shard assignment is not SHA-256(key) mod 4"
import hashlib, json, sys, glob
for i in range(4):
    for line in open(f"{sys.argv[1]}/results-{i}.jsonl"):
        key = json.loads(line)["key"]
        assert int(hashlib.sha256(key.encode()).hexdigest()[:16], 16) % 4 == i, (key, i)
EOF
    "$mwarp" batch --merge res/results-*.jsonl --results merged.jsonl 2>merge.err
    rc=$?
    ((rc == want)) || fail "merge exit $rc, want $want"
    grep -qE "^batch: merged 4 files: 75 jobs: [0-9]+ ok, [0-9]+ unmet, 0 failed$" merge.err ||
      fail "merge summary: $(cat merge.err)"
    diff <(python3 -c 'import json,sys; [print(json.loads(l)["key"]) for l in open(sys.argv[1])]' merged.jsonl) \
         <(python3 -c 'import json,sys; [print(json.loads(l)["key"]) for l in open(sys.argv[1])]' all/results.jsonl) ||
      fail "merged results are not the batch's jobs in order"
    "$mwarp" batch --merge res/results-0.jsonl res/results-1.jsonl res/results-2.jsonl 2>merge.err
    rc=$?
    m3=$(wc -l <res/results-3.jsonl)
    ((rc == 8)) && grep -qE "^batch: merged 3 files: 75 jobs: .*, $m3 missing$" merge.err &&
      grep -qE "^batch: error: job [0-9]+ of 75 is in none of the results files$" merge.err ||
      fail "merge without shard 3: exit $rc $(cat merge.err)"
    "$mwarp" batch --merge res/results-0.jsonl res/results-0.jsonl 2>merge.err
    rc=$?
    ((rc == 3)) && grep -qF "is also in res/results-0.jsonl" merge.err || fail "shard twice: exit $rc"
    echo "ok: 4 shards are disjoint, cover the batch, and merge to its summary"
    ;;

  dry_run_and_progress)
    mkdir d && cp lib/manifest.jsonl d/
    "$mwarp" batch d/manifest.jsonl --dry-run --shard 1/3 >d/list 2>d/stderr || fail "dry run exit $?"
    [[ ! -e d/out ]] || fail "the dry run wrote outputs"
    n=$(wc -l <d/list)
    grep -qxF "batch (shard 1/3: $n of 75 jobs): dry run: $n jobs would run, 0 done and unchanged (skipped)" d/stderr ||
      fail "dry run summary: $(cat d/stderr)"
    [[ $(cut -f1 d/list | sort -u) == run ]] || fail "dry run lines: $(head -2 d/list)"
    "$mwarp" batch d/manifest.jsonl --jobs 2 2>d/pipe.err
    ! grep -q $'\r' d/pipe.err || fail "a progress bar in a pipe"
    rm -rf d/out
    # On a terminal: script(1) gives the run a pseudo-terminal.
    script -qec "\"$mwarp\" batch d/manifest.jsonl --jobs 2" /dev/null >d/tty.out 2>&1
    grep -qaE $'\r\033\\[K\\[=+\\] 75/75 jobs, 0 failed, [0-9.]+ jobs/s' d/tty.out ||
      fail "no progress bar on a terminal: $(tr '\r' '\n' <d/tty.out | tail -3)"
    echo "ok: --dry-run lists and writes nothing; the progress bar shows only on a terminal"
    ;;
  *) fail "unknown case" ;;
esac
