#!/usr/bin/env bash
# A run of `mwarp edit` stopped by a signal leaves the previous output untouched and no temporary
# file behind. Usage: signal_test.sh MWARP CLIP CONSTRAINTS WORK SIGNAL WHERE
#   SIGNAL: TERM, INT, HUP, QUIT, PIPE or ABRT (the signals io's handler covers; no core files)
#   WHERE=commit: the report goes to a FIFO nobody reads, so the run stops inside
#     io::AtomicOutputs::Commit with the edited BVH's temporary file complete beside its target
#     (direct outputs are written after the temporaries); the test waits for that file, signals.
#   WHERE=read: the clip comes from a FIFO that stays open, so the run is stopped while reading.
# Expected: the process dies of the signal (exit status 128 + signal number), the target still
# holds "previous output", and the folder holds nothing else.
set -uo pipefail
mwarp=$1 clip=$2 constraints=$3 work=$4 sig=$5 where=$6
set -m  # background jobs in their own process group: SIGINT is not ignored for them
ulimit -c 0  # SIGQUIT and SIGABRT would dump core
fail() { echo "FAIL: $*" >&2; ls -la "$work/out" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work/out"
printf 'previous output\n' > "$work/out/edited.bvh"
if [[ $where == commit ]]; then
  mkfifo "$work/report.fifo"
  "$mwarp" edit "$clip" "$constraints" -o "$work/out/edited.bvh" --report "$work/report.fifo" \
    2> "$work/stderr" &
  pid=$!
  found=""
  for _ in $(seq 1 400); do
    found=$(ls -A "$work/out" | grep 'mwarp-' || true)
    [[ -n $found && -s "$work/out/$found" ]] && break  # created and written
    sleep 0.025
  done
  [[ -n $found ]] || { kill -KILL "$pid"; fail "the run never created its temporary file"; }
  [[ -s "$work/out/$found" ]] || { kill -KILL "$pid"; fail "the temporary file $found is empty"; }
else
  # Standard input is a FIFO that this script holds open after writing the clip: mwarp has read
  # every byte and waits for the end of the file when the signal comes.
  mkfifo "$work/clip.fifo"
  "$mwarp" edit - "$constraints" -o "$work/out/edited.bvh" <"$work/clip.fifo" 2>"$work/stderr" &
  pid=$!
  exec 3>"$work/clip.fifo"
  cat "$clip" >&3
  sleep 0.2
fi
kill "-$sig" "$pid"
wait "$pid"
rc=$?
want=$((128 + $(kill -l "$sig")))
[[ $where == read ]] && exec 3>&-
[[ $rc -eq $want ]] || fail "exit status $rc, expected $want (killed by SIG$sig)"
left=$(ls -A "$work/out")
[[ $left == "edited.bvh" ]] || fail "the folder holds: $left"
[[ $(cat "$work/out/edited.bvh") == "previous output" ]] || fail "the previous output changed"
echo "ok: SIG$sig during $where: exit $rc, previous output kept, no temporary file"
