#!/usr/bin/env bash
# Self-test of scripts/browser/check_page.py (headless Chromium page checker):
#  - its PNG decoder against PNGs of every filter type (tests/infra/png_decode_test.py);
#  - tests/infra/pages/good.html (inline SVG, two .stick-figure groups, a console.log): must pass,
#    with the right counts, no console error, exception or request, and a non-blank screenshot;
#  - tests/infra/pages/bad.html (console.error, uncaught exception, <img> from http://example.com,
#    blank body): must fail with each of those four problems reported, and the request blocked;
#  - a missing file: exit 2 (the checker could not run), not 1;
#  - afterwards no Chromium process or profile directory of these runs is left.
# Prints the checker's wall time per page. Bounded: each run is killed after 60 s.
# Usage: tests/infra/browser_selftest.sh   (installs Debian's chromium and python3 if missing)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
infra_name=browser_selftest
# shellcheck source=tests/infra/lib.sh
source "$root/tests/infra/lib.sh"
t_all=$(now_s)

t=$(now_s)
"$root/scripts/ensure-packages.sh" chromium python3 fonts-dejavu-core
echo "$infra_name: packages ready in $(since "$t") s"
py=/usr/bin/python3
checker=$root/scripts/browser/check_page.py
pages=$root/tests/infra/pages
work=$(mktemp -d "${TMPDIR:-/tmp}/mwarp-browser-test.XXXXXX")
trap 'if ((infra_failed == 0)); then rm -rf "$work"; else echo "$infra_name: work directory kept: $work"; fi' EXIT
# The checker makes its Chromium profile under TMPDIR: here, inside $work, to check it is removed.
# Every process of these runs (the checker, Chromium and all its helpers) inherits the marker
# variable, which is how the end of this test finds any that were left.
export TMPDIR=$work MWARP_BROWSER_SELFTEST=$work

# jcheck DESCRIPTION REPORT.json PYTHON-EXPRESSION   (r is the report)
jcheck() {
  local what=$1 file=$2 expr=$3
  if "$py" -c 'import json, sys; r = json.load(open(sys.argv[1])); sys.exit(0 if eval(sys.argv[2]) else 1)' \
      "$file" "$expr" 2>/dev/null; then
    ok "$what"
  else
    not_ok "$what   [$expr]"
  fi
}

check "PNG decoder reproduces every filter type exactly" "$py" "$root/tests/infra/png_decode_test.py"

run_checker() {  # run_checker NAME PAGE [ARGS...]: writes $work/NAME.json, returns the exit status
  local name=$1 page=$2 rc=0 t0
  shift 2
  t0=$(now_s)
  timeout 60 "$py" "$checker" "$page" --json "$work/$name.json" --screenshot "$work/$name.png" "$@" \
    2>"$work/$name.stderr" || rc=$?
  echo "$infra_name: checker wall time for $name page: $(since "$t0") s"
  return "$rc"
}

rc=0
run_checker good "$pages/good.html" --width 1024 --height 640 \
  --expect 'svg=1' --expect 'svg .stick-figure=2' --expect 'svg .stick-figure line>=10' --count circle || rc=$?
check "good page passes (exit $rc)" test "$rc" -eq 0
g=$work/good.json
jcheck "good: ok, no failures" "$g" 'r["ok"] is True and r["failures"] == []'
jcheck "good: counts svg=1, .stick-figure=2, lines=10, circles=2" "$g" \
  'r["counts"]["svg"] == 1 and r["counts"]["svg .stick-figure"] == 2 and r["counts"]["svg .stick-figure line"] == 10 and r["counts"]["circle"] == 2'
jcheck "good: its console.log is reported, and nothing of level error" "$g" \
  '[c["text"] for c in r["console"]] == ["figures: 2"] and r["console"][0]["type"] == "log"'
jcheck "good: no exception, no network request" "$g" 'r["exceptions"] == [] and r["network"] == []'
jcheck "good: screenshot 1024x640, not blank" "$g" \
  'r["screenshot"]["width"] == 1024 and r["screenshot"]["height"] == 640 and not r["screenshot"]["blank"] and r["screenshot"]["ink"] > 0.05'
jcheck "good: load and render times reported" "$g" \
  'all(isinstance(r["timing"][k], (int, float)) and r["timing"][k] >= 0 for k in ("navigate_to_load", "rendered", "load_event", "first_contentful_paint", "wall"))'
check "good: screenshot is a PNG file" bash -c "head -c 8 '$work/good.png' | od -An -c | grep -q 'P   N   G'"

rc=0
run_checker bad "$pages/bad.html" --count svg || rc=$?
check "bad page fails (exit $rc = 1)" test "$rc" -eq 1
b=$work/bad.json
jcheck "bad: console.error reported" "$b" \
  'any(c["type"] == "error" and "something went wrong" in c["text"] for c in r["console"])'
jcheck "bad: uncaught exception reported with its line" "$b" \
  'len(r["exceptions"]) == 1 and "bad page: uncaught" in r["exceptions"][0]["text"] and r["exceptions"][0]["line"] > 0'
jcheck "bad: the image request to example.com reported, and blocked" "$b" \
  'r["network"] == [{"url": "http://example.com/x.png", "type": "Image", "blocked": True}]'
jcheck "bad: the request failed as blocked by the checker (before any DNS lookup or connection)" "$b" \
  'any(e["url"] == "http://example.com/x.png" and "ERR_BLOCKED_BY_CLIENT" in e["text"] for e in r["log"])'
jcheck "bad: screenshot blank" "$b" 'r["screenshot"]["blank"] is True and r["screenshot"]["ink"] < 0.005'
jcheck "bad: four failures, one of each kind" "$b" \
  'len(r["failures"]) == 4 and [f.split(":")[0].split(" (")[0] for f in r["failures"]] == ["console.error", "uncaught exception", "network request", "screenshot is blank"]'
jcheck "bad: no svg counted" "$b" 'r["counts"]["svg"] == 0'

rc=0
run_checker missing "$pages/no-such-page.html" || rc=$?
check "missing page: exit 2 (checker error, not a page failure)" test "$rc" -eq 2
jcheck "missing page: error names the file" "$work/missing.json" '"no such file" in r["error"]'

unset MWARP_BROWSER_SELFTEST  # so that the commands of this scan do not carry the marker
left=$(grep -lzxF "MWARP_BROWSER_SELFTEST=$work" /proc/[0-9]*/environ 2>/dev/null |
       while read -r e; do p=${e#/proc/}; p=${p%/environ}
         [[ $(awk '{print $3}' "/proc/$p/stat" 2>/dev/null) == Z ]] ||
           echo "$p $(tr '\0' ' ' <"/proc/$p/cmdline" 2>/dev/null | cut -c1-80)"; done || true)
check "no Chromium process of these runs left${left:+: $left}" test -z "$left"
check "no Chromium profile directory left" bash -c "! ls -d '$work'/mwarp-chromium-* 2>/dev/null"
for n in good bad; do
  echo "$infra_name: $n page timing (ms): $("$py" -c 'import json,sys; t=json.load(open(sys.argv[1]))["timing"]; print(", ".join(f"{k} {v}" for k, v in t.items()))' "$work/$n.json")"
done

echo "$infra_name: $((infra_checks - infra_failed)) of $infra_checks checks ok in $(since "$t_all") s"
((infra_failed == 0))
