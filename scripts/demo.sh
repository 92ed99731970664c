#!/usr/bin/env bash
# Sets up and builds mwarp (scripts/setup.sh), then runs the main job on the bundled clip:
# describes data/walk.bvh and edits it with examples/constraints/reach_and_wave.json, writing
# out/walk_reach_and_wave.bvh and its report out/walk_reach_and_wave.report.json.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/setup.sh
mkdir -p out
build/mwarp info data/walk.bvh
build/mwarp check data/walk.bvh examples/constraints/reach_and_wave.json
