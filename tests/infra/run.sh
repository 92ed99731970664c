#!/usr/bin/env bash
# Runs the test-infrastructure self-tests one after the other (all of them, even after a failure)
# and prints each one's wall time: Slurm cluster + array job, GNU parallel shards, headless Chromium
# page checker, and mwarp plot's pages in that browser (plot; needs the built mwarp binary). Exit 1
# if any failed. Each installs its Debian packages if missing (as root, or via
# sudo); scripts/setup.sh installs them all at once beforehand when MWARP_INFRA_TESTS=1.
# Usage: tests/infra/run.sh [slurm] [parallel] [browser] [plot] [slurm_batch] [parallel_batch]
#   (default: all six; plot and the two batch tests run the real mwarp binary, the batch ones
#   $MWARP_BIN or ${MWARP_BUILD_DIR:-build}/apps/mwarp/mwarp, through the Slurm and GNU parallel
#   scripts)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
tests=("$@")
((${#tests[@]})) || tests=(slurm parallel browser plot slurm_batch parallel_batch)
failed=()
summary=()
for name in "${tests[@]}"; do
  [[ -x $here/${name}_selftest.sh ]] || { echo "infra: no such self-test: $name" >&2; exit 2; }
  start=$(date +%s.%N)
  rc=0
  "$here/${name}_selftest.sh" || rc=$?
  took=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
  if ((rc == 0)); then summary+=("$name ok ${took} s"); else summary+=("$name FAILED (exit $rc) ${took} s"); failed+=("$name"); fi
done
(IFS=';'; echo "infra: ${summary[*]}" | sed 's/;/; /g')
if ((${#failed[@]})); then
  echo "infra: failed: ${failed[*]}" >&2
  exit 1
fi
