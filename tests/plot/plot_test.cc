// plot/plot.h: the page of an edit, against independent truth: the golden edits of every example
// (their reports, resolved by the edit itself, against the rows plot resolves from the constraint
// files; the DOM counts against the values of the two clips), hand-worked SVG helpers, and the
// report reader's errors.
#include "plot/plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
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
    // Self-contained: the player's data and its inline script only, no stylesheet or image from
    // elsewhere, no URL but SVG's namespace.
    EXPECT_EQ(Count(page, "<script"), 2u);
    EXPECT_EQ(Count(page, "<script type=\"application/json\" id=\"mwarp-player-data\">"), 1u);
    EXPECT_EQ(Count(page, "<script>"), 1u);
    EXPECT_EQ(Count(page, " src="), 0u);
    EXPECT_EQ(Count(page, "<link"), 0u);
    EXPECT_EQ(Count(page, "<img"), 0u);
    EXPECT_EQ(Count(page, "url("), 0u);
    EXPECT_EQ(Count(page, "http"), Count(page, "xmlns=\"http://www.w3.org/2000/svg\""));
    EXPECT_TRUE(page.ends_with("</html>\n"));
    EXPECT_EQ(page, plot::Run(g.MakeInput()).html) << "the same input gives the same bytes";
  }
}

std::vector<std::uint8_t> DecodeBase64(const std::string& s) {
  std::vector<std::uint8_t> out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (const char c : s) {
    int v = -1;
    if (c >= 'A' && c <= 'Z') v = c - 'A';
    if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
    if (c >= '0' && c <= '9') v = c - '0' + 52;
    if (c == '+') v = 62;
    if (c == '/') v = 63;
    if (v < 0) continue;  // '=' padding
    acc = (acc << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xff));
    }
  }
  return out;
}

// The player's embedded positions, decoded as the page's script decodes them (root float32 plus
// int16 steps of q, edited frames in `spans` only), against FK of both clips at every frame and
// every joint and End Site: within half a step per axis plus float32 rounding of the root.
TEST(Plot, PlayerDataDecodesToForwardKinematics) {
  for (const std::string name : {"several_effectors", "root_step_up"}) {
    SCOPED_TRACE(name);
    const Golden g(name);
    const std::string page = plot::Run(g.MakeInput()).html;
    const std::string open = "<script type=\"application/json\" id=\"mwarp-player-data\">";
    const std::size_t a = page.find(open);
    ASSERT_NE(a, std::string::npos);
    const std::size_t b = page.find("</script>", a);
    const nlohmann::json d =
        nlohmann::json::parse(page.substr(a + open.size(), b - a - open.size()));
    const int frames = d["frames"], points = static_cast<int>(d["parents"].size());
    ASSERT_EQ(frames, g.original.num_frames);
    const double q = d["q"];
    const auto floats = [](const std::vector<std::uint8_t>& bytes) {
      std::vector<float> v(bytes.size() / 4);
      std::memcpy(v.data(), bytes.data(), v.size() * 4);
      return v;
    };
    const auto shorts = [](const std::vector<std::uint8_t>& bytes) {
      std::vector<std::int16_t> v(bytes.size() / 2);
      std::memcpy(v.data(), bytes.data(), v.size() * 2);
      return v;
    };
    const std::vector<float> root_o = floats(DecodeBase64(d["root_o"])),
                             root_e = floats(DecodeBase64(d["root_e"]));
    const std::vector<std::int16_t> rel_o = shorts(DecodeBase64(d["rel_o"])),
                                    rel_e = shorts(DecodeBase64(d["rel_e"]));
    std::vector<int> edit_at(static_cast<std::size_t>(frames), -1);
    int n = 0;
    for (const auto& span : d["spans"]) {
      for (int f = span[0]; f <= span[1].get<int>(); ++f)
        edit_at[static_cast<std::size_t>(f)] = n++;
    }
    ASSERT_EQ(root_o.size(), static_cast<std::size_t>(frames) * 3);
    ASSERT_EQ(root_e.size(), static_cast<std::size_t>(n) * 3);
    EXPECT_GT(n, 0) << "the edit changes frames";
    double worst = 0;
    skeleton::Pose pose;
    for (int e = 0; e < 2; ++e) {
      const bvh::Clip& clip = e == 0 ? g.original : g.edited;
      for (int f = 0; f < frames; ++f) {
        skeleton::ComputePose(*g.skeleton, clip.Frame(f), &pose);
        std::vector<Vec3> truth(pose.p_world.begin(), pose.p_world.end());
        for (int j = 0; j < g.skeleton->size(); ++j) {
          if (g.skeleton->joint(j).has_end_site) truth.push_back(pose.EndSite(*g.skeleton, j));
        }
        ASSERT_EQ(static_cast<int>(truth.size()), points);
        const bool stored = e == 1 && edit_at[static_cast<std::size_t>(f)] >= 0;
        const int i = stored ? edit_at[static_cast<std::size_t>(f)] : f;
        const std::vector<float>& root = stored ? root_e : root_o;
        const std::vector<std::int16_t>& rel = stored ? rel_e : rel_o;
        for (int k = 0; k < points; ++k) {
          for (int c = 0; c < 3; ++c) {
            const auto at = static_cast<std::size_t>((i * points + k) * 3 + c);
            const double got = root[static_cast<std::size_t>(i * 3 + c)] + q * rel[at];
            worst = std::max(worst, std::abs(got - truth[static_cast<std::size_t>(k)][c]));
          }
        }
      }
    }
    // Half a step, plus float32's rounding of a root coordinate (|x| < 1e3: 6e-5), plus a step
    // for an edited frame whose change is below a step (it shows the original's).
    EXPECT_LE(worst, 1.5 * q + 6e-5);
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
