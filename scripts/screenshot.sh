#!/usr/bin/env bash
# Makes the README's picture of a page of mwarp plot: edits data/walk.bvh with
# examples/constraints/reach_and_wave.json (edit --plot, into out/), loads the page in headless
# Chromium (scripts/browser/check_page.py: it must pass its checks) at 1280 x 1600 CSS px, and
# writes its top 1280 x 1240 px (header, constraint rows, trajectories, the first displacement
# curves) at full size to docs/plot_walk_reach_and_wave.png (scripts/browser/png_tool.py; the same
# bytes every run for the same screenshot). With --grey, also docs/plot_walk_reach_and_wave_grey.png
# (the page as a grey-scale printer sees it). Also docs/terrain_walk.png, the terrain example's
# foot and hip paths (README "Terrain"). Needs the mwarp binary (build/ or $MWARP_BUILD_DIR)
# and Debian's chromium (installed here if missing).
# Usage: scripts/screenshot.sh [--grey]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
mwarp=${MWARP_BUILD_DIR:-build}/apps/mwarp/mwarp
[[ -x $mwarp ]] || { echo "screenshot: build mwarp first (cmake --build build --target mwarp)" >&2; exit 1; }
scripts/ensure-packages.sh chromium python3 fonts-dejavu-core
mkdir -p out docs
"$mwarp" edit data/walk.bvh examples/constraints/reach_and_wave.json -o out/walk_reach_and_wave.bvh \
  --report out/walk_reach_and_wave.report.json --plot out/walk_reach_and_wave.html -q
/usr/bin/python3 scripts/browser/check_page.py out/walk_reach_and_wave.html \
  --screenshot out/walk_reach_and_wave.png --width 1280 --height 1600 --json out/walk_reach_and_wave.check.json
/usr/bin/python3 scripts/browser/png_tool.py out/walk_reach_and_wave.png docs/plot_walk_reach_and_wave.png \
  --crop 0 0 1280 1240
if [[ ${1:-} == --grey ]]; then
  /usr/bin/python3 scripts/browser/png_tool.py out/walk_reach_and_wave.png \
    docs/plot_walk_reach_and_wave_grey.png --crop 0 0 1280 1240 --grey
fi
# The terrain example (README "Terrain"): data/walk_planted.bvh over examples/terrain's stairs and
# slope, the feet's and the hips' paths before and after (plot --paths), to docs/terrain_walk.png.
"$mwarp" terrain data/walk_planted.bvh --terrain examples/terrain/stairs_slope.json \
  -o out/walk_terrain.bvh -q
"$mwarp" plot data/walk_planted.bvh out/walk_terrain.bvh --paths left_foot,right_foot,root \
  -o out/walk_terrain.html
/usr/bin/python3 scripts/browser/check_page.py out/walk_terrain.html \
  --screenshot out/walk_terrain.png --width 1280 --height 1600 --json out/walk_terrain.check.json
/usr/bin/python3 scripts/browser/png_tool.py out/walk_terrain.png docs/terrain_walk.png \
  --crop 0 190 1280 740
ls -l docs/plot_walk_reach_and_wave*.png docs/terrain_walk.png
