#!/usr/bin/env bash
# Runs the N shards of a batch on this machine with GNU parallel, the same command line per shard as
# scripts/slurm/mwarp-array.sbatch gives each Slurm array task:
#   $MWARP_BIN batch $MWARP_MANIFEST --shard I/N --results $MWARP_RESULTS_DIR/results-I.jsonl [ARGS...]
# for I = 0..N-1 (shards are 0-based), at most MWARP_JOBS at a time.
# Usage: scripts/slurm/mwarp-parallel.sh N [ARGS...]
# Environment:
#   MWARP_BIN          required: path to the mwarp binary (a test passes a stand-in script here).
#   MWARP_MANIFEST     required: the batch manifest.
#   MWARP_RESULTS_DIR  directory for results-I.jsonl (default: the current directory).
#   MWARP_JOBS         shards run at once (default: the number of CPUs, nproc).
#   MWARP_SHARD_TIMEOUT  seconds after which one shard is killed and counted as failed (default 3600).
# Installs Debian's parallel if it is missing. Output lines are tagged with the shard index; the job
# log (exit code and run time per shard) is $MWARP_RESULTS_DIR/parallel-joblog.tsv. Exits 0 if every
# shard exited 0, else with parallel's count of failed shards (1-100; 101 means more).
# GNU parallel is run with --will-cite (its citation notice never prompts or prints) and with
# PARALLEL_HOME in a temporary directory, so it writes nothing under $HOME.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
fail() { echo "mwarp-parallel: $*" >&2; exit 2; }
if (($# < 1)) || [[ ! $1 =~ ^[1-9][0-9]*$ ]]; then fail "usage: $0 N [ARGS...]   (N >= 1 shards)"; fi
n=$1
shift
[[ -n ${MWARP_BIN:-} && -x $MWARP_BIN ]] || fail "MWARP_BIN='${MWARP_BIN:-}' is not an executable file"
[[ -n ${MWARP_MANIFEST:-} ]] || fail "MWARP_MANIFEST is not set (path to the batch manifest)"
results_dir=${MWARP_RESULTS_DIR:-$PWD}
mkdir -p "$results_dir"
"$here/../ensure-packages.sh" parallel

PARALLEL_HOME=$(mktemp -d "${TMPDIR:-/tmp}/mwarp-parallel-home.XXXXXX")
export PARALLEL_HOME
trap 'rm -rf "$PARALLEL_HOME"' EXIT
# -q quotes the command, so arguments with spaces reach mwarp as they are; {} is the shard index.
seq 0 $((n - 1)) | parallel --will-cite -q --jobs "${MWARP_JOBS:-$(nproc)}" --tag \
  --timeout "${MWARP_SHARD_TIMEOUT:-3600}" --joblog "$results_dir/parallel-joblog.tsv" \
  "$MWARP_BIN" batch "$MWARP_MANIFEST" --shard "{}/$n" --results "$results_dir/results-{}.jsonl" "$@"
