#!/usr/bin/env bash
# Retarget jobs in `mwarp batch`, through the real binary, against independent truth: one
# `mwarp retarget` process per job (the reference), sha256sum, and the jobs' own list.
# Usage: batch_test.sh MWARP MOCAP_DIR WORK CASE
#   manifest: retarget jobs ("to", "map", a CSV report) mixed with an edit job, run with --jobs 1
#     and 2: every output, report and map-driven output byte for byte that of `mwarp retarget`
#     given the same paths (from the manifest's folder); the results lines carry "to" and "map"
#     and the SHA-256 of what was written; --resume skips every job; a changed target reruns
#     exactly the jobs onto it; the CSV form of the manifest gives the same bytes.
#   folder: --clips DIR --to TARGET [--map MAP] --out DIR --reports DIR equals `mwarp retarget`
#     per clip, keys are the relative paths.
#   errors: a retarget line with "constraints", a "map" without "to", --map without --to, and
#     --to together with --constraints are errors naming the line or flag; nothing runs.
set -uo pipefail
mwarp=$1 mocap=$2 work=$3 case=$4
fail() { echo "FAIL: $case: $*" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work"
cd "$work" || exit 1

# The library: three short clips of three rigs, and two target characters (the rigs' files: their
# HIERARCHY counts, their motion is ignored). Clips cut to 60 frames keep the case fast (the
# Mixamo clip has 69).
mkdir -p lib/clips lib/rigs
cut_clip() {  # cut_clip IN OUT FRAMES
  python3 - "$1" "$2" "$3" <<'EOF'
import re, sys
src, dst, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
data = open(src, "rb").read()
lines = data.splitlines(keepends=True)
out, frames_at, i = [], None, 0
for i, l in enumerate(lines):
    out.append(l)
    if l.strip().startswith(b"Frames:"):
        frames_at = len(out) - 1
    if l.strip().startswith(b"Frame Time"):
        break
ending = b"\r\n" if lines[frames_at].endswith(b"\r\n") else b"\n"
out[frames_at] = b"Frames: %d" % n + ending
out += lines[i + 1:i + 1 + n]
open(dst, "wb").write(b"".join(out))
EOF
}
cut_clip "$mocap/cmu_02_01_walk.bvh" lib/clips/walk.bvh 60
cut_clip "$mocap/mixamorig_test_freebvh.bvh" lib/clips/mixamo.bvh 60
cut_clip "$mocap/cmu_131_01_walk_3dsmax.bvh" lib/clips/max.bvh 60
cut_clip "$mocap/cmu_05_20_dance_daz.bvh" lib/rigs/daz.bvh 1
cut_clip "$mocap/cmu_05_20_dance_mb.bvh" lib/rigs/mb.bvh 1
cut_clip "$mocap/cmu_02_01_walk.bvh" lib/clips/walk2.bvh 50

# reference DIR: `mwarp retarget` per retarget line of DIR/manifest.jsonl, run in DIR; exit codes
# in DIR/rc.
reference() {
  local dir=$1
  python3 - "$dir/manifest.jsonl" >"$dir/cmds" <<'EOF'
import json, shlex, sys
for line in open(sys.argv[1]):
    j = json.loads(line)
    if "to" not in j:
        continue
    args = ["retarget", j["clip"], "--to", j["to"], "-o", j["output"]]
    if "report" in j: args += ["--report", j["report"]]
    if "map" in j: args += ["--map", j["map"]]
    print(j["output"] + "\t" + " ".join(shlex.quote(a) for a in args))
EOF
  (cd "$dir" && mkdir -p out && while IFS=$'\t' read -r output cmd; do
     eval "\"$mwarp\" $cmd -q"
     echo "$output $?"
   done <cmds >rc)
}

same_tree() { diff -r "$1" "$2" >/dev/null || { diff -rq "$1" "$2" | head -5 >&2; return 1; }; }

case $case in
  manifest)
    # A map written once by `mwarp retarget`, used by one job of the batch.
    mkdir -p lib/maps
    (cd lib && "$mwarp" retarget clips/walk2.bvh --to rigs/daz.bvh -o walk2_probe.bvh \
       --write-map maps/walk_onto_daz.json -q && rm walk2_probe.bvh) || fail "writing the map"
    [[ -s lib/maps/walk_onto_daz.json ]] || fail "no map written"
    cat >lib/manifest.jsonl <<'EOF'
{"clip": "clips/walk.bvh", "to": "rigs/daz.bvh", "output": "out/walk_daz.bvh", "report": "out/walk_daz.report.json"}
{"clip": "clips/mixamo.bvh", "to": "rigs/mb.bvh", "output": "out/mixamo_mb.bvh", "report": "out/mixamo_mb.csv"}
{"clip": "clips/max.bvh", "to": "rigs/daz.bvh", "output": "out/max_daz.bvh"}
{"clip": "clips/walk2.bvh", "to": "rigs/daz.bvh", "map": "maps/walk_onto_daz.json", "output": "out/walk2_daz.bvh", "report": "out/walk2_daz.report.json"}
EOF
    mkdir ref && cp -r lib/clips lib/rigs lib/maps lib/manifest.jsonl ref/
    reference ref
    want=0
    grep -qv ' [04]$' ref/rc && fail "a reference retarget failed: $(cat ref/rc)"
    grep -q ' 4$' ref/rc && want=4
    # One edit job among them: the batch runs both kinds.
    echo '{"clip": "clips/walk.bvh", "constraints": "hand.json", "output": "out/walk_edit.bvh"}' >>lib/manifest.jsonl
    cat >lib/hand.json <<'EOF'
{"version": 1, "constraints": [{"frame": 30, "effector": "right_hand", "offset": [0, 3, 0]}]}
EOF
    (cd lib && "$mwarp" edit clips/walk.bvh hand.json -o ../ref/out/walk_edit.bvh -q)
    erc=$?
    ((erc == 0 || erc == 4)) || fail "the reference edit exited $erc"
    ((erc == 4)) && want=4
    for n in 1 2; do
      mkdir "j$n" && cp -r lib/clips lib/rigs lib/maps lib/manifest.jsonl lib/hand.json "j$n/"
      # Run from another folder, the manifest named by a longer path: the names stay the manifest's.
      "$mwarp" batch "$PWD/j$n/manifest.jsonl" --jobs "$n" --results "j$n/results.jsonl" -q
      rc=$?
      ((rc == want)) || fail "--jobs $n exit $rc, want $want"
      same_tree ref/out "j$n/out" || fail "--jobs $n: outputs differ from mwarp retarget's"
      [[ -z $(find "j$n" -name '.*.mwarp-*') ]] || fail "--jobs $n left temporary files"
      python3 - "j$n/results.jsonl" ref/rc <<'EOF' || fail "--jobs $n: results file"
import hashlib, json, os, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
rc = dict(l.split() for l in open(sys.argv[2]))
here = os.path.dirname(sys.argv[1])
assert [r["index"] for r in rows] == list(range(5)), [r["index"] for r in rows]
for r in rows:
    key = r["key"]
    if key == "out/walk_edit.bvh":
        assert "to" not in r and "map" not in r and r["constraints"] == "hand.json", r
        continue
    assert r["exit"] == int(rc[key]), (key, r["exit"], rc[key])
    assert r["to"].startswith("rigs/") and r["constraints"] == "", r
    assert r["map"] == ("maps/walk_onto_daz.json" if key == "out/walk2_daz.bvh" else None), r
    assert r["inputs"]["to"] and r["inputs"]["clip"], r["inputs"]
    assert bool(r["inputs"]["map"]) == (r["map"] is not None), r["inputs"]
    assert r["summary"].startswith("60 frames onto rigs/") or r["summary"].startswith("50 frames onto rigs/"), r["summary"]
    assert r["met"] <= r["constraints_total"] and r["frames"] in (50, 60), r
    for what, path in (("output_sha256", r["output"]), ("report_sha256", r["report"])):
        if path is None:
            assert r[what] is None, r
            continue
        digest = hashlib.sha256(open(os.path.join(here, path), "rb").read()).hexdigest()
        assert r[what] == digest, (key, what)
    assert not r["resumed"] and r["error"] is None, r
EOF
    done
    # The CSV report is CSV, the JSON report JSON.
    head -c 200 j1/out/mixamo_mb.csv | grep -q ',' || fail "the CSV report is not CSV"
    python3 -c 'import json,sys; json.load(open(sys.argv[1]))' j1/out/walk_daz.report.json ||
      fail "the JSON report does not parse"
    # --resume: nothing runs again, the results keep every job.
    "$mwarp" batch j1/manifest.jsonl --jobs 2 --results j1/results.jsonl --resume 2>j1/resume.err
    rc=$?
    ((rc == want)) || fail "--resume exit $rc, want $want"
    grep -q '(5 resumed)' j1/resume.err || { cat j1/resume.err >&2; fail "--resume reran jobs"; }
    # A changed target: the three jobs onto it run again, the others are resumed.
    printf '\n' >>j1/rigs/daz.bvh
    "$mwarp" batch j1/manifest.jsonl --jobs 2 --results j1/results.jsonl --resume 2>j1/resume2.err
    grep -q '(2 resumed)' j1/resume2.err || { cat j1/resume2.err >&2; fail "a changed target: want 3 jobs rerun"; }
    # The CSV form of the same manifest.
    mkdir csv && cp -r lib/clips lib/rigs lib/maps lib/hand.json csv/
    python3 - lib/manifest.jsonl >csv/manifest.csv <<'EOF'
import csv, json, sys
w = csv.writer(sys.stdout, lineterminator="\n")
cols = ["clip", "to", "map", "constraints", "output", "report"]
w.writerow(cols)
for line in open(sys.argv[1]):
    j = json.loads(line)
    w.writerow([j.get(c, "") for c in cols])
EOF
    "$mwarp" batch csv/manifest.csv --jobs 2 -q
    rc=$?
    ((rc == want)) || fail "CSV manifest exit $rc"
    same_tree ref/out csv/out || fail "CSV manifest: outputs differ from mwarp retarget's"
    echo "ok: 4 retarget jobs and an edit job at --jobs 1 and 2 equal mwarp retarget / edit; resume; CSV"
    ;;

  folder)
    mkdir -p fref
    mkdir -p fout freports
    for rel in max.bvh mixamo.bvh walk.bvh; do
      "$mwarp" retarget "lib/clips/$rel" --to lib/rigs/daz.bvh -o "fout/$rel" \
        --report "freports/${rel%.bvh}.report.json" -q
      rc=$?
      ((rc == 0 || rc == 4)) || fail "reference retarget of $rel exit $rc"
    done
    rm lib/clips/walk2.bvh
    mv fout fref/fout && mv freports fref/freports
    "$mwarp" batch --clips lib/clips --to lib/rigs/daz.bvh --out fout --reports freports --jobs 2 \
      --results folder.jsonl -q
    rc=$?
    ((rc == 0 || rc == 4)) || fail "folder form exit $rc"
    same_tree fref/fout fout || fail "folder form: outputs differ from mwarp retarget's"
    same_tree fref/freports freports || fail "folder form: reports differ from mwarp retarget's"
    keys=$(python3 -c 'import json,sys; print(" ".join(json.loads(l)["key"] + "@" + json.loads(l)["to"] for l in open(sys.argv[1])))' folder.jsonl)
    [[ $keys == "max.bvh@lib/rigs/daz.bvh mixamo.bvh@lib/rigs/daz.bvh walk.bvh@lib/rigs/daz.bvh" ]] ||
      fail "folder keys: $keys"
    # With a map.
    "$mwarp" retarget lib/clips/walk.bvh --to lib/rigs/daz.bvh -o walk_probe.bvh --write-map map.json -q
    "$mwarp" retarget lib/clips/walk.bvh --to lib/rigs/daz.bvh --map map.json -o walk_map.bvh -q
    mkdir -p mclips && cp lib/clips/walk.bvh mclips/
    "$mwarp" batch --clips mclips --to lib/rigs/daz.bvh --map map.json --out mout -q
    cmp -s walk_map.bvh mout/walk.bvh || fail "folder form with --map differs from mwarp retarget --map"
    echo "ok: the folder form with --to (and --map) equals mwarp retarget per clip"
    ;;

  errors)
    mkdir -p me && cp lib/clips/walk.bvh lib/rigs/daz.bvh me/
    check() {  # check EXIT STDERR-LINE FILE-CONTENT
      printf '%s\n' "$3" >me/m.jsonl
      "$mwarp" batch me/m.jsonl 2>me/stderr
      local rc=$?
      ((rc == $1)) || fail "exit $rc, want $1 for: $3"
      grep -qxF -- "$2" me/stderr || { cat me/stderr >&2; fail "want: $2"; }
      [[ -z $(find me -name '*.out.bvh') ]] || fail "a job ran for: $3"
    }
    check 3 'me/m.jsonl:1: error: constraints: a retarget job (with "to") takes no constraints: it is a key of edit jobs' \
      '{"clip": "walk.bvh", "to": "daz.bvh", "constraints": "c.json", "output": "a.out.bvh"}'
    check 3 'me/m.jsonl:1: error: map: a map belongs to a retarget job: give "to" too' \
      '{"clip": "walk.bvh", "constraints": "c.json", "map": "m.json", "output": "a.out.bvh"}'
    check 3 'me/m.jsonl:1: error: k: a retarget job (with "to") takes no k: it is a key of edit jobs' \
      '{"clip": "walk.bvh", "to": "daz.bvh", "k": 3, "output": "a.out.bvh"}'
    check 3 'me/m.jsonl:2: error: input '"'"'me/a.out.bvh'"'"' is written by line 1' \
      $'{"clip": "walk.bvh", "to": "daz.bvh", "output": "a.out.bvh"}\n{"clip": "walk.bvh", "to": "a.out.bvh", "output": "b.out.bvh"}'
    "$mwarp" batch --clips me --map x.json --constraints c.json --out o 2>me/stderr
    rc=$?
    ((rc == 2)) && grep -qF -- "--map is a retarget's" me/stderr || { cat me/stderr >&2; fail "--map without --to: exit $rc"; }
    "$mwarp" batch --clips me --to me/daz.bvh --constraints c.json --out o 2>me/stderr
    rc=$?
    ((rc == 2)) && grep -qF "one of --constraints FILE (edits) or --to TARGET (retargets)" me/stderr ||
      { cat me/stderr >&2; fail "--to with --constraints: exit $rc"; }
    # A retarget job whose target has no legs fails alone (exit 3 in its line), the batch exits 8.
    printf 'HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  End Site\n  {\n    OFFSET 0 10 0\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.033333\n0 0 0 0 0 0\n' >me/stick.bvh
    printf '%s\n' '{"clip": "walk.bvh", "to": "stick.bvh", "output": "s.out.bvh"}' \
      '{"clip": "walk.bvh", "to": "daz.bvh", "output": "d.out.bvh"}' >me/m2.jsonl
    "$mwarp" batch me/m2.jsonl --results me/r.jsonl -q 2>me/stderr
    rc=$?
    ((rc == 8)) || fail "a bad target: batch exit $rc, want 8"
    [[ -s me/d.out.bvh && ! -e me/s.out.bvh ]] || fail "a bad target: want only the good job written"
    python3 - me/r.jsonl <<'EOF' || fail "a bad target: results"
import json, sys
rows = {r["key"]: r for r in map(json.loads, open(sys.argv[1]))}
assert rows["s.out.bvh"]["exit"] == 3 and "stick.bvh" in rows["s.out.bvh"]["error"], rows["s.out.bvh"]
assert rows["d.out.bvh"]["exit"] in (0, 4), rows["d.out.bvh"]
EOF
    echo "ok: retarget manifest and flag errors name their line or flag; a bad target fails alone"
    ;;

  *) fail "unknown case" ;;
esac
