#!/usr/bin/env bash
# Self-test of scripts/slurm: starts the private single-node cluster (cluster.sh start), submits a
# 4-task array job through scripts/slurm/mwarp-array.sbatch with `sbatch --wait`, running
# tests/infra/standin-mwarp.sh as the "mwarp binary", checks that shards 0..3 of 4 each wrote their
# files with the right ids, stops the cluster and checks that none of the daemons it started (nor a
# slurmstepd of theirs) is still running.
# Bounded: package installation (timed and printed separately) waits at most for apt; after that the
# cluster start waits at most MWARP_SLURM_START_TIMEOUT (60 s), the job at most
# MWARP_SLURM_JOB_TIMEOUT (120 s); expected total well under 1 min on 2 cores.
# Usage: tests/infra/slurm_selftest.sh      (as root; installs slurm-wlm and munge if missing)
# Keeps its work directory (cluster logs, job output) only on failure, and prints where it is.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
infra_name=slurm_selftest
# shellcheck source=tests/infra/lib.sh
source "$root/tests/infra/lib.sh"
t_all=$(now_s)

t=$(now_s)
"$root/scripts/ensure-packages.sh" slurm-wlm munge
echo "$infra_name: packages ready in $(since "$t") s"

base=${TMPDIR:-/tmp}
((${#base} <= 40)) || base=/tmp  # the cluster's state directory must stay short (cluster.sh)
work=$(mktemp -d "$base/mwarp-slurm-test.XXXXXX")
export MWARP_SLURM_DIR=$work/c
cluster=$root/scripts/slurm/cluster.sh
stopped=0
finish() {
  local rc=$?
  if ((!stopped)); then "$cluster" stop || true; fi
  if ((rc == 0 && infra_failed == 0)); then
    rm -rf "$work"
  else
    echo "$infra_name: work directory kept: $work"
  fi
}
trap finish EXIT

t=$(now_s)
check "cluster starts and its node becomes idle" "$cluster" start
echo "$infra_name: cluster started in $(since "$t") s"
eval "$("$cluster" env)"
check "status reports all daemons running" "$cluster" status
cp "$MWARP_SLURM_DIR/pids" "$work/pids.started"

mkdir -p "$work/out"
echo '{"clips": []}' >"$work/manifest.json"
t=$(now_s)
if timeout "${MWARP_SLURM_JOB_TIMEOUT:-120}" sbatch --wait --quiet --array=0-3 --chdir="$work/out" \
    --export="ALL,MWARP_BIN=$root/tests/infra/standin-mwarp.sh,MWARP_MANIFEST=$work/manifest.json,MWARP_RESULTS_DIR=$work/out" \
    "$root/scripts/slurm/mwarp-array.sbatch" --extra "two words"; then
  ok "4-task array job ran to completion (sbatch --wait exit 0)"
else
  not_ok "4-task array job (sbatch --wait exit $?)"
  squeue -a || true
  tail -n 20 "$work"/out/slurm-*.out 2>/dev/null || true
fi
echo "$infra_name: array job took $(since "$t") s"
check "shards 0..3 of 4 wrote their outputs with the right ids" shards_ok "$work/out" 4 "--extra two words"
check "each task wrote its Slurm output file" \
  test "$(find "$work/out" -name 'slurm-*_*.out' | wc -l)" -eq 4

# A wrong array range must fail fast instead of running shards that do not cover 0..N-1. (Polled
# here instead of sbatch --wait, which polls at 2 s then 8 s intervals: this saves ~9 s.)
mkdir -p "$work/bad"
bad_job=$(sbatch --parsable --array=1-4 --chdir="$work/bad" \
  --export="ALL,MWARP_BIN=$root/tests/infra/standin-mwarp.sh,MWARP_MANIFEST=$work/manifest.json" \
  "$root/scripts/slurm/mwarp-array.sbatch")
deadline=$((SECONDS + 60))
while [[ -n $(squeue -h -j "$bad_job" -o %i 2>/dev/null) ]] && ((SECONDS < deadline)); do sleep 0.2; done
check "array 1-4 is refused: every task exits 2" \
  test "$(scontrol show job "$bad_job" | grep -c 'ExitCode=2:0')" -eq 4
check "array 1-4 is refused with a message and no shard output" \
  bash -c "grep -q 'array must be 0-3' '$work'/bad/slurm-*.out && ! ls '$work'/bad/shard-* 2>/dev/null"

# One shard resubmitted alone (issue 21): with N given, --array=1 runs shard 1 of 4 only.
mkdir -p "$work/one"
one_job=$(sbatch --parsable --array=1 --chdir="$work/one" \
  --export="ALL,MWARP_SHARDS=4,MWARP_BIN=$root/tests/infra/standin-mwarp.sh,MWARP_MANIFEST=$work/manifest.json" \
  "$root/scripts/slurm/mwarp-array.sbatch" --resume)
deadline=$((SECONDS + 60))
while [[ -n $(squeue -h -j "$one_job" -o %i 2>/dev/null) ]] && ((SECONDS < deadline)); do sleep 0.2; done
check "--array=1 with MWARP_SHARDS=4 runs shard 1/4 alone" \
  bash -c "grep -qx 'task=1' '$work/one/shard-1-of-4.txt' && grep -qx 'args=--resume' '$work/one/shard-1-of-4.txt' && test \$(ls '$work'/one/shard-* | wc -l) -eq 1"

t=$(now_s)
check "cluster stops" "$cluster" stop
stopped=1
echo "$infra_name: cluster stopped in $(since "$t") s"
check_cluster_gone "$work/pids.started"
status_rc=0
"$cluster" status >/dev/null || status_rc=$?
check "status says not running after stop (exit 3)" test "$status_rc" -eq 3

echo "$infra_name: $((infra_checks - infra_failed)) of $infra_checks checks ok in $(since "$t_all") s"
((infra_failed == 0))
