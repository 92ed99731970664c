#!/usr/bin/env bash
# Stand-in for `mwarp batch` until it exists, used by the infra self-tests in place of the binary.
# Accepts exactly: batch MANIFEST --shard I/N --results FILE [ARGS...]   (0 <= I < N)
# Writes FILE (one JSON line) and shard-I-of-N.txt beside it with the task id, count, host,
# manifest and extra arguments; exits 2 on any other command line.
set -euo pipefail
usage() { echo "standin-mwarp: $*; usage: batch MANIFEST --shard I/N --results FILE [ARGS...]" >&2; exit 2; }
(($# >= 6)) || usage "too few arguments ($#)"
[[ $1 == batch ]] || usage "first argument is '$1', not 'batch'"
manifest=$2
[[ -r $manifest ]] || usage "manifest '$manifest' is not readable"
[[ $3 == --shard && $4 =~ ^([0-9]+)/([0-9]+)$ ]] || usage "expected --shard I/N, got '$3 $4'"
i=${BASH_REMATCH[1]}
n=${BASH_REMATCH[2]}
((i < n)) || usage "shard $i/$n: I must be below N"
[[ $5 == --results ]] || usage "expected --results FILE, got '$5'"
results=$6
shift 6
out_dir=$(dirname "$results")
host=$(hostname)
printf '{"shard":%d,"shards":%d,"host":"%s"}\n' "$i" "$n" "$host" >"$results.tmp"
mv "$results.tmp" "$results"
{
  echo "task=$i"
  echo "count=$n"
  echo "host=$host"
  echo "manifest=$manifest"
  echo "args=$*"
} >"$out_dir/shard-$i-of-$n.txt.tmp"
mv "$out_dir/shard-$i-of-$n.txt.tmp" "$out_dir/shard-$i-of-$n.txt"
