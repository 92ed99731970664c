// The jobs from files (src/load): each job builds its clip's figure once (measures, anatomy,
// whole-clip FK counted by figure::Figure), and a request whose options are out of range gets the
// command line's message from Validate() (the command line prints it with the flag's name).
#include "load/load.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>

#include "contacts/contacts.h"
#include "core/error.h"
#include "edit/edit.h"
#include "figure/figure.h"
#include "plot/plot.h"
#include "support/paths.h"
#include "terrain/terrain.h"

namespace mwarp::load {
namespace {

const std::string kWalk = testing::SourcePath("data/walk.bvh").string();
const std::string kPlanted = testing::SourcePath("data/walk_planted.bvh").string();
const std::string kReach = testing::SourcePath("examples/constraints/reach_and_wave.json").string();

// What one job built: figures (each takes its measures once), anatomies, whole-clip FK passes.
struct Counts {
  std::int64_t figures = 0, anatomies = 0, pose_passes = 0;
};
Counts Now() {
  return {figure::Figure::FiguresBuilt(), figure::Figure::AnatomiesBuilt(),
          figure::Figure::PosePassesComputed()};
}
Counts Since(const Counts& before) {
  const Counts now = Now();
  return {now.figures - before.figures, now.anatomies - before.anatomies,
          now.pose_passes - before.pose_passes};
}

EditFiles Reach() {
  EditFiles f;
  f.clip = kWalk;
  f.constraints = kReach;
  f.output = "unused.bvh";
  f.report = "unused.json";
  return f;
}

TEST(OneFigurePerClip, Edit) {
  const Counts before = Now();
  const LoadedEdit loaded = LoadEdit(Reach(), /*hash_inputs=*/false);
  const edit::Outcome o = edit::Run(loaded.request);
  EXPECT_EQ(o.exit, ExitCode::kOk);
  const Counts c = Since(before);
  EXPECT_EQ(c.figures, 1);
  EXPECT_EQ(c.anatomies, 1);
  EXPECT_EQ(c.pose_passes, 0);  // an edit runs FK of the frames it changes only
}

// `mwarp edit --plot`: the page takes the edit's own figure.
TEST(OneFigurePerClip, EditWithItsPage) {
  const Counts before = Now();
  const LoadedEdit loaded = LoadEdit(Reach(), /*hash_inputs=*/false, /*full_values=*/true);
  const edit::Outcome o = edit::Run(loaded.request);
  plot::Request page;
  page.figure = o.figure.get();
  page.original = loaded.clip->values;
  page.edited = o.values;
  EXPECT_FALSE(plot::Run(page).html.empty());
  const Counts c = Since(before);
  EXPECT_EQ(c.figures, 1);
  EXPECT_EQ(c.anatomies, 1);
}

TEST(OneFigurePerClip, Plot) {
  const LoadedEdit loaded = LoadEdit(Reach(), /*hash_inputs=*/false);
  const edit::Outcome o = edit::Run(loaded.request);
  const std::string edited = (std::filesystem::temp_directory_path() /
                              ("mwarp_load_test_" + std::to_string(::getpid()) + ".bvh"))
                                 .string();
  {
    EditFiles f = Reach();
    f.output = edited;
    f.report.clear();
    edit::Outcome copy = o;
    CommitEdit(f, &copy);
  }
  PlotFiles files;
  files.original = kWalk;
  files.edited = edited;
  files.constraints = kReach;
  const Counts before = Now();
  const std::unique_ptr<const LoadedPlot> plot = LoadPlot(files);
  EXPECT_FALSE(plot::Run(plot->request).html.empty());
  const Counts c = Since(before);
  EXPECT_EQ(c.figures, 1);
  EXPECT_EQ(c.anatomies, 1);
  std::filesystem::remove(edited);
}

TEST(OneFigurePerClip, Terrain) {
  TerrainFiles files;
  files.clip = kPlanted;
  files.terrain = testing::SourcePath("examples/terrain/stairs_slope.json").string();
  files.output = "unused.bvh";
  const LoadedTerrain loaded = LoadTerrain(files);
  const Counts before = Now();
  const terrain::Outcome o = terrain::Run(loaded.request);
  EXPECT_FALSE(o.plan.identity);
  const Counts c = Since(before);
  EXPECT_EQ(c.figures, 1);      // contacts, the plan, the edit and the report share it
  EXPECT_EQ(c.anatomies, 1);    // the edit's solvers
  EXPECT_EQ(c.pose_passes, 1);  // contacts, the plan and the captured ankles share one
}

TEST(OneFigurePerClip, Contacts) {
  const bvh::Clip clip = ReadClip(kPlanted);
  contacts::Request r;
  r.clip = &clip;
  const Counts before = Now();
  const contacts::Outcome o = contacts::Run(r);
  EXPECT_FALSE(o.result.contacts.empty());
  const Counts c = Since(before);
  EXPECT_EQ(c.figures, 1);
  EXPECT_EQ(c.anatomies, 0);
  EXPECT_EQ(c.pose_passes, 1);
}

// `mwarp solve`: an edit of one constraint (k = 0) from flags.
TEST(OneFigurePerClip, Solve) {
  const bvh::Clip clip = ReadClip(kWalk, bvh::Decode::kLazy);
  edit::Request r;
  r.clip = &clip;
  r.clip_name = kWalk;
  r.constraints = constraints::Parse(
      R"({"version": 1, "constraints": [{"frame": 40, "effector": "right_hand",
          "offset": [0, 20, 10], "k": 0}]})",
      "mwarp solve");
  const Counts before = Now();
  const edit::Outcome o = edit::Run(r);
  EXPECT_EQ(o.exit, ExitCode::kOk);
  const Counts c = Since(before);
  EXPECT_EQ(c.figures, 1);
  EXPECT_EQ(c.anatomies, 1);
}

// Validate() says what the command line says: the option's key, what is expected, what was found
// (`mwarp edit --soft-reach 2` prints the same with "--soft-reach"; tests/cli checks that).
TEST(Validate, OutOfRangeOptionsGetTheCommandLinesMessage) {
  const LoadedEdit loaded = LoadEdit(Reach(), /*hash_inputs=*/false);
  edit::Request r = loaded.request;
  r.options.soft_reach = 2.0;
  EXPECT_EQ(r.Validate(), "soft_reach: expected a number from 0 to 0.5, found 2");
  try {
    edit::Run(r);
    ADD_FAILURE() << "an out-of-range soft reach ran";
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(), "soft_reach: expected a number from 0 to 0.5, found 2");
  }
  r.options.soft_reach = 0.1;
  r.options.k = -1;
  EXPECT_EQ(r.Validate(), "k: expected an integer from 0 to 2147483647, found -1");
  r.options.k = 3;
  EXPECT_EQ(r.Validate(), "");
  r.clip = nullptr;
  EXPECT_NE(r.Validate(), "");

  terrain::Request t;
  t.plan.hips_sigma = 0;
  EXPECT_EQ(t.Validate(), "hips_sigma: expected a number of seconds > 0, found 0");
  t.plan.hips_sigma = 0.15;
  t.contacts.speed_share = -1;
  EXPECT_EQ(t.Validate(),
            "contacts: speed_share: expected a number > 0 and at most 1000, found -1");

  contacts::Request c;
  c.options.min_duration = -0.5;
  EXPECT_EQ(c.Validate(), "min_duration: expected a number of seconds from 0 to 86400, found -0.5");
}

}  // namespace
}  // namespace mwarp::load
