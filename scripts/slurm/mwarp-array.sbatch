#!/usr/bin/env bash
# Slurm array job: task I of N runs
#   $MWARP_BIN batch $MWARP_MANIFEST --shard I/N --results $MWARP_RESULTS_DIR/results-I.jsonl [ARGS...]
# with I = $SLURM_ARRAY_TASK_ID. Shards are 0-based.
# N, the number of shards: MWARP_SHARDS when set (or `--shards N` as the script's first
# arguments), else the array's size. With N given, any array of task ids in 0..N-1 works, so one
# failed shard is resubmitted alone (`--array=1`, or `--array=1,3`), or the whole batch as
# `--array=0-(N-1)`; an id outside 0..N-1 fails at once with exit 2. Without it, the array must be
# the whole batch, 0-(N-1) with step 1 (a throttle such as --array=0-15%4 is fine), since N is
# then read from the array itself; any other range, a step, or no array at all fails with exit 2.
#
# Environment (exported at submission, e.g. --export=ALL,MWARP_BIN=...,MWARP_MANIFEST=...):
#   MWARP_BIN          required: path to the mwarp binary (a test passes a stand-in script here).
#   MWARP_MANIFEST     required: the batch manifest, passed to mwarp batch as its first argument.
#   MWARP_RESULTS_DIR  directory for results-I.jsonl (default: the job's working directory, i.e.
#                      sbatch's --chdir or the directory sbatch was run from).
#   MWARP_SHARDS       N (see above); needed to resubmit single shards.
# Arguments after the script name (after `--shards N` if given) are appended to each task's
# command line unchanged.
#
# Example (N = 4), then shard 1 again alone:
#   eval "$(scripts/slurm/cluster.sh env)"          # SLURM_CONF of the test cluster
#   sbatch --wait --array=0-3 --chdir=out \
#     --export=ALL,MWARP_SHARDS=4,MWARP_BIN=$PWD/build/apps/mwarp/mwarp,MWARP_MANIFEST=$PWD/manifest.json \
#     scripts/slurm/mwarp-array.sbatch --jobs 1
#   sbatch --wait --array=1 --chdir=out --export=ALL,MWARP_SHARDS=4,... \
#     scripts/slurm/mwarp-array.sbatch --jobs 1 --resume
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
n=${MWARP_SHARDS:-}
if [[ ${1:-} == --shards ]]; then
  n=${2:-}
  shift 2 || fail "--shards needs N"
fi
if [[ -n $n ]]; then
  [[ $n =~ ^[1-9][0-9]*$ ]] || fail "the number of shards must be an integer >= 1, got '$n'"
  ((i < n)) || fail "task $i is not a shard of $n (shards are 0-$((n - 1)))"
else
  n=$SLURM_ARRAY_TASK_COUNT
  [[ ${SLURM_ARRAY_TASK_MIN:-} == 0 && ${SLURM_ARRAY_TASK_MAX:-} == $((n - 1)) &&
     ${SLURM_ARRAY_TASK_STEP:-1} == 1 ]] ||
    fail "array must be 0-$((n - 1)) with step 1 (got min ${SLURM_ARRAY_TASK_MIN:-?}," \
         "max ${SLURM_ARRAY_TASK_MAX:-?}, step ${SLURM_ARRAY_TASK_STEP:-?}, count $n);" \
         "to run some shards of N alone, give N: --export=ALL,MWARP_SHARDS=N,..."
fi
[[ -n ${MWARP_BIN:-} ]] || fail "MWARP_BIN is not set (path to the mwarp binary)"
[[ -x $MWARP_BIN ]] || fail "MWARP_BIN=$MWARP_BIN is not an executable file"
[[ -n ${MWARP_MANIFEST:-} ]] || fail "MWARP_MANIFEST is not set (path to the batch manifest)"
results_dir=${MWARP_RESULTS_DIR:-$PWD}
mkdir -p "$results_dir"

echo "mwarp-array: task $i of $n on $(hostname) (job ${SLURM_ARRAY_JOB_ID:-?}_$i)" >&2
exec "$MWARP_BIN" batch "$MWARP_MANIFEST" --shard "$i/$n" --results "$results_dir/results-$i.jsonl" "$@"
