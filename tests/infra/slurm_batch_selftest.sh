#!/usr/bin/env bash
# The real `mwarp batch` on the private Slurm cluster: starts it (scripts/slurm/cluster.sh),
# submits a 4-task array job through scripts/slurm/mwarp-array.sbatch with `sbatch --wait` over
# the shared human clips x 3 constraint sets (75 jobs, tests/batch/make_library.py), merges the
# four results files with `mwarp batch --merge`, and compares every output byte for byte, and the
# merged results, with a single-process `mwarp batch` of the same manifest; then stops the
# cluster and checks that none of its daemons is left.
# The binary: $MWARP_BIN, else ${MWARP_BUILD_DIR:-build}/apps/mwarp/mwarp (built beforehand).
# Bounded like slurm_selftest.sh (cluster start 60 s, the job MWARP_SLURM_JOB_TIMEOUT = 120 s);
# about 20 s on 2 cores.
# Usage: tests/infra/slurm_batch_selftest.sh      (as root; installs slurm-wlm and munge if missing)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
infra_name=slurm_batch_selftest
# shellcheck source=tests/infra/lib.sh
source "$root/tests/infra/lib.sh"
t_all=$(now_s)
mwarp=$(mwarp_binary)
[[ -x $mwarp ]] || { echo "$infra_name: no mwarp binary at $mwarp (build it, or set MWARP_BIN)" >&2; exit 2; }

"$root/scripts/ensure-packages.sh" slurm-wlm munge
base=${TMPDIR:-/tmp}
((${#base} <= 40)) || base=/tmp  # the cluster's state directory must stay short (cluster.sh)
work=$(mktemp -d "$base/mwarp-slurm-batch.XXXXXX")
export MWARP_SLURM_DIR=$work/c
cluster=$root/scripts/slurm/cluster.sh
stopped=0
finish() {
  local rc=$?
  if ((!stopped)); then "$cluster" stop || true; fi
  if ((rc == 0 && infra_failed == 0)); then rm -rf "$work"; else echo "$infra_name: work directory kept: $work"; fi
}
trap finish EXIT

t=$(now_s)
check "the single-process batch of 75 jobs runs (exit 0 or 4)" batch_reference "$mwarp" "$work"
echo "$infra_name: single-process batch in $(since "$t") s"
single_rc=$(cat "$work/single/rc")

check "cluster starts and its node becomes idle" "$cluster" start
eval "$("$cluster" env)"
cp "$MWARP_SLURM_DIR/pids" "$work/pids.started"

mkdir -p "$work/slurm/logs" && cp "$work/lib/manifest.jsonl" "$work/slurm/"
t=$(now_s)
rc=0
timeout "${MWARP_SLURM_JOB_TIMEOUT:-120}" sbatch --wait --quiet --array=0-3 --chdir="$work/slurm/logs" \
  --export="ALL,MWARP_BIN=$mwarp,MWARP_MANIFEST=$work/slurm/manifest.jsonl,MWARP_RESULTS_DIR=$work/slurm/res" \
  "$root/scripts/slurm/mwarp-array.sbatch" --jobs 1 || rc=$?
echo "$infra_name: array job took $(since "$t") s"
# sbatch --wait exits with the highest task exit: 4 when a shard has unmet constraints.
check "4-task array job ran to completion (sbatch --wait exit $rc: 0, or 4 for unmet constraints)" \
  test "$rc" -eq 0 -o "$rc" -eq 4
check "each task wrote its results file" \
  test "$(find "$work/slurm/res" -name 'results-[0-3].jsonl' | wc -l)" -eq 4
for i in 0 1 2 3; do
  check "task $i ran shard $i/4 (its summary line)" \
    grep -qE "^batch \(shard $i/4: [0-9]+ of 75 jobs\): " "$work"/slurm/logs/slurm-*_"$i".out
done
merge_rc=0
"$mwarp" batch --merge "$work"/slurm/res/results-*.jsonl --results "$work/slurm/merged.jsonl" \
  2>"$work/slurm/merge.err" || merge_rc=$?
check "the merge exits as the single-process batch ($merge_rc = $single_rc)" test "$merge_rc" -eq "$single_rc"
check "the merge summary counts 75 jobs, none missing or failed" \
  grep -qE '^batch: merged 4 files: 75 jobs: [0-9]+ ok, [0-9]+ unmet, 0 failed$' "$work/slurm/merge.err"
check "every output equals the single-process batch's, byte for byte; the merged results too" \
  batch_same_as_reference "$work" "$work/slurm" "$work/slurm/merged.jsonl"

check "cluster stops" "$cluster" stop
stopped=1
check_cluster_gone "$work/pids.started"
echo "$infra_name: $((infra_checks - infra_failed)) of $infra_checks checks ok in $(since "$t_all") s"
((infra_failed == 0))
