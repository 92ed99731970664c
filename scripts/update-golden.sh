#!/usr/bin/env bash
# Rewrites tests/golden/walk_<example>.{bvh,report.json} from the current build (build/ or
# $MWARP_BUILD_DIR) for every examples/constraints/*.json. Review the diff before committing.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
mwarp=${MWARP_BUILD_DIR:-build}/apps/mwarp/mwarp
mkdir -p tests/golden
for example in examples/constraints/*.json; do
  name=$(basename "$example" .json)
  "$mwarp" edit data/walk.bvh "$example" -o "tests/golden/walk_$name.bvh" \
    --report "tests/golden/walk_$name.report.json" -q
done
