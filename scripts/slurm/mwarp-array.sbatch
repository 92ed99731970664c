#!/usr/bin/env bash
# Slurm array job: task I of N runs
#   $MWARP_BIN batch $MWARP_MANIFEST --shard I/N --results $MWARP_RESULTS_DIR/results-I.jsonl [ARGS...]
# with I = $SLURM_ARRAY_TASK_ID and N = $SLURM_ARRAY_TASK_COUNT. Shards are 0-based: submit with
# --array=0-(N-1) (a throttle such as --array=0-15%4 is fine); any other range, a step, or no array at
# all fails at once with exit 2, since shards would be missing or out of range.
#
# Environment (exported at submission, e.g. --export=ALL,MWARP_BIN=...,MWARP_MANIFEST=...):
#   MWARP_BIN          required: path to the mwarp binary (a test passes a stand-in script here).
#   MWARP_MANIFEST     required: the batch manifest, passed to mwarp batch as its first argument.
#   MWARP_RESULTS_DIR  directory for results-I.jsonl (default: the job's working directory, i.e.
#                      sbatch's --chdir or the directory sbatch was run from).
# Arguments after the script name are appended to each task's command line unchanged.
#
# Example (N = 4):
#   eval "$(scripts/slurm/cluster.sh env)"          # SLURM_CONF of the test cluster
#   sbatch --wait --array=0-3 --chdir=out \
#     --export=ALL,MWARP_BIN=$PWD/build/apps/mwarp/mwarp,MWARP_MANIFEST=$PWD/manifest.json \
#     scripts/slurm/mwarp-array.sbatch --jobs 1
# sbatch --wait returns the highest exit code of the tasks; each task's output is in
# slurm-<array job id>_<task id>.out (in --chdir unless --output says otherwise).
#SBATCH --job-name=mwarp-batch
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail

fail() { echo "mwarp-array: $*" >&2; exit 2; }
[[ -n ${SLURM_ARRAY_TASK_ID:-} && -n ${SLURM_ARRAY_TASK_COUNT:-} ]] ||
  fail "not an array job: submit with sbatch --array=0-(N-1)"
i=$SLURM_ARRAY_TASK_ID
n=$SLURM_ARRAY_TASK_COUNT
[[ ${SLURM_ARRAY_TASK_MIN:-} == 0 && ${SLURM_ARRAY_TASK_MAX:-} == $((n - 1)) &&
   ${SLURM_ARRAY_TASK_STEP:-1} == 1 ]] ||
  fail "array must be 0-$((n - 1)) with step 1 (got min ${SLURM_ARRAY_TASK_MIN:-?}," \
       "max ${SLURM_ARRAY_TASK_MAX:-?}, step ${SLURM_ARRAY_TASK_STEP:-?}, count $n)"
[[ -n ${MWARP_BIN:-} ]] || fail "MWARP_BIN is not set (path to the mwarp binary)"
[[ -x $MWARP_BIN ]] || fail "MWARP_BIN=$MWARP_BIN is not an executable file"
[[ -n ${MWARP_MANIFEST:-} ]] || fail "MWARP_MANIFEST is not set (path to the batch manifest)"
results_dir=${MWARP_RESULTS_DIR:-$PWD}
mkdir -p "$results_dir"

echo "mwarp-array: task $i of $n on $(hostname) (job ${SLURM_ARRAY_JOB_ID:-?}_$i)" >&2
exec "$MWARP_BIN" batch "$MWARP_MANIFEST" --shard "$i/$n" --results "$results_dir/results-$i.jsonl" "$@"
