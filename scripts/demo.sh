#!/usr/bin/env bash
# Sets up and builds the mwarp binary alone (scripts/setup.sh), then runs the main job on the bundled clip: edits
# data/walk.bvh with examples/constraints/reach_and_wave.json, writing out/walk_reach_and_wave.bvh
# and its report out/walk_reach_and_wave.report.json; then the terrain example (README "Terrain"):
# data/walk_planted.bvh up the stairs and down the slope of examples/terrain, writing
# out/walk_planted_stairs_slope.bvh and its per-contact report.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
# The demo runs the binary only: build that target, not the tests and benchmarks.
MWARP_BUILD_TARGETS=mwarp scripts/setup.sh
mkdir -p out
mwarp=${MWARP_BUILD_DIR:-build}/apps/mwarp/mwarp
"$mwarp" info data/walk.bvh
"$mwarp" edit data/walk.bvh examples/constraints/reach_and_wave.json \
  -o out/walk_reach_and_wave.bvh --report out/walk_reach_and_wave.report.json
"$mwarp" terrain data/walk_planted.bvh --terrain examples/terrain/stairs_slope.json \
  -o out/walk_planted_stairs_slope.bvh --report out/walk_planted_stairs_slope.report.json
