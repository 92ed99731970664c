// Internal to src/plot: the player at the top of a page (plot.h): the original (ghosted) and the
// edited figure drawn together in 3D on a <canvas> by a small inline script, with the joints'
// world positions embedded compactly, and the time cursor the script moves on every frame chart.
//
// Embedded data (a <script type="application/json" id="mwarp-player-data">): per frame the root
// joint's world position (float32, file units) and every point (the joints in file order, then one
// point per End Site, in joint order) relative to the root, quantised to int16 steps of `q` file
// units (q = the largest |offset| of both clips / 32000, so the error is below q / 2 ~ 1e-5 of the
// figure's reach); each array little-endian, base64. The edited clip stores only the frames where
// its quantised values differ from the original's (`spans`, inclusive frame ranges); every other
// frame is the original's. So a 4,511-frame clip of 38 points costs ~1.4 MB of base64 for the
// original, plus the changed frames.
//
// Camera (orthographic): a point p is drawn at (cx + zoom (p - t).r, cy - zoom (p - t).s) in the
// canvas's CSS pixels, r and s the unit screen right and up vectors (world frame), t the target;
// the script publishes them as window.mwarpPlayer.camera, with the screen points of the last drawn
// frame (window.mwarpPlayer.drawn.{original,edited}: [x, y] per point, the order above), so a test
// can project FK through the page's camera and compare. Without scripts the player stays hidden
// and the page is its static figures.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "core/types.h"
#include "figure/figure.h"

namespace mwarp::plot::player {

// A key as the player marks it: on the scrub bar (frame, window) and as a target in 3D.
struct Mark {
  int frame = 0, first = 0, last = 0;
  Vec3 target = Vec3::Zero();
  std::string label;  // "#3 right_hand"
};

struct Input {
  const figure::Figure* figure = nullptr;
  std::span<const double> original, edited;  // Clip::values layout, same size
  Vec3 up = Vec3::UnitY();                   // the clip's up axis (unit)
  Vec3 h1 = Vec3::UnitX();                   // the page's horizontal travel axis (plot.h)
  double height = 1.0;                       // figure height, file units
  std::vector<Mark> marks;
};

// The player's HTML (a hidden <section id="player"> the script shows), its data and its script.
std::string Section(const Input& in);
// Attributes for a frame-axis chart's <svg>: frames [f0, f1] drawn from x0 to x1 px, the cursor
// spanning y0..y1 px: ` data-cursor="f0 f1 x0 x1 y0 y1"`.
std::string CursorAttrs(double f0, double f1, double x0, double x1, double y0, double y1);
// The player's script (a <script> element, placed after the last chart).
std::string Script();
// Player styles (inside the page's <style>).
extern const char* const kStyle;

}  // namespace mwarp::plot::player
