#!/usr/bin/env bash
# The real `mwarp batch` under GNU parallel: scripts/slurm/mwarp-parallel.sh runs 4 shards of the
# shared human clips x 3 constraint sets (75 jobs, tests/batch/make_library.py), 2 at a time;
# `mwarp batch --merge` merges their results; every output byte for byte, and the merged results,
# equal a single-process `mwarp batch` of the same manifest.
# The binary: $MWARP_BIN, else ${MWARP_BUILD_DIR:-build}/apps/mwarp/mwarp (built beforehand).
# Usage: tests/infra/parallel_batch_selftest.sh      (installs Debian's parallel if missing)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
infra_name=parallel_batch_selftest
# shellcheck source=tests/infra/lib.sh
source "$root/tests/infra/lib.sh"
t_all=$(now_s)
mwarp=$(mwarp_binary)
[[ -x $mwarp ]] || { echo "$infra_name: no mwarp binary at $mwarp (build it, or set MWARP_BIN)" >&2; exit 2; }
"$root/scripts/ensure-packages.sh" parallel
work=$(mktemp -d "${TMPDIR:-/tmp}/mwarp-parallel-batch.XXXXXX")
trap 'if ((infra_failed == 0)); then rm -rf "$work"; else echo "$infra_name: work directory kept: $work"; fi' EXIT

check "the single-process batch of 75 jobs runs (exit 0 or 4)" batch_reference "$mwarp" "$work"
single_rc=$(cat "$work/single/rc")

mkdir -p "$work/par" && cp "$work/lib/manifest.jsonl" "$work/par/"
t=$(now_s)
rc=0
MWARP_BIN=$mwarp MWARP_MANIFEST=$work/par/manifest.jsonl MWARP_RESULTS_DIR=$work/par/res MWARP_JOBS=2 \
  timeout 120 "$root/scripts/slurm/mwarp-parallel.sh" 4 --jobs 1 </dev/null >"$work/par/log" 2>&1 || rc=$?
echo "$infra_name: 4 shards took $(since "$t") s"
# mwarp-parallel.sh exits with the number of shards that exited non-zero: 4 (unmet) counts.
bad=$(awk -F'\t' 'NR > 1 && $7 != 0 && $7 != 4' "$work/par/res/parallel-joblog.tsv" | wc -l)
check "every shard exited 0 or 4 (parallel exit $rc)" test "$bad" -eq 0
check "the job log has one line per shard" \
  test "$(awk 'NR > 1' "$work/par/res/parallel-joblog.tsv" | wc -l)" -eq 4
merge_rc=0
"$mwarp" batch --merge "$work"/par/res/results-*.jsonl --results "$work/par/merged.jsonl" \
  2>"$work/par/merge.err" || merge_rc=$?
check "the merge exits as the single-process batch ($merge_rc = $single_rc)" test "$merge_rc" -eq "$single_rc"
check "the merge summary counts 75 jobs, none missing or failed" \
  grep -qE '^batch: merged 4 files: 75 jobs: [0-9]+ ok, [0-9]+ unmet, 0 failed$' "$work/par/merge.err"
check "every output equals the single-process batch's, byte for byte; the merged results too" \
  batch_same_as_reference "$work" "$work/par" "$work/par/merged.jsonl"
echo "$infra_name: $((infra_checks - infra_failed)) of $infra_checks checks ok in $(since "$t_all") s"
((infra_failed == 0))
