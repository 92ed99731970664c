// Pictures of an edit: one self-contained HTML page with inline SVG (`mwarp plot`, `mwarp edit
// --plot`, `mwarp terrain --plot`), drawn here from the original and the edited motion, without
// any external script, font or request: it opens in any browser, offline, and prints (A4 or
// Letter, portrait). Its one inline script is the player (player.h); with scripts off, or
// printed, the page is its static figures.
//
// What the page holds, in this order (each figure an <svg> with a class the browser tests count):
//  0. The player (section#player, shown by its script): both figures in 3D on a canvas, a scrub
//     bar with the keys and windows, play/pause, step, speed, orbit/zoom, follow-root, jump to a
//     key (also from the constraint table's frame links), keyboard controls; one time cursor on
//     every frame chart below (svg[data-cursor]; hovering a chart moves the frame).
//  1. Header: the inputs as given, the summary (constraints met / limited / unreachable, worst
//     error, frames changed) and one row per constraint: frame, effector, joint, k and window,
//     status, error, orientation error, adjustments, clamps, warnings.
//  2. Trajectories (svg.trajectory): per constrained effector (first appearance order), then per
//     joint of Request::paths not among them, its joint's world path over every frame, original and
//     edited, in a top view and a side view; windows shaded along the path, each key's original
//     and edited position and its target marked, its frame labelled where the label overlaps no
//     other. On a clip of more than 600 frames a joint's paths are cropped to its keys' windows
//     (each widened by half its length) when they cover less than half the clip; the whole-clip
//     figures (svg.trajectory.whole) then follow in a closed <details>.
//  3. Displacement curves (svg.channel, data-channel = its channel): per channel that changed
//     (|edited - original| > kChangeThreshold on some frame), grouped by joint in file order, one
//     per change (runs of changed frames less than max(30, frames / 10) apart merged): the
//     original and the edited value over the frames around the change, keys and windows drawn.
//     Joint limits (svg.limit): every limited angle of figure/limits.h that the edit changed by
//     more than kLimitChangeDeg on some frame, original and edited, with the limit (not widened)
//     drawn.
//  4. Poses (svg.pose): for each key frame (distinct constrained frames, ascending), a front and a
//     side view, each with two stick figures (g.stick-figure.original, g.stick-figure.edited:
//     a line per bone, End Sites included), the constrained joints circled and their targets
//     crossed. So there are 2 x keys pose figures and 4 x keys stick figures.
//  5. Speed (svg.speed): per chain the edit changed (left/right arm: collar to wrist; left/right
//     leg: hip to ankle; spine and head: hips to head; root: the root joint's position), the
//     largest angular speed of the chain's joints' local rotations (deg/s, between consecutive
//     frames; root: linear speed in file units/s), drawn as edited - original over the frames
//     around each change (as the channels group them), so the capture's own spikes cancel.
// Frame axes label their ticks with the time too: "720 (6 s)".
//
// Axes and units: positions in the clip's file units, world frame; angles in degrees; frames
// 0-based, time = frame x frame time. Views: `up` is the clip's up axis (figure::Measure, e.g.
// +Y); h1 is the horizontal world axis along which the original root travels furthest, h2 = h1 x
// up. Top view: h1 to the right, h2 down (seen from above). Side view: h1 to the right, up up.
// Poses: f = the original hips' forward (figure::Anatomy pelvis frame) at that frame, made
// horizontal; front view: up x f (the figure's left) to the right, up up (seen from in front); side
// view: f to the right, up up (seen from the figure's right). Original and edited share each view.
// Colours survive grey-scale printing: the original is a light grey dashed line, the edited one a
// dark solid line, targets are crosses, limits dash-dotted, windows light grey bands.
//
// Determinism: the page is a function of the inputs only (no time, no host, no absolute path):
// the same inputs give the same bytes. Numbers are printed with fixed decimals (fmt); polylines
// are simplified in pixel space (Ramer-Douglas-Peucker, 0.3 px), so a 2,000-frame clip with 50
// constraints stays a few MB and renders fast.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bvh/bvh.h"
#include "constraints/constraints.h"
#include "figure/figure.h"
#include "figure/limits.h"
#include "figure/roles.h"
#include "report/report.h"
#include "skeleton/skeleton.h"

namespace mwarp::plot {

// A channel counts as changed where |edited - original| exceeds this (degrees or file units): the
// threshold of `mwarp solve`, above the last-digit noise of a re-written number.
inline constexpr double kChangeThreshold = 1e-9;
// A limited angle counts as changed where it moves by more than this (degrees).
inline constexpr double kLimitChangeDeg = 0.01;

// One constraint row of the page.
struct Key {
  // The report's record, or one made from the constraint file (KeysFromConstraints).
  report::ConstraintRecord record;
  // True when the record comes from a report (status, met and errors as the edit measured them);
  // false: target resolved from the constraint file here, achieved = FK of the edited clip, no
  // status.
  bool reported = false;
};

// Everything a page is drawn from: the page as a job's request. Views (spans, pointers) must
// outlive Run.
struct Request {
  // The inputs' names as given by the user, for the header ("" = not given).
  std::string original_name;
  std::string edited_name;
  std::string constraints_name;
  std::string report_name;
  // The original clip's figure: its clip (joints, channels, frame time), skeleton (with the
  // position-channel reading the edit used), roles, measures and anatomy, and the joint limits
  // drawn on the joint-limit figures.
  const figure::Figure* figure = nullptr;
  // Every frame's values, Clip::values layout (frames x channels), original and edited; the same
  // size.
  std::span<const double> original;
  std::span<const double> edited;
  std::vector<Key> keys;  // constraint (file) order
  // More joints whose trajectories are drawn (after the keys' own, without keys), each with its
  // label ("left_foot"): an edit without constraint rows, such as `mwarp terrain`'s.
  std::vector<std::pair<int, std::string>> paths;
  // The report's summary (met, limited, unreachable, worst error) when there is a report.
  std::optional<report::Report> report;

  // The failure message, or "" when valid: 1. figure is set; 2. original and edited hold the same
  // whole number of the figure's frames (frames x channels values each).
  std::string Validate() const;
};

struct Outcome {
  std::string html;  // the page (UTF-8 HTML5, LF line endings, ending with a newline)
};

// Validate() (MWARP_ASSERT: callers build requests from clips checked to fit), then the page.
Outcome Run(const Request& request);

// The parts of a report (report.h's JSON form, as `mwarp edit --report` writes it) that a page
// shows: constraints[] (index, frame, k, window, effector, joint, target, achieved, error,
// orientation_error_deg, status, met, adjustments, clamped, warnings) and summary (met, limited,
// unreachable, worst_error, frames_changed). Other keys are ignored (a report of a newer mwarp
// still reads). A terrain report (`mwarp terrain --report`: a "terrain" key) reads too: one row
// per planted contact (contacts[]: effector, start, end, target, max_error, met, limited, rise),
// its span the window, its middle frame the frame, joint "" (the page puts a foot's row on its
// side's ankle); summary: met / limited (unmet, a joint at a limit) / unreachable counted from the
// rows, worst_error, frames_changed. Broken JSON throws InputError(source, line, column, ...); a
// missing or mistyped field throws InputError(source, 0, 0, "<json path>: expected ..., found
// ...").
report::Report ParseReport(std::string_view text, const std::string& source);

// Rows from a report's constraint records (reported = true), checked against the clip: every
// frame and window inside [0, frames), every joint named by the skeleton ("" = the first ROOT);
// else InputError(source, 0, 0, "constraints[i].<field>: ...").
std::vector<Key> KeysFromReport(const report::Report& report, const skeleton::Skeleton& skeleton,
                                int frames, const std::string& source);

// Rows from a constraint file, for a page without a report. Target: `position`; with
// `relative_to`, plus that joint's original world position at the frame plus the frame's root move
// (the sum of the root constraints' moves at that frame, as edit.h resolves offsets); with
// `offset`, the effector joint's original world position plus the root move plus the offset (an
// orientation alone: offset 0). Achieved and error: FK of the edited frame. Window: [frame - k,
// frame + k] within the clip. `set` must be resolved on the clip (constraints::ResolveOnClip:
// frames, k and lengths in frames and file units) and have passed constraints::CheckAgainstClip.
std::vector<Key> KeysFromConstraints(const constraints::ConstraintSet& set,
                                     const skeleton::Skeleton& skeleton,
                                     const figure::RoleMap& roles, int frames,
                                     std::span<const double> original,
                                     std::span<const double> edited);

// The batch overview (`mwarp plot --batch`): the jobs' counts by status, then one row per job
// (tr.job; bold unless its status is "ok") with its status, clip, constraint file, worst error, a
// one-line sparkline (svg.thumbnail: how far the edit moved the first constrained joint, per
// frame, |edited - original| in file units, scaled to its own largest move) when its clips can be
// drawn, its summary or error, and a link to its own page (pages are linked, never inlined: a
// 1,000-job index stays under 2 MB). A small inline script sorts the rows by any column and
// filters them by status and by text; without it the table is in batch order.
struct OverviewRow {
  std::string job;                    // the job's name as the results file gives it
  std::string status;                 // the results file's status word
  std::string detail;                 // one line: summary or error message ("" = none)
  std::string link;                   // the job's page, relative to the overview ("" = no page)
  std::string clip, constraints;      // the job's files as its results line names them
  std::optional<double> worst_error;  // the report's worst error (file units) when drawn
  // Thumbnail path (world positions, file units), original and edited; empty = no thumbnail.
  std::vector<Vec3> original_path;
  std::vector<Vec3> edited_path;
  Vec3 up = Vec3::UnitY();  // the clip's up axis (unit, +-X/Y/Z)
};
std::string RenderOverviewHtml(std::string_view title, const std::vector<OverviewRow>& rows);
// Fills row->original_path, edited_path and up from an edit's input: the world path of the first
// key's joint (the first ROOT when there is no key) over every frame, and the clip's up axis; and
// row->worst_error from its report, when it has one.
void SetThumbnail(const Request& input, OverviewRow* row);

}  // namespace mwarp::plot
