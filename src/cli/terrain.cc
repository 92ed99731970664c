// `mwarp terrain`: the terrain walk from files (cli.h AddTerrain; terrain/terrain.h).
#include "terrain/terrain.h"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <string>

#include "cli/cli.h"
#include "cli/common.h"
#include "edit/edit.h"
#include "load/load.h"

namespace mwarp::cli {

namespace {

// Walks the clip over a terrain (terrain.h): feet planted on the new ground at every contact,
// hips following, swing feet clearing it, the upper body as captured; writes the BVH (and the
// report) atomically. A terrain at the clip's own ground writes the input unchanged. kOk, or
// kUnreachable when some key was not met (output written anyway). Refuses outputs that name an
// input (UsageError).
ExitCode Run(const load::TerrainFiles& files) {
  load::CheckTerrainPaths(files);
  const load::LoadedTerrain loaded = load::LoadTerrain(files);
  terrain::Outcome outcome = terrain::Run(loaded.request);
  for (const std::string& w : outcome.warnings) spdlog::warn("{}", w);
  load::CommitTerrain(files, &outcome);
  spdlog::info("{}: {}", files.output, outcome.summary);
  for (const std::string& m : edit::UnmetMessages(outcome.edit)) {
    spdlog::warn("{}: warning: {}", files.terrain, m);
  }
  return outcome.exit;
}

}  // namespace

void AddTerrain(CLI::App& app, Commands* commands) {
  auto files = std::make_shared<load::TerrainFiles>();
  CLI::App* cmd = app.add_subcommand(
      "terrain", "Walk a clip over a terrain: planted feet on the new ground, hips following");
  cmd->add_option("clip", files->clip, "BVH clip ('-' = standard input)")->required();
  cmd->add_option("--terrain", files->terrain,
                  "Terrain JSON: a height map (PGM/PNG) or a slope, steps or box")
      ->required();
  cmd->add_option("-o,--output", files->output, "Edited BVH ('-' = standard output)")->required();
  cmd->add_option("--report", files->report, "Per-contact report (JSON)");
  cmd->add_flag("--align-feet", files->options.align_feet,
                "Turn planted feet to the terrain's normal (default: as captured)");
  cmd->add_option("--roles", files->roles, "Role overrides {\"roles\": {...}}");
  cmd->add_option("--limits", files->limits, "Joint limits (data/joint_limits.json form)");
  AddPositionChannels(cmd, &files->position_channels);
  commands->push_back({cmd, [files] { return Run(*files); }});
}

}  // namespace mwarp::cli
