// plot/plot.h: the page of an edit, against independent truth: the golden edits of every example
// (their reports, resolved by the edit itself, against the rows plot resolves from the constraint
// files; the DOM counts against the values of the two clips), hand-worked SVG helpers, and the
// report reader's errors.
#include "plot/plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "constraints/constraints.h"
#include "core/error.h"
#include "edit/edit.h"
#include "figure/roles.h"
#include "io/io.h"
#include "load/load.h"
#include "plot/svg.h"
#include "skeleton/skeleton.h"
#include "support/paths.h"

namespace mwarp::plot {
namespace {

using testing::SourcePath;

std::size_t Count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + needle.size())) {
    ++n;
  }
  return n;
}

std::vector<std::string> Examples() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(SourcePath("examples/constraints"))) {
    out.push_back(e.path().stem().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// One golden edit of data/walk.bvh, loaded.
struct Golden {
  bvh::Clip original, edited;
  std::unique_ptr<skeleton::Skeleton> skeleton;
  figure::RoleMap roles;
  std::unique_ptr<const figure::Figure> figure;  // points at `original`: a Golden is not moved
  constraints::ConstraintSet set;
  report::Report report;
  double height = 0;

  explicit Golden(const std::string& name)
      : original(load::ReadClip(SourcePath("data/walk.bvh").string())),
        edited(load::ReadClip(SourcePath("tests/golden/walk_" + name + ".bvh").string())),
        set(load::ReadConstraints(SourcePath("examples/constraints/" + name + ".json").string())) {
    skeleton =
        std::make_unique<skeleton::Skeleton>(original, skeleton::DetectPositionPolicy(original));
    roles = figure::DetectRoles(*skeleton);
    figure = std::make_unique<const figure::Figure>(original, *skeleton, roles);
    const std::string report_path =
        SourcePath("tests/golden/walk_" + name + ".report.json").string();
    report = ParseReport(io::ReadWholeFile(report_path), report_path);
    height = figure::Measure(*skeleton, roles, original.Frame(0)).height;
    constraints::ResolveOnClip(edit::ScaleOf(*figure), &set);  // heights, figure axes
  }
  Request MakeInput() const {
    Request in;
    in.original_name = "data/walk.bvh";
    in.edited_name = "edited.bvh";
    in.figure = figure.get();
    in.original = original.values;
    in.edited = edited.values;
    in.keys = KeysFromReport(report, *skeleton, original.num_frames, "report.json");
    in.report = report;
    return in;
  }
};

// The edit resolves offsets (after the frame's root move) and measures what it wrote; the page
// resolves the same targets from the constraint file alone and measures the golden BVH by FK.
// Both must agree: 1e-9 x the figure's height covers the rounding of the written decimals.
TEST(Plot, RowsFromConstraintFilesMatchTheEditsReports) {
  for (const std::string& name : Examples()) {
    SCOPED_TRACE(name);
    const Golden g(name);
    const std::vector<Key> keys = KeysFromConstraints(
        g.set, *g.skeleton, g.roles, g.original.num_frames, g.original.values, g.edited.values);
    ASSERT_EQ(keys.size(), g.report.constraint_records.size());
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const report::ConstraintRecord& a = keys[i].record;
      const report::ConstraintRecord& b = g.report.constraint_records[i];
      EXPECT_FALSE(keys[i].reported);
      EXPECT_EQ(a.index, b.index);
      EXPECT_EQ(a.frame, b.frame);
      EXPECT_EQ(a.effector, b.effector);
      EXPECT_EQ(a.joint, b.joint);
      EXPECT_EQ(a.k, b.k);
      EXPECT_EQ(a.window_first, b.window_first);
      EXPECT_EQ(a.window_last, b.window_last);
      EXPECT_LE((a.target - b.target).norm(), 1e-9 * g.height)
          << "constraint " << i << ": " << a.target.transpose() << " vs " << b.target.transpose();
      EXPECT_LE((a.achieved - b.achieved).norm(), 1e-9 * g.height)
          << "constraint " << i << ": " << a.achieved.transpose() << " vs "
          << b.achieved.transpose();
    }
  }
}

// A target relative to another joint, at a frame whose root also moves: the page resolves it as
// the edit does (edit::Run's report), from the constraint file alone.
TEST(Plot, RelativeTargetsResolveAsTheEditResolvesThem) {
  const Golden g("kick_higher");
  constraints::ConstraintSet set = constraints::Parse(
      R"({"version": 1, "constraints": [
           {"frame": 30, "effector": "right_hand", "position": [0, 10, 25], "relative_to": "head",
            "k": 10},
           {"frame": 30, "effector": "root", "offset": [0, 5, 0], "k": 10},
           {"time": 2, "effector": "left_foot", "offset": [0, 4, 0], "k_seconds": 0.2}]})",
      "relative.json");
  edit::Request request;
  request.clip_name = "data/walk.bvh";
  request.clip = &g.original;
  request.constraints = set;
  request.keep_values = true;
  const edit::Outcome outcome = edit::Run(request);
  constraints::ResolveOnClip(edit::ScaleOf(*g.figure), &set);
  const std::vector<Key> keys = KeysFromConstraints(
      set, *g.skeleton, g.roles, g.original.num_frames, g.original.values, outcome.values);
  ASSERT_EQ(keys.size(), 3u);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const report::ConstraintRecord& a = keys[i].record;
    const report::ConstraintRecord& b = outcome.record.constraint_records[i];
    EXPECT_EQ(a.frame, b.frame);
    EXPECT_EQ(a.k, b.k);
    EXPECT_LE((a.target - b.target).norm(), 1e-9 * g.height)
        << "constraint " << i << ": " << a.target.transpose() << " vs " << b.target.transpose();
    EXPECT_LE((a.achieved - b.achieved).norm(), 1e-9 * g.height) << "constraint " << i;
  }
}

// The figures on the page, counted against what the two clips and the report say.
TEST(Plot, PageHasOneFigurePerChangedChannelAndTwoPosesPerKeyFrame) {
  for (const std::string& name : Examples()) {
    SCOPED_TRACE(name);
    const Golden g(name);
    const std::string page = plot::Run(g.MakeInput()).html;
    int changed = 0;
    for (int c = 0; c < g.original.num_channels; ++c) {
      for (int f = 0; f < g.original.num_frames; ++f) {
        if (std::abs(g.edited.Frame(f)[static_cast<std::size_t>(c)] -
                     g.original.Frame(f)[static_cast<std::size_t>(c)]) > kChangeThreshold) {
          ++changed;
          break;
        }
      }
    }
    std::set<int> frames;
    std::set<std::string> effectors;
    for (const report::ConstraintRecord& r : g.report.constraint_records) {
      frames.insert(r.frame);
      effectors.insert(r.effector);
    }
    EXPECT_GT(changed, 0);
    EXPECT_EQ(Count(page, "<svg class=\"channel\""), static_cast<std::size_t>(changed));
    EXPECT_EQ(Count(page, "<svg class=\"pose\""), 2 * frames.size());
    EXPECT_EQ(Count(page, "<g class=\"stick-figure original\">"), 2 * frames.size());
    EXPECT_EQ(Count(page, "<g class=\"stick-figure edited\">"), 2 * frames.size());
    EXPECT_EQ(Count(page, "<svg class=\"trajectory\""), 2 * effectors.size());
    EXPECT_GE(Count(page, "<svg class=\"speed\""), 1u);
    // One constraint row per record.
    EXPECT_EQ(Count(page, "<a href=\"#pose-"), g.report.constraint_records.size());
    // Self-contained: no script, no stylesheet or image from elsewhere, no URL but SVG's namespace.
    EXPECT_EQ(Count(page, "<script"), 0u);
    EXPECT_EQ(Count(page, "<link"), 0u);
    EXPECT_EQ(Count(page, "<img"), 0u);
    EXPECT_EQ(Count(page, "url("), 0u);
    EXPECT_EQ(Count(page, "http"), Count(page, "xmlns=\"http://www.w3.org/2000/svg\""));
    EXPECT_TRUE(page.ends_with("</html>\n"));
    EXPECT_EQ(page, plot::Run(g.MakeInput()).html) << "the same input gives the same bytes";
  }
}

// An edit that changed nothing: no curves, no speed; the rows and poses are still drawn.
TEST(Plot, IdentityEditDrawsNoCurves) {
  const Golden g("kick_higher");
  Request in = g.MakeInput();
  in.edited = g.original.values;
  const std::string page = plot::Run(in).html;
  EXPECT_EQ(Count(page, "<svg class=\"channel\""), 0u);
  EXPECT_EQ(Count(page, "<svg class=\"limit\""), 0u);
  EXPECT_EQ(Count(page, "<svg class=\"speed\""), 0u);
  EXPECT_EQ(Count(page, "<svg class=\"pose\""), 2u);
  EXPECT_NE(page.find("0 channels changed"), std::string::npos);
}

TEST(Plot, ReportRowsOutsideTheClipAreInputErrors) {
  const Golden g("kick_higher");
  report::Report r = g.report;
  r.constraint_records[0].frame = 150;
  try {
    KeysFromReport(r, *g.skeleton, g.original.num_frames, "r.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "r.json");
    EXPECT_NE(e.message().find("constraints[0].frame: 150 is outside the clip"), std::string::npos)
        << e.message();
  }
  r = g.report;
  r.constraint_records[0].joint = "NoSuchJoint";
  EXPECT_THROW(KeysFromReport(r, *g.skeleton, g.original.num_frames, "r.json"), InputError);
}

TEST(Plot, ParseReportNamesTheBrokenPlace) {
  try {
    ParseReport("{\"summary\": {,}}", "r.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_EQ(e.column(), 14);
  }
  const std::string golden =
      io::ReadWholeFile(SourcePath("tests/golden/walk_kick_higher.report.json").string());
  std::string broken = golden;
  const std::size_t at = broken.find("\"frame\": 45");
  ASSERT_NE(at, std::string::npos);
  broken.replace(at, 11, "\"frame\": \"45\"");
  try {
    ParseReport(broken, "r.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.message(), "constraints[0].frame: expected an integer, found a string");
  }
  const report::Report r = ParseReport(golden, "r.json");
  ASSERT_EQ(r.constraint_records.size(), 1u);
  EXPECT_EQ(r.constraint_records[0].frame, 45);
  EXPECT_EQ(r.constraint_records[0].effector, "right_foot");
  EXPECT_TRUE(r.constraint_records[0].met);
  EXPECT_EQ(r.met, 1);
}

TEST(Svg, NumbersArePrintedWithFixedDecimals) {
  EXPECT_EQ(svg::Px(12.34), "12.3");
  EXPECT_EQ(svg::Px(12.0), "12");
  EXPECT_EQ(svg::Px(-0.04), "0");
  EXPECT_EQ(svg::Px(-2.25), "-2.3");  // round half away from zero
  EXPECT_EQ(svg::Num(0.000123456), "0.0001235");
  EXPECT_EQ(svg::Num(1200.0), "1200");
  EXPECT_EQ(svg::Num(-0.0), "0");
}

TEST(Svg, TicksAreRoundNumbersInsideTheRange) {
  EXPECT_EQ(svg::Ticks(0, 100, 5), (std::vector<double>{0, 20, 40, 60, 80, 100}));
  EXPECT_EQ(svg::Ticks(-1.3, 1.3, 4), (std::vector<double>{-1, 0, 1}));
  // (112 - 37) / 3 = 25: the step is the first of 10, 20, 50 at least that.
  EXPECT_EQ(svg::Ticks(37, 112, 3), (std::vector<double>{50, 100}));
  EXPECT_TRUE(svg::Ticks(1, 1, 4).empty());
}

TEST(Svg, SimplifyKeepsCornersAndDropsCollinearPoints) {
  const std::vector<svg::Point> line{{0, 0}, {1, 1}, {2, 2}, {3, 3}};
  EXPECT_EQ(svg::Simplify(line, 0.3).size(), 2u);
  const std::vector<svg::Point> corner{{0, 0}, {1, 0}, {2, 0}, {2, 1}, {2, 2}};
  const std::vector<svg::Point> kept = svg::Simplify(corner, 0.3);
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_EQ(kept[1].x, 2);
  EXPECT_EQ(kept[1].y, 0);
  // A spike of 0.5 px survives a tolerance of 0.3, not one of 0.6.
  const std::vector<svg::Point> spike{{0, 0}, {1, 0.5}, {2, 0}};
  EXPECT_EQ(svg::Simplify(spike, 0.3).size(), 3u);
  EXPECT_EQ(svg::Simplify(spike, 0.6).size(), 2u);
}

TEST(Svg, EscapeQuotesMarkupAndReplacesBrokenUtf8) {
  EXPECT_EQ(svg::Escape("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;");
  EXPECT_EQ(svg::Escape("J\xC3\xBCrgen"), "J\xC3\xBCrgen");
  EXPECT_EQ(svg::Escape("bad\xFF"), "bad\xEF\xBF\xBD");
  EXPECT_EQ(svg::Escape("\xE2\x82"), "\xEF\xBF\xBD\xEF\xBF\xBD");
}

}  // namespace
}  // namespace mwarp::plot
