#!/usr/bin/env bash
# Makes the README's pictures of the pages of mwarp plot: edits data/walk.bvh with
# examples/constraints/reach_and_wave.json (edit --plot, into out/), loads the page in headless
# Chromium (scripts/browser/check_page.py: it must pass its checks, the player's included) at
# 1280 x 1600 CSS px, and writes its top 1280 x 1240 px (the player at the first key's frame,
# header, constraint rows) at full size to docs/plot_walk_reach_and_wave.png, and the player alone
# at frame 66 (the wave's key: original ghosted, edited dark, the target crossed) to
# docs/plot_player.png (scripts/browser/png_tool.py; the same bytes every run for the same
# screenshot). With --grey, also docs/plot_walk_reach_and_wave_grey.png (the page as a grey-scale
# printer sees it). The terrain example (README "Terrain"): `terrain --plot`'s page, its player and
# contact rows (docs/plot_terrain_walk.png), and the feet's and hips' paths (docs/terrain_walk.png).
# Needs the mwarp binary (build/ or $MWARP_BUILD_DIR) and Debian's chromium (installed here if
# missing).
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
# The player at frame 66, scrubbed there as a user would (the checker compares it with FK there).
"$mwarp" pose data/walk.bvh --frame 66 --json >out/walk_pose66.json
"$mwarp" pose out/walk_reach_and_wave.bvh --frame 66 --json >out/walk_reach_and_wave_pose66.json
/usr/bin/python3 scripts/browser/check_page.py out/walk_reach_and_wave.html \
  --pose-original out/walk_pose66.json --pose-edited out/walk_reach_and_wave_pose66.json \
  --screenshot out/walk_player.png --element 'section#player' --width 1280 --height 1600 \
  --json out/walk_player.check.json
/usr/bin/python3 scripts/browser/png_tool.py out/walk_player.png docs/plot_player.png
/usr/bin/python3 scripts/browser/png_tool.py out/walk_reach_and_wave.png docs/plot_walk_reach_and_wave.png \
  --crop 0 0 1280 1240
if [[ ${1:-} == --grey ]]; then
  /usr/bin/python3 scripts/browser/png_tool.py out/walk_reach_and_wave.png \
    docs/plot_walk_reach_and_wave_grey.png --crop 0 0 1280 1240 --grey
fi
# The terrain example (README "Terrain"): data/walk_planted.bvh over examples/terrain's stairs and
# slope: the walk's page (terrain --plot: player, a row per planted contact), then the feet's and
# the hips' paths before and after (plot --paths), to docs/terrain_walk.png.
"$mwarp" terrain data/walk_planted.bvh --terrain examples/terrain/stairs_slope.json \
  -o out/walk_terrain.bvh --report out/walk_terrain.report.json --plot out/walk_terrain_page.html -q
/usr/bin/python3 scripts/browser/check_page.py out/walk_terrain_page.html \
  --screenshot out/walk_terrain_page.png --width 1280 --height 1600 \
  --json out/walk_terrain_page.check.json
/usr/bin/python3 scripts/browser/png_tool.py out/walk_terrain_page.png docs/plot_terrain_walk.png \
  --crop 0 0 1280 1100
"$mwarp" plot data/walk_planted.bvh out/walk_terrain.bvh --paths left_foot,right_foot,root \
  -o out/walk_terrain.html
/usr/bin/python3 scripts/browser/check_page.py out/walk_terrain.html \
  --screenshot out/walk_terrain.png --element 'div.figs:has(svg.trajectory)' --width 1280 \
  --height 1600 --json out/walk_terrain.check.json
/usr/bin/python3 scripts/browser/png_tool.py out/walk_terrain.png docs/terrain_walk.png
ls -l docs/plot_walk_reach_and_wave*.png docs/plot_player.png docs/plot_terrain_walk.png \
  docs/terrain_walk.png
