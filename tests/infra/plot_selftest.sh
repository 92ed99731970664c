#!/usr/bin/env bash
# The pages of `mwarp plot` / `mwarp edit --plot` in headless Chromium (scripts/browser/check_page.py):
#  - every example of examples/constraints/ on data/walk.bvh (edit --plot), and an edit of a shared
#    human clip of 2,752 frames with 50 constraints (cmu_01_01_jumps, the largest example);
#  - each page: no console error, exception or network request, a screenshot that is not blank,
#    and the layout that the edit's own files predict (tests/infra/plot_expect.py: one svg.channel
#    per changed channel, 2 svg.pose and 4 stick figures per key frame, 2 trajectories per
#    effector, one table row per constraint);
#  - the overview of a batch's results (mwarp plot --batch) and the job pages it links to;
#  - the largest pages' render and interactive times, best of three loads, printed (measured, not
#    checked: the machine is shared and a load may wait for other work).
# Prints each page's size and times. Needs the mwarp binary: $MWARP_BIN, else
# ${MWARP_BUILD_DIR:-build}/apps/mwarp/mwarp (scripts/test.sh builds it before the infra tests).
# Usage: tests/infra/plot_selftest.sh   (installs Debian's chromium and python3 if missing)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
infra_name=plot_selftest
# shellcheck source=tests/infra/lib.sh
source "$root/tests/infra/lib.sh"
t_all=$(now_s)
"$root/scripts/ensure-packages.sh" chromium python3 fonts-dejavu-core
py=/usr/bin/python3
mwarp=${MWARP_BIN:-$root/${MWARP_BUILD_DIR:-build}/apps/mwarp/mwarp}
[[ -x $mwarp ]] || { echo "$infra_name: no mwarp binary at $mwarp (build it first)" >&2; exit 1; }
work=$(mktemp -d "${TMPDIR:-/tmp}/mwarp-plot-test.XXXXXX")
trap 'if ((infra_failed == 0)); then rm -rf "$work"; else echo "$infra_name: work directory kept: $work"; fi' EXIT
shared=${MWARP_SHARED_DIR:-$root/../shared}/mocap

# poses NAME CLIP EDITED F...: `mwarp pose --json` of both clips at frames F (the player's truth);
# sets the array $poses to the checker's options.
poses() {
  local name=$1 clip=$2 edited=$3 f
  shift 3
  poses=()
  for f in "$@"; do
    "$mwarp" pose "$clip" --frame "$f" --json >"$work/$name.o$f.json"
    "$mwarp" pose "$edited" --frame "$f" --json >"$work/$name.e$f.json"
    poses+=(--pose-original "$work/$name.o$f.json" --pose-edited "$work/$name.e$f.json")
  done
}

# page NAME CLIP CONSTRAINTS [edit exit status]: edit --plot, then check the page (with its
# player at frame 0, the first key's frame and the last frame, and play once); sets $report.
page() {
  local name=$1 clip=$2 constraints=$3 want=${4:-0} rc=0
  "$mwarp" edit "$clip" "$constraints" -o "$work/$name.bvh" --report "$work/$name.report.json" \
    --plot "$work/$name.html" -q || rc=$?
  check "$name: edit --plot exits $want (got $rc)" test "$rc" -eq "$want"
  mapfile -t expects < <("$py" "$root/tests/infra/plot_expect.py" "$clip" "$work/$name.bvh" \
    "$work/$name.report.json")
  local frames key
  frames=$("$py" -c \
    'import re,sys; print(re.search(r"Frames:\s*(\d+)", open(sys.argv[1]).read()).group(1))' "$clip")
  key=$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["constraints"][0]["frame"])' \
    "$work/$name.report.json")
  poses "$name" "$clip" "$work/$name.bvh" 0 "$key" $((frames - 1))
  rc=0
  timeout 60 "$py" "$root/scripts/browser/check_page.py" "$work/$name.html" --json "$work/$name.json" \
    --screenshot "$work/$name.png" --width 1280 --height 900 "${expects[@]}" --labels \
    "${poses[@]}" --play-check 2>"$work/$name.stderr" || rc=$?
  check "$name: page passes (no console error, not blank, no overlapping labels, player = FK within 1 px at frames 0, $key, $((frames - 1)), plays at the clip's rate, ${expects[*]//--expect=/})" test "$rc" -eq 0
  if ((rc != 0)); then "$py" -c 'import json,sys; print(json.load(open(sys.argv[1])).get("failures"))' "$work/$name.json" || true; fi
  report=$work/$name.json
  echo "$infra_name: $name: $(stat -c %s "$work/$name.html") bytes, $("$py" -c 'import json,sys; r=json.load(open(sys.argv[1])); t=r["timing"]; p=r.get("player",{}); print("rendered %s ms, load event %s ms, interactive %s ms, player within %s px, plays %s" % (t.get("rendered"), t.get("load_event"), t.get("interactive"), p.get("max_px"), p.get("play")))' "$report")"
}

for example in "$root"/examples/constraints/*.json; do
  page "walk_$(basename "$example" .json)" "$root/data/walk.bvh" "$example"
done

# With scripts disabled the page is its static figures (the player stays hidden).
mapfile -t expects < <("$py" "$root/tests/infra/plot_expect.py" "$root/data/walk.bvh" \
  "$work/walk_reach_and_wave.bvh" "$work/walk_reach_and_wave.report.json")
rc=0
timeout 60 "$py" "$root/scripts/browser/check_page.py" "$work/walk_reach_and_wave.html" --no-script \
  --json "$work/noscript.json" "${expects[@]}" >/dev/null 2>&1 || rc=$?
check "walk_reach_and_wave with scripts disabled: the static figures, the player hidden" test "$rc" -eq 0

page jumps_50 "$shared/cmu_01_01_jumps.bvh" "$root/tests/plot/data/cmu_01_01_jumps_50.json" 4
best=$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["timing"]["rendered"])' "$report")
for i in 2 3; do
  timeout 60 "$py" "$root/scripts/browser/check_page.py" "$work/jumps_50.html" --json "$work/again.json" \
    --width 1280 --height 900 >/dev/null 2>&1 || true
  t=$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["timing"]["rendered"])' "$work/again.json")
  best=$("$py" -c "print(min($best, $t))")
  echo "$infra_name: jumps_50: load $i: rendered $t ms"
done
# A measurement, not a check: timed assertions fail on a loaded machine (README "Pictures of an
# edit" gives the figures; the budget is 1 s).
echo "$infra_name: jumps_50 (2,752 frames, 50 constraints): rendered in $best ms, best of 3"

# The longest shared clip (4,511 frames, 120 fps) with 11 keys 0.5 s wide far apart: at most 3 MB,
# the time to interactive (the player ready) measured, best of 3; the player against FK at three
# key frames; no overlapping labels.
page climb_11 "$shared/cmu_01_03_climb_swing.bvh" "$root/tests/plot/data/cmu_01_03_climb_11.json" \
  4
size=$(stat -c %s "$work/climb_11.html")
check "climb_11 (4,511 frames, 11 keys): page of at most 3 MB ($size bytes)" test "$size" -le 3000000
best=$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["timing"]["interactive"])' "$report")
for i in 2 3; do
  timeout 60 "$py" "$root/scripts/browser/check_page.py" "$work/climb_11.html" --json "$work/again.json" \
    --width 1280 --height 900 >/dev/null 2>&1 || true
  t=$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["timing"]["interactive"])' "$work/again.json")
  best=$("$py" -c "print(min($best, $t))")
  echo "$infra_name: climb_11: load $i: interactive $t ms"
done
echo "$infra_name: climb_11: interactive in $best ms, best of 3 (measured, not checked)"

# The overview of a batch's results (tests/plot/data/batch_results.jsonl: two golden edits and a
# failed job): three rows, two thumbnails, two links, and the pages it links to pass too.
rc=0
# Its lines name their files from the source folder: --read-from allows it (tests/plot).
(cd "$root" && "$mwarp" plot --batch tests/plot/data/batch_results.jsonl -o "$work/site/index.html" \
  --read-from "$root" 2>/dev/null) || rc=$?
check "batch overview: written (exit $rc)" test "$rc" -eq 0
rc=0
timeout 60 "$py" "$root/scripts/browser/check_page.py" "$work/site/index.html" --json "$work/index.json" \
  --expect 'tr.job=3' --expect 'svg.thumbnail=2' --expect 'a[href]=2' >/dev/null 2>&1 || rc=$?
check "batch overview: page passes (3 jobs, 2 thumbnails, 2 links)" test "$rc" -eq 0
for p in "$work"/site/index_jobs/*.html; do
  rc=0
  timeout 60 "$py" "$root/scripts/browser/check_page.py" "$p" --json "$work/job.json" \
    --expect 'svg.pose>=2' >/dev/null 2>&1 || rc=$?
  check "batch overview: linked page ${p##*/} passes" test "$rc" -eq 0
done

echo "$infra_name: $((infra_checks - infra_failed)) of $infra_checks checks ok in $(since "$t_all") s"
((infra_failed == 0))
