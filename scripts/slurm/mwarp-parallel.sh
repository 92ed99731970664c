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
# GNU parallel replaces {} in every argument it is given, so the manifest's path and ARGS never
# reach its command line (a manifest named "lib/{}.jsonl" or an argument "{}" stayed as given only
# this way): they go NUL-separated into a file, and each shard's command reads them back; parallel
# sees only the shard index ({} below). -q quotes the command, so the script reaches bash whole.
args_file=$PARALLEL_HOME/args
printf '%s\0' "$MWARP_BIN" "$MWARP_MANIFEST" "$results_dir" "$n" "$@" >"$args_file"
export MWARP_PARALLEL_ARGS=$args_file
# shellcheck disable=SC2016  # expanded by the shard's bash, not here
shard_cmd='mapfile -d "" -t a <"$MWARP_PARALLEL_ARGS"; exec "${a[0]}" batch "${a[1]}" --shard "$1/${a[3]}" --results "${a[2]}/results-$1.jsonl" "${a[@]:4}"'
seq 0 $((n - 1)) | parallel --will-cite -q --jobs "${MWARP_JOBS:-$(nproc)}" --tag \
  --timeout "${MWARP_SHARD_TIMEOUT:-3600}" --joblog "$results_dir/parallel-joblog.tsv" \
  bash -c "$shard_cmd" mwarp-shard {}
