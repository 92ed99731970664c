#!/usr/bin/env bash
# Resource exhaustion ends in exit 7 (or 5 for output that cannot be written) with one clear error
# and leaves the previous output untouched and no temporary file.
# Usage: resource_test.sh MWARP CLIP CONSTRAINTS WORK CASE
#   file_size_limit: `ulimit -f` below the edited clip's size; SIGXFSZ is ignored, write() fails
#     with EFBIG: exit 7 "File too large (the file size limit, ulimit -f, is N bytes)".
#   out_of_memory: `ulimit -v` of 1 GiB and a 4 GiB (sparse) clip: the read cannot allocate:
#     exit 7 "out of memory reading 4294967296 bytes". (Not run in sanitizer builds: their
#     operator new aborts instead of throwing std::bad_alloc, even with allocator_may_return_null.)
#   unsized_input: the clip is standard input from /dev/zero: read up to the 1 GiB bound, then
#     exit 7 (a path naming /dev/zero is refused at once, exit 5: batch.hostile.fifo_inputs).
#   help_to_full_disk: `mwarp --help >/dev/full`: exit 5, "cannot write to standard output".
set -uo pipefail
mwarp=$1 clip=$2 constraints=$3 work=$4 case=$5
fail() { echo "FAIL: $case: $*" >&2; ls -la "$work/out" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work/out"
printf 'previous output\n' > "$work/out/edited.bvh"
out=$work/out/edited.bvh report=$work/out/report.json
case $case in
  file_size_limit)
    # bash counts 1024-byte blocks: 4096 bytes, far below the ~98 kB clip.
    (ulimit -f 4; exec "$mwarp" edit "$clip" "$constraints" -o "$out" --report "$report") \
      2> "$work/stderr"
    rc=$? want=7 expect="edited.bvh: error: cannot write: File too large (the file size limit, ulimit -f, is 4096 bytes)"
    ;;
  out_of_memory)
    truncate -s 4G "$work/huge.bvh"
    (ulimit -v 1048576; exec "$mwarp" edit "$work/huge.bvh" "$constraints" -o "$out") \
      2> "$work/stderr"
    rc=$? want=7 expect="huge.bvh: error: out of memory reading 4294967296 bytes"
    ;;
  unsized_input)
    "$mwarp" edit - "$constraints" -o "$out" --report "$report" </dev/zero 2> "$work/stderr"
    rc=$? want=7
    expect="error: input without a size (a pipe, device or /proc file) is longer than the maximum of 1073741824 bytes"
    ;;
  help_to_full_disk)
    "$mwarp" --help > /dev/full 2> "$work/stderr"
    rc=$? want=5 expect="error: cannot write to standard output: No space left on device"
    ;;
  *) fail "unknown case" ;;
esac
err=$(cat "$work/stderr")
[[ $rc -eq $want ]] || fail "exit status $rc, expected $want; stderr: $err"
[[ $err == *"$expect"* ]] || fail "stderr does not contain '$expect': $err"
[[ $(grep -c 'error:' "$work/stderr") -eq 1 ]] || fail "expected one error line: $err"
if grep -qE 'internal error|Sanitizer|assertion failed' "$work/stderr"; then fail "a bug: $err"; fi
left=$(ls -A "$work/out")
[[ $left == "edited.bvh" ]] || fail "the output folder holds: $left"
[[ $(cat "$out") == "previous output" ]] || fail "the previous output changed"
echo "ok: $case: exit $rc, '$expect', previous output kept, no temporary file"
