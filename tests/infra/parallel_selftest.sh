#!/usr/bin/env bash
# Self-test of scripts/slurm/mwarp-parallel.sh (GNU parallel): runs tests/infra/standin-mwarp.sh as
# the "mwarp binary" over 4 shards and checks that shards 0..3 of 4 each wrote their files with the
# right ids and the extra arguments intact (one with a space), that a failing shard makes the run
# fail, and that parallel never waits on a prompt (stdin is /dev/null, bounded by timeout).
# Usage: tests/infra/parallel_selftest.sh      (installs Debian's parallel if missing)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
infra_name=parallel_selftest
# shellcheck source=tests/infra/lib.sh
source "$root/tests/infra/lib.sh"
t_all=$(now_s)

t=$(now_s)
"$root/scripts/ensure-packages.sh" parallel
echo "$infra_name: packages ready in $(since "$t") s"
work=$(mktemp -d "${TMPDIR:-/tmp}/mwarp-parallel-test.XXXXXX")
trap 'if ((infra_failed == 0)); then rm -rf "$work"; else echo "$infra_name: work directory kept: $work"; fi' EXIT
echo '{"clips": []}' >"$work/manifest.json"
had_home_dir=0
[[ -e $HOME/.parallel ]] && had_home_dir=1
export MWARP_BIN=$root/tests/infra/standin-mwarp.sh MWARP_MANIFEST=$work/manifest.json MWARP_JOBS=2

t=$(now_s)
check "4 shards run through parallel (exit 0)" \
  env MWARP_RESULTS_DIR="$work/out" timeout 60 "$root/scripts/slurm/mwarp-parallel.sh" 4 --extra "two words" </dev/null
echo "$infra_name: 4 shards took $(since "$t") s"
check "shards 0..3 of 4 wrote their outputs with the right ids" shards_ok "$work/out" 4 "--extra two words"
check "the job log has one successful line per shard" \
  test "$(awk -F'\t' 'NR > 1 && $7 == 0' "$work/out/parallel-joblog.tsv" | wc -l)" -eq 4
if ((!had_home_dir)); then
  check "parallel created no \$HOME/.parallel" test ! -e "$HOME/.parallel"
fi

# {} in the manifest's path or an argument reaches mwarp as written (parallel used to replace it
# with the shard index).
mkdir -p "$work/lib{}"
echo '{"clips": []}' >"$work/lib{}/m{}.json"
check "{} in MWARP_MANIFEST and in ARGS is not replaced" \
  env MWARP_MANIFEST="$work/lib{}/m{}.json" MWARP_RESULTS_DIR="$work/braces" timeout 60 \
  "$root/scripts/slurm/mwarp-parallel.sh" 2 --arg "{}" </dev/null
check "the shards saw the manifest and the argument as given" \
  bash -c "grep -qxF 'manifest=$work/lib{}/m{}.json' '$work/braces/shard-1-of-2.txt' && grep -qxF 'args=--arg {}' '$work/braces/shard-0-of-2.txt'"

# A shard that fails (the stand-in refuses an unknown manifest) fails the whole run.
rc=0
MWARP_MANIFEST=$work/missing.json MWARP_RESULTS_DIR=$work/bad timeout 60 \
  "$root/scripts/slurm/mwarp-parallel.sh" 4 </dev/null >/dev/null 2>&1 || rc=$?
check "failing shards make the run fail (exit $rc = 4 failed shards)" test "$rc" -eq 4

echo "$infra_name: $((infra_checks - infra_failed)) of $infra_checks checks ok in $(since "$t_all") s"
((infra_failed == 0))
