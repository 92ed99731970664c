#!/usr/bin/env bash
# Rewrites tests/golden/walk_<example>.{bvh,report.json} and tests/golden/plot/walk_<example>.html
# (mwarp plot of that edit) from the current build (build/ or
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
# The pages of those edits (mwarp plot), named by their relative paths as the tests run them.
mkdir -p tests/golden/plot
for example in examples/constraints/*.json; do
  name=$(basename "$example" .json)
  "$mwarp" plot data/walk.bvh "tests/golden/walk_$name.bvh" --constraints "$example" \
    --report "tests/golden/walk_$name.report.json" -o "tests/golden/plot/walk_$name.html"
done
