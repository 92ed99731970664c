#!/usr/bin/env bash
# Output paths that must not harm the system (run as root, as CI does): descriptor paths are the
# descriptor, devices and FIFOs are written in place, symbolic links are followed to a regular
# file and kept, kernel and system folders get no file. Every case also checks that no
# ".mwarp-" file is left in the folders involved and that /dev/stdout is still the system's link.
# Usage: output_paths_test.sh MWARP CLIP CONSTRAINTS WORK CASE
set -uo pipefail
mwarp=$1 clip=$2 constraints=$3 work=$4 case=$5
fail() { echo "FAIL: $case: $*" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work"
cd "$work" || exit 1
# The expected BVH bytes, from a plain run.
"$mwarp" edit "$clip" "$constraints" -o expected.bvh -q || fail "plain run failed"
no_leftovers() {
  for d in "$work" "$@" /dev /etc; do
    if ls -A "$d" | grep -q '\.mwarp-'; then fail "left in $d: $(ls -A "$d" | grep '\.mwarp-')"; fi
  done
  [[ $(readlink /dev/stdout) == /proc/self/fd/1 ]] || fail "/dev/stdout is no longer the system's link"
}
same() { cmp -s "$1" "$2" || fail "$1 differs from $2"; }
report_names() {  # report_names REPORT BVH: the report's output.sha256 is sha256sum of BVH
  local want got
  want=$(sha256sum < "$2" | cut -c1-64)
  got=$(grep -o '"sha256": "[0-9a-f]*"' "$1" | cut -d'"' -f4)
  [[ $got == "$want" ]] || fail "$1 names sha256 $got, $2 has $want"
}
case $case in
  dev_stdout_to_file)  # the reported bug: a temporary in /dev renamed over /dev/stdout
    "$mwarp" edit "$clip" "$constraints" -o /dev/stdout -q > out.bvh; rc=$?
    [[ $rc -eq 0 ]] || fail "exit $rc"
    same out.bvh expected.bvh
    ;;
  dev_stdout_appends)  # written to the descriptor as it is: >> keeps what was there
    printf 'kept\n' > out.bvh
    "$mwarp" edit "$clip" "$constraints" -o /dev/stdout -q >> out.bvh || fail "exit $?"
    { printf 'kept\n'; cat expected.bvh; } > want.bvh
    same out.bvh want.bvh
    ;;
  dev_stdout_pipe)
    "$mwarp" edit "$clip" "$constraints" -o /dev/stdout -q | cat > out.bvh
    [[ ${PIPESTATUS[0]} -eq 0 ]] || fail "exit ${PIPESTATUS[0]}"
    same out.bvh expected.bvh
    ;;
  dev_stderr)
    "$mwarp" edit "$clip" "$constraints" -o /dev/stderr -q 2> out.bvh || fail "exit $?"
    same out.bvh expected.bvh
    ;;
  proc_self_fd)
    "$mwarp" edit "$clip" "$constraints" -o /proc/self/fd/1 -q > out.bvh || fail "exit $?"
    same out.bvh expected.bvh
    "$mwarp" edit "$clip" "$constraints" -o /dev/fd/3 -q 3> out3.bvh || fail "exit $?"
    same out3.bvh expected.bvh
    ;;
  report_to_dev_stdout)  # the report on standard output names the BVH as given
    "$mwarp" edit "$clip" "$constraints" -o out.bvh --report /dev/stdout -q > report.json \
      || fail "exit $?"
    grep -q '"path": "out.bvh"' report.json || fail "report.json does not name out.bvh"
    report_names report.json out.bvh
    ;;
  symlink_other_folder)  # the link's target is replaced in its own folder; the link stays
    mkdir -p other && printf 'old\n' > other/target.bvh && chmod 640 other/target.bvh
    ln -s other/target.bvh link.bvh
    "$mwarp" edit "$clip" "$constraints" -o link.bvh --report r.json -q || fail "exit $?"
    [[ -L link.bvh && $(readlink link.bvh) == other/target.bvh ]] || fail "the link changed"
    same other/target.bvh expected.bvh
    [[ $(stat -c %a other/target.bvh) == 640 ]] || fail "mode $(stat -c %a other/target.bvh)"
    report_names r.json link.bvh
    no_leftovers other
    ;;
  fifo)
    mkfifo out.fifo
    cat out.fifo > received.bvh &
    reader=$!
    "$mwarp" edit "$clip" "$constraints" -o out.fifo -q || fail "exit $?"
    wait $reader
    [[ -p out.fifo ]] || fail "the FIFO was replaced"
    same received.bvh expected.bvh
    ;;
  dev_null)
    "$mwarp" edit "$clip" "$constraints" -o /dev/null --report /dev/stdout -q > r.json \
      || fail "exit $?"
    [[ -c /dev/null ]] || fail "/dev/null is no longer a device"
    report_names r.json expected.bvh
    ;;
  dev_full)
    "$mwarp" edit "$clip" "$constraints" -o /dev/full -q 2> err; rc=$?
    [[ $rc -eq 5 ]] || fail "exit $rc"
    grep -q '/dev/full: error: cannot write: No space left on device' err || fail "$(cat err)"
    [[ -c /dev/full ]] || fail "/dev/full is no longer a device"
    ;;
  new_file_in_dev)
    "$mwarp" edit "$clip" "$constraints" -o /dev/mwarp_test.bvh -q 2> err; rc=$?
    [[ $rc -eq 5 ]] || fail "exit $rc"
    grep -q 'refusing to create or replace the regular file /dev/mwarp_test.bvh' err \
      || fail "$(cat err)"
    [[ ! -e /dev/mwarp_test.bvh ]] || fail "/dev/mwarp_test.bvh was created"
    ;;
  symlink_into_etc)
    before=$(sha256sum < /etc/passwd)
    ln -s /etc/passwd evil.bvh
    "$mwarp" edit "$clip" "$constraints" -o evil.bvh -q 2> err; rc=$?
    [[ $rc -eq 5 ]] || fail "exit $rc"
    grep -q 'through a symbolic link' err || fail "$(cat err)"
    [[ $(sha256sum < /etc/passwd) == "$before" ]] || fail "/etc/passwd changed"
    [[ -L evil.bvh ]] || fail "the link was replaced"
    ;;
  mode_kept)
    printf 'old\n' > out.bvh && chmod 600 out.bvh
    "$mwarp" edit "$clip" "$constraints" -o out.bvh -q || fail "exit $?"
    [[ $(stat -c %a out.bvh) == 600 ]] || fail "mode $(stat -c %a out.bvh)"
    same out.bvh expected.bvh
    ;;
  name_max)  # 255-byte names, BVH and report
    name=$(printf 'n%.0s' $(seq 1 250)).bvh
    rname=$(printf 'r%.0s' $(seq 1 250)).json
    "$mwarp" edit "$clip" "$constraints" -o "$name" --report "$rname" -q || fail "exit $?"
    [[ ${#name} -eq 254 && ${#rname} -eq 255 ]] || fail "name lengths ${#name} ${#rname}"
    same "$name" expected.bvh
    report_names "$rname" "$name"
    ;;
  *) fail "unknown case" ;;
esac
no_leftovers
echo "ok: $case"
