#!/usr/bin/env bash
# Issue 22's reproducers through the real binary: batch, plot --batch and terrain inputs as a
# pipeline meets them (manifests written by other scripts, results files from other machines,
# height maps from the web). Run as root, as CI does; a case that needs a system folder to be
# writable runs in a private mount namespace with a stand-in bind-mounted over /etc (never the
# real /etc). Each case checks the exit code, the words of the error, and that nothing it must not
# touch changed.
# Usage: hostile_test.sh MWARP SOURCE_DIR WORK CASE
set -uo pipefail
mwarp=$1 src=$2 work=$3 case=$4
fail() { echo "FAIL: $case: $*" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work"
cd "$work" || exit 1
walk=$src/data/walk.bvh
wave=$src/examples/constraints/reach_and_wave.json
cp "$walk" walk.bvh
cp "$wave" wave.json

# expect RC TEXT COMMAND...: runs COMMAND, checks its exit code and that its stderr holds TEXT.
expect() {
  local want=$1 text=$2
  shift 2
  "$@" >out.txt 2>err.txt
  local rc=$?
  ((rc == want)) || fail "exit $rc, want $want: $* :: $(head -c 600 err.txt)"
  grep -qF -- "$text" err.txt || fail "stderr lacks '$text': $(head -c 600 err.txt)"
}
unchanged() { cmp -s "$1" "$2" || fail "$1 changed"; }
no_temporaries() {
  local d
  for d in "$@"; do
    if find "$d" -maxdepth 3 -name '.*.mwarp-*' | grep -q .; then
      fail "left in $d: $(find "$d" -maxdepth 3 -name '.*.mwarp-*')"
    fi
  done
}
# manifest FILE OUTPUT...: one job per OUTPUT (walk.bvh + wave.json).
manifest() {
  local file=$1
  shift
  : >"$file"
  local o
  for o in "$@"; do
    printf '{"clip": "walk.bvh", "constraints": "wave.json", "output": "%s"}\n' "$o" >>"$file"
  done
}
# in_private_etc COMMAND...: COMMAND in a private mount namespace where /etc is the folder
# fake_etc (a copy of what the loader needs and a passwd to be protected).
in_private_etc() {
  mkdir -p fake_etc
  cp /etc/ld.so.cache fake_etc/ 2>/dev/null
  [[ -f fake_etc/passwd ]] || printf 'root:x:0:0::/root:/bin/sh\n' >fake_etc/passwd
  unshare -m bash -c 'mount --make-rprivate / && mount --bind "$0/fake_etc" /etc && exec "$@"' \
    "$work" "$@"
}
png() {  # png FILE WIDTH HEIGHT DEPTH: a grayscale PNG header with one tiny IDAT
  python3 - "$@" <<'EOF'
import struct, sys, zlib
f, w, h, d = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
def chunk(t, b): return struct.pack('>I', len(b)) + t + b + struct.pack('>I', zlib.crc32(t + b))
open(f, 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, d, 0, 0, 0, 0))
                    + chunk(b'IDAT', zlib.compress(b'\0' * 8)) + chunk(b'IEND', b''))
EOF
}
terrain_json() { printf '{"version": 1, "height_map": "%s", "origin": [0, 0], "cell_size": 1}\n' "$2" >"$1"; }

case $case in
  png_huge)  # 4294967295 x 4294967295 overflowed width x height; 8192 x 8192 16-bit cost 640 MB
    png huge.png 4294967295 4294967295 8
    terrain_json huge.json huge.png
    expect 3 "huge.png: error: image size 4294967295 x 4294967295: expected 1 to 67108864 samples" \
      "$mwarp" terrain walk.bvh --terrain huge.json -o o.bvh
    png forged.png 8192 8192 16
    terrain_json forged.json forged.png
    /usr/bin/time -f '%M' -o rss.txt "$mwarp" terrain walk.bvh --terrain forged.json -o o.bvh \
      2>err.txt
    rc=$?
    ((rc == 3)) || fail "forged PNG: exit $rc"
    grep -qF "cannot hold 8192 x 8192 samples of 16 bit" err.txt || fail "$(cat err.txt)"
    (($(tail -1 rss.txt) < 100000)) || fail "forged PNG: $(tail -1 rss.txt) KB resident"
    [[ ! -e o.bvh ]] || fail "an output was written"
    ;;
  fifo_inputs)  # a FIFO blocked for ever as a height map (and as a clip or constraints)
    mkfifo map.pgm fifo.bvh fifo.json
    terrain_json fifo_map.json map.pgm
    expect 5 "map.pgm: error: is a FIFO, not a regular file" \
      timeout 10 "$mwarp" terrain walk.bvh --terrain fifo_map.json -o o.bvh
    expect 5 "fifo.bvh: error: is a FIFO, not a regular file" \
      timeout 10 "$mwarp" edit fifo.bvh wave.json -o o.bvh
    expect 5 "fifo.json: error: is a FIFO, not a regular file" \
      timeout 10 "$mwarp" edit walk.bvh fifo.json -o o.bvh
    expect 5 "/dev/zero: error: is a character device, not a regular file" \
      timeout 10 "$mwarp" info /dev/zero
    # '-' is still a stream.
    "$mwarp" edit - wave.json -o o.bvh -q <walk.bvh || fail "edit - < clip: exit $?"
    ;;
  results_names_an_input)  # --results replaced the manifest, truncated a linked clip
    manifest m.jsonl out/a.bvh
    cp m.jsonl m.saved
    expect 2 "--results m.jsonl is the manifest" "$mwarp" batch m.jsonl --results m.jsonl
    unchanged m.jsonl m.saved
    ln -s walk.bvh link.jsonl
    expect 2 "is the file walk.bvh of job 'out/a.bvh'" "$mwarp" batch m.jsonl --results link.jsonl
    unchanged walk.bvh "$walk"
    ln wave.json hard.jsonl
    expect 2 "is the file wave.json of job 'out/a.bvh'" "$mwarp" batch m.jsonl --results hard.jsonl
    unchanged wave.json "$wave"
    [[ ! -e out ]] || fail "a refused batch created out/"
    ;;
  results_in_system_folders)  # through a link into /etc: overwritten, then "refused"
    manifest m.jsonl out/a.bvh
    expect 5 "refusing to create or replace the regular file /dev/mwarp_results.jsonl" \
      "$mwarp" batch m.jsonl --results /dev/mwarp_results.jsonl
    [[ ! -e /dev/mwarp_results.jsonl ]] || fail "a results file was created in /dev"
    [[ ! -e out ]] || fail "jobs ran"
    printf 'root:x:0:0::/root:/bin/sh\n' >passwd.saved
    mkdir -p fake_etc && cp passwd.saved fake_etc/passwd
    ln -s /etc/passwd results.jsonl
    expect 5 "the path reaches the system folder /etc through a symbolic link" \
      in_private_etc "$mwarp" batch m.jsonl --results results.jsonl
    unchanged fake_etc/passwd passwd.saved
    # A folder that does not exist yet, through a symlinked folder into /etc: refused before it
    # is created.
    ln -s /etc etc_link
    expect 5 "through a symbolic link" \
      in_private_etc "$mwarp" batch m.jsonl --results etc_link/new/results.jsonl
    [[ ! -e fake_etc/new ]] || fail "a folder was created in /etc"
    ;;
  folders_in_system_folders)  # job outputs and plot --batch created folders in /dev, /sys, /etc
    printf '%s\n' \
      '{"clip": "walk.bvh", "constraints": "wave.json", "output": "/dev/mwarp_new/a.bvh"}' \
      '{"clip": "walk.bvh", "constraints": "wave.json", "output": "/sys/mwarp_new/b.bvh"}' \
      '{"clip": "walk.bvh", "constraints": "wave.json", "output": "etc_link/mwarp_new/c.bvh"}' \
      '{"clip": "walk.bvh", "constraints": "wave.json", "output": "ok/d.bvh"}' >m.jsonl
    mkdir -p fake_etc
    ln -s /etc etc_link
    in_private_etc "$mwarp" batch m.jsonl --contain / --results r.jsonl >out.txt 2>err.txt
    rc=$?
    ((rc == 8)) || fail "exit $rc, want 8: $(cat err.txt)"
    [[ ! -e /dev/mwarp_new && ! -e /sys/mwarp_new && ! -e fake_etc/mwarp_new ]] ||
      fail "a folder was created in a system folder"
    [[ -f ok/d.bvh ]] || fail "the good job was not written"
    [[ $(grep -c '"exit":5,' r.jsonl) == 3 ]] || fail "want 3 jobs failed with exit 5: $(cat r.jsonl)"
    grep -qF "refusing" r.jsonl || fail "no refusal in the results"
    # plot --batch: its pages' folder through a symlinked folder into /etc, its index in a new
    # folder of /dev: refused, no folder created.
    expect 5 "the path reaches the system folder /etc through a symbolic link" \
      in_private_etc "$mwarp" plot --batch r.jsonl -o etc_link/mwarp_index.html
    [[ ! -e fake_etc/mwarp_index_jobs && ! -e fake_etc/mwarp_index.html ]] ||
      fail "plot --batch created a folder or file in /etc"
    expect 5 "/dev/mwarp_new" "$mwarp" plot --batch r.jsonl -o /dev/mwarp_new/index.html
    [[ ! -e /dev/mwarp_new ]] || fail "plot --batch created a folder in /dev"
    ;;
  same_file_other_spelling)  # two jobs, one output through a symlinked folder; input via link
    mkdir out && ln -s out alias
    manifest m.jsonl out/a.bvh alias/a.bvh
    expect 3 "m.jsonl:2: error: 'alias/a.bvh' is written by two jobs (also by line 1)" \
      "$mwarp" batch m.jsonl
    printf '%s\n' \
      '{"clip": "walk.bvh", "constraints": "wave.json", "output": "out/a.bvh"}' \
      '{"clip": "alias/a.bvh", "constraints": "wave.json", "output": "out/b.bvh"}' >m2.jsonl
    expect 3 "m2.jsonl:2: error: input 'alias/a.bvh' is written by line 1" "$mwarp" batch m2.jsonl
    # A job writing its own input through a hard link fails alone when it runs (exit 8).
    ln walk.bvh hard.bvh
    manifest m3.jsonl hard.bvh
    expect 8 "error: -o would overwrite the input 'walk.bvh' (hard.bvh)" "$mwarp" batch m3.jsonl
    unchanged walk.bvh "$walk"
    ;;
  control_characters)  # a NUL cut a path, so two jobs wrote one file
    printf '%s\n' \
      '{"clip": "walk.bvh", "constraints": "wave.json", "output": "a.bvh\u0000x"}' \
      '{"clip": "walk.bvh", "constraints": "wave.json", "output": "a.bvh\u0000y"}' >nul.jsonl
    expect 3 "nul.jsonl:1" "$mwarp" batch nul.jsonl
    grep -qF 'a control character (U+0000) in the path "a.bvh\u0000x"' err.txt || fail "$(cat err.txt)"
    printf 'clip,constraints,output\nwalk.bvh,wave.json,a.bvh\0x\n' >nul.csv
    expect 3 "nul.csv:2" "$mwarp" batch nul.csv
    grep -qF "control character (U+0000)" err.txt || fail "$(cat err.txt)"
    printf 'clip,constraints,output\nwalk.bvh,wave.json,caf\xe9.bvh\n' >latin1.csv
    expect 3 "latin1.csv:2:23: error: byte 0xE9 is not UTF-8" "$mwarp" batch latin1.csv
    printf '{"clip": "walk.bvh", "constraints": "wave.json", "output": "caf\xe9.bvh"}\n' >latin1.jsonl
    expect 3 "latin1.jsonl:1:" "$mwarp" batch latin1.jsonl
    # A lone CR ends a row: it is not part of the output's name.
    printf 'clip,constraints,output\rwalk.bvh,wave.json,cr.bvh\r' >cr.csv
    "$mwarp" batch cr.csv -q || fail "cr.csv: exit $?"
    [[ -f cr.bvh && ! -e $'cr.bvh\r' ]] || fail "a lone CR stayed in the output name: $(ls)"
    ls -A | grep -q '\.mwarp-' && fail "temporaries left"
    ;;
  contain)  # manifests wrote ../.. and absolute paths anywhere
    mkdir lib && cp walk.bvh wave.json lib/
    printf '%s\n' '{"clip": "walk.bvh", "constraints": "wave.json", "output": "../escaped.bvh"}' \
      >lib/up.jsonl
    expect 3 "lib/up.jsonl:1: error: output '../escaped.bvh' lies outside $work/lib (the manifest's folder, the default of --contain)" \
      "$mwarp" batch lib/up.jsonl
    printf '{"clip": "walk.bvh", "constraints": "wave.json", "output": "%s/abs.bvh"}\n' "$work" \
      >lib/abs.jsonl
    expect 3 "lies outside" "$mwarp" batch lib/abs.jsonl
    ln -s .. lib/parent
    printf '%s\n' '{"clip": "walk.bvh", "constraints": "wave.json", "output": "parent/via_link.bvh"}' \
      >lib/link.jsonl
    expect 3 "lies outside" "$mwarp" batch lib/link.jsonl
    [[ ! -e escaped.bvh && ! -e abs.bvh && ! -e via_link.bvh ]] || fail "written outside"
    "$mwarp" batch lib/up.jsonl --contain "$work" -q || fail "--contain $work: exit $?"
    [[ -f escaped.bvh ]] || fail "--contain did not allow ../escaped.bvh"
    "$mwarp" batch lib/abs.jsonl --contain / -q || fail "--contain /: exit $?"
    [[ -f abs.bvh ]] || fail "--contain / did not allow the absolute path"
    ;;
  results_atomic)  # two shards at once lost lines; a killed rerun emptied the complete file
    for i in $(seq 0 39); do printf 'out/j%02d.bvh\n' "$i"; done >outs
    # shellcheck disable=SC2046
    manifest m.jsonl $(cat outs)
    "$mwarp" batch m.jsonl --results r.jsonl -q
    rc=$?
    ((rc == 0 || rc == 4)) || fail "first run: exit $rc"
    cp r.jsonl r.saved
    [[ $(wc -l <r.jsonl) == 40 ]] || fail "results: $(wc -l <r.jsonl) lines"
    # A rerun without --resume, killed once its journal exists: the complete file stays.
    rm -rf out
    "$mwarp" batch m.jsonl --results r.jsonl --jobs 1 -q &
    pid=$!
    for _ in $(seq 200); do
      ls -A | grep -q '^\.r\.jsonl\.mwarp-.*\.journal$' && break
      sleep 0.02
    done
    kill -KILL "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
    killed=$pid
    unchanged r.jsonl r.saved
    # A second shard on the same results file while the first runs: refused at once (exit 5),
    # the first's lines all there.
    "$mwarp" batch m.jsonl --shard 0/2 --results r.jsonl --resume --jobs 1 -q &
    pid=$!
    for _ in $(seq 200); do
      ls -A | grep -q '^\.r\.jsonl\.mwarp-.*\.run$' && break
      sleep 0.02
    done
    "$mwarp" batch m.jsonl --shard 1/2 --results r.jsonl --resume >out.txt 2>err.txt
    rc2=$?
    wait "$pid"
    rc1=$?
    if ((rc2 == 5)); then
      grep -qF "another run (pid $pid) is writing this results file" err.txt || fail "$(cat err.txt)"
    else
      # The first had already finished (a fast machine): then the second simply ran after it.
      ((rc2 == 0 || rc2 == 4)) || fail "second shard: exit $rc2: $(cat err.txt)"
    fi
    ((rc1 == 0 || rc1 == 4)) || fail "first shard: exit $rc1"
    # The results file is one whole shard's: every line parses, one shard, in job order.
    python3 - r.jsonl <<'EOF' || fail "results file is not whole"
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
assert rows and len({r["shard"] for r in rows}) == 1, [r["shard"] for r in rows]
assert [r["index"] for r in rows] == sorted(r["index"] for r in rows)
EOF
    # The killed rerun may leave the lock and the temporary of the output it was committing
    # (README Hardening: they stay after a kill until the next run on that output; --resume
    # skipped them all). The temporary names its owner's pid: only the killed run's are removed.
    find out -maxdepth 1 -name '.*.mwarp-*.lock' -delete
    find out -maxdepth 1 -name ".*.mwarp-*-*-$killed-*" -delete
    no_temporaries .
    ;;
  merge_other_batch)  # merged a shard of another batch; "of": 2e9 allocated without bound
    manifest a.jsonl out/a1.bvh out/a2.bvh out/a3.bvh out/a4.bvh
    printf '%s\n' '{"clip": "walk.bvh", "constraints": "wave.json", "output": "out/a1.bvh", "k": 3}' \
      '{"clip": "walk.bvh", "constraints": "wave.json", "output": "out/a2.bvh", "k": 3}' \
      '{"clip": "walk.bvh", "constraints": "wave.json", "output": "out/a3.bvh", "k": 3}' \
      '{"clip": "walk.bvh", "constraints": "wave.json", "output": "out/a4.bvh", "k": 3}' >b.jsonl
    "$mwarp" batch a.jsonl --shard 0/2 --results a0.jsonl -q
    "$mwarp" batch b.jsonl --shard 1/2 --results b1.jsonl -q
    "$mwarp" batch a.jsonl --shard 1/2 --results a1.jsonl -q
    expect 3 "a line of another batch" "$mwarp" batch --merge a0.jsonl b1.jsonl
    "$mwarp" batch --merge a0.jsonl a1.jsonl --results merged.jsonl -q || fail "merge: exit $?"
    [[ $(wc -l <merged.jsonl) == 4 ]] || fail "merged: $(wc -l <merged.jsonl) lines"
    expect 2 "is one of the files to merge" "$mwarp" batch --merge a0.jsonl a1.jsonl --results a1.jsonl
    head -1 merged.jsonl | sed 's/"of": *4/"of": 2e9/' >forged.jsonl
    grep -q '"of": 2e9' forged.jsonl || fail "could not forge"
    /usr/bin/time -f '%M' -o rss.txt "$mwarp" batch --merge forged.jsonl >out.txt 2>err.txt
    rc=$?
    ((rc == 3 || rc == 8)) || fail "forged of: exit $rc: $(cat err.txt)"
    (($(tail -1 rss.txt) < 100000)) || fail "forged of: $(tail -1 rss.txt) KB resident"
    ;;
  plot_batch)  # -o over a job's BVH; a forged clip copied into the page; /dev/zero aborted it
    manifest m.jsonl out/a.bvh out/b.bvh
    "$mwarp" batch m.jsonl --results r.jsonl -q
    cp out/a.bvh a.saved
    expect 2 "would overwrite out/a.bvh, a file of the batch" \
      "$mwarp" plot --batch r.jsonl -o out/a.bvh
    unchanged out/a.bvh a.saved
    # A file outside the batch's folders (beside the test's folder), and a line whose base
    # climbs to reach it.
    rm -rf "$work.secret" && mkdir "$work.secret" && printf 'TOPSECRET-TOKEN rest\n' >"$work.secret/s.bvh"
    mkdir pages && cp r.jsonl pages/
    cp r.jsonl pages/r2.jsonl
    python3 - pages/r.jsonl "$work.secret/s.bvh" <<'EOF'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
rows[0]["clip"] = sys.argv[2]
rows[1]["clip"] = "/dev/zero"
rows[0]["base"] = rows[1]["base"] = "../"
open(sys.argv[1], "w").write("".join(json.dumps(r) + "\n" for r in rows))
EOF
    "$mwarp" plot --batch pages/r.jsonl -o pages/index.html 2>err.txt
    rc=$?
    ((rc == 0)) || fail "forged results: exit $rc: $(cat err.txt)"
    grep -q TOPSECRET pages/index.html pages/index_jobs/* 2>/dev/null && fail "the page copies a file outside the batch"
    grep -qF "not drawn" pages/index.html || fail "the jobs are not listed as not drawn"
    grep -qF "lies outside the batch's folders" err.txt || fail "$(cat err.txt)"
    # A base that climbs farther (forged "../../.."): its files are not read, the job is listed.
    python3 - pages/r2.jsonl "$(basename "$work").secret/s.bvh" <<'EOF'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
rows[0]["clip"] = sys.argv[2]
rows[0]["base"] = "../.."
open(sys.argv[1], "w").write("".join(json.dumps(r) + "\n" for r in rows))
EOF
    "$mwarp" plot --batch pages/r2.jsonl -o pages/index2.html 2>err.txt || fail "r2: exit $?"
    grep -q TOPSECRET pages/index2.html pages/index2_jobs/* 2>/dev/null && fail "the page copies a file outside the batch (base ../..)"
    grep -qF "lies outside the batch's folders" err.txt || fail "r2: $(cat err.txt)"
    rm -rf "$work.secret"
    ;;
  options_in_range)  # --min-duration beyond INT_MAX frames acted as unset; 1e308 printed inf
    expect 2 "--height-share: expected a number > 0 and at most 10, found 1e+308" \
      "$mwarp" contacts walk.bvh --height-share 1e308
    expect 2 "--min-duration: expected a number of seconds from 0 to 86400, found 1000000000000" \
      "$mwarp" contacts walk.bvh --min-duration 1e12
    expect 2 "--max-gap: expected a number of seconds from 0 to 86400" \
      "$mwarp" contacts walk.bvh --max-gap 1e300
    "$mwarp" contacts walk.bvh --min-duration 86400 --json >c.json || fail "86400 s: exit $?"
    grep -qiE 'inf|nan|null' c.json && fail "inf/nan/null in contacts --json"
    ;;
  thread_limit)  # a thread that cannot be created was exit 1
    manifest m.jsonl out/a.bvh out/b.bvh out/c.bvh out/d.bvh
    chmod -R a+rwX . && chmod a+rx "$work"
    # LeakSanitizer (the sanitizer suite) clones a tracer at exit, which ulimit -u 1 forbids.
    ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0 \
      setpriv --reuid=nobody --regid=nogroup --clear-groups bash -c \
      'ulimit -u 1 && exec "$0" batch m.jsonl --jobs 4' "$mwarp" >out.txt 2>err.txt
    rc=$?
    ((rc == 7)) || fail "exit $rc, want 7: $(cat err.txt)"
    grep -qF "cannot start worker thread" err.txt || fail "$(cat err.txt)"
    ;;
  csv_formulas)  # cells starting with = from joint or file names
    sed 's/\bHip\b/=HYPERLINK("x")/' walk.bvh >formula.bvh
    grep -q '=HYPERLINK' formula.bvh || fail "could not rename the root"
    "$mwarp" pose formula.bvh --frames 0:0 --csv >pose.csv || fail "pose: exit $?"
    grep -qF '"'"'"'=HYPERLINK(""x"")"' pose.csv || fail "pose --csv: $(head -3 pose.csv)"
    grep -qE '(^|,)=' pose.csv && fail "a pose cell starts with ="
    "$mwarp" contacts formula.bvh --csv >contacts.csv 2>/dev/null
    grep -qE '(^|,)"?=' contacts.csv && fail "a contacts cell starts with ="
    "$mwarp" edit walk.bvh wave.json -o '=o.bvh' --report r.csv -q
    rc=$?
    ((rc == 0 || rc == 4)) || fail "edit: exit $rc"
    grep -qE '(^|,)=' r.csv && fail "a report cell starts with =: $(grep -E '(^|,)=' r.csv | head -2)"
    grep -qF ",\"'=o.bvh\"," r.csv || fail "the report's output name is not neutralised"
    ;;
  terrain_sha256)  # the terrain report had no output.sha256
    printf '{"version": 1, "slope": {"origin": [0, 0], "direction": [1, 0], "angle_deg": 5}}\n' \
      >slope.json
    mkdir -p reports
    "$mwarp" terrain walk.bvh --terrain slope.json -o o.bvh --report reports/t.json -q
    rc=$?
    ((rc == 0 || rc == 4)) || fail "terrain: exit $rc"
    python3 - reports/t.json o.bvh <<'EOF' || fail "report's output"
import hashlib, json, os, sys
r = json.load(open(sys.argv[1]))["output"]
assert r["path"] == "../o.bvh", r
assert r["sha256"] == hashlib.sha256(open(sys.argv[2], "rb").read()).hexdigest(), r
EOF
    ;;
  path_spelling)  # issue 21: $PWD/manifest.jsonl and manifest.jsonl gave different bytes
    mkdir lib && cp walk.bvh wave.json lib/
    printf '%s\n' \
      '{"clip": "walk.bvh", "constraints": "wave.json", "output": "out/a.bvh", "report": "out/a.json"}' \
      '{"clip": "./walk.bvh", "constraints": "wave.json", "output": "out/b.bvh", "report": "out/b.csv"}' \
      >lib/m.jsonl
    "$mwarp" batch lib/m.jsonl --results lib/r.jsonl -q || fail "relative: exit $?"
    cp -r lib/out rel_out
    cp lib/r.jsonl rel.jsonl
    rm -rf lib/out lib/r.jsonl
    (cd / && "$mwarp" batch "$work/lib/m.jsonl" --results "$work/lib/r.jsonl" -q) ||
      fail "absolute: exit $?"
    diff -r rel_out lib/out >/dev/null || fail "reports differ by the manifest's spelling"
    strip() { sed 's/"seconds":[0-9.e+-]*/"seconds":0/' "$1"; }
    [[ "$(strip rel.jsonl)" == "$(strip lib/r.jsonl)" ]] || fail "results differ by spelling"
    (cd lib && "$mwarp" batch m.jsonl --results r.jsonl --resume) 2>err.txt ||
      fail "resume: exit $?"
    grep -qF "(2 resumed)" err.txt || fail "resume from another spelling reran: $(cat err.txt)"
    grep -q "$work" lib/out/a.json && fail "the report names an absolute path"
    ;;
  *) fail "unknown case" ;;
esac
echo "ok: $case"
