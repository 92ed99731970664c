// `mwarp terrain`: the terrain walk from files (cli.h AddTerrain; terrain/terrain.h).
#include "terrain/terrain.h"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "cli/cli.h"
#include "cli/common.h"
#include "edit/edit.h"
#include "load/load.h"
#include "plot/plot.h"

namespace mwarp::cli {

namespace {

// Walks the clip over a terrain (terrain.h): feet planted on the new ground at every contact,
// hips following, swing feet clearing it, the upper body as captured; writes the BVH (and the
// report) atomically. A terrain at the clip's own ground writes the input unchanged. kOk, or
// kUnreachable when some key was not met (output written anyway). Refuses outputs that name an
// input (UsageError).
// The walk's page (plot.h): both clips, one row per planted contact read back from the walk's
// own report (as `mwarp plot --report` reads it: the same page), and both ankles' paths.
std::string TerrainPage(const load::TerrainFiles& files, const load::LoadedTerrain& loaded,
                        const terrain::Outcome& outcome) {
  const bvh::Clip& clip = *loaded.clip;
  const terrain::Request& request = loaded.request;
  figure::Spec spec;
  spec.position_channels = request.position_channels;
  if (request.roles) spec.roles.push_back({*request.roles, request.roles_source, "roles"});
  if (request.limits) spec.limits = *request.limits;
  const figure::Figure fig(clip, spec);
  plot::Request page;
  page.original_name = files.clip;
  page.edited_name = files.output;
  page.report_name = files.report;
  page.figure = &fig;
  page.original = clip.values;
  page.edited = outcome.plan.identity ? std::span<const double>(clip.values)
                                      : std::span<const double>(outcome.edit.values);
  const std::string source = files.report.empty() ? files.output : files.report;
  page.report = plot::ParseReport(outcome.report, source);
  page.keys = plot::KeysFromReport(*page.report, fig.skeleton(), clip.num_frames, source);
  for (const auto& [role, name] : {std::pair{figure::Role::kLeftAnkle, "left_foot"},
                                   std::pair{figure::Role::kRightAnkle, "right_foot"}}) {
    if (fig.roles()[role] >= 0) page.paths.push_back({fig.roles()[role], name});
  }
  return plot::Run(page).html;
}

ExitCode Run(const load::TerrainFiles& files, const std::string& plot_path) {
  load::CheckTerrainPaths(files, {{"--plot", plot_path}});
  const load::LoadedTerrain loaded = load::LoadTerrain(files);
  terrain::Outcome outcome = terrain::Run(loaded.request);
  for (const std::string& w : outcome.warnings) spdlog::warn("{}", w);
  std::vector<std::pair<std::string, std::string>> page;
  if (!plot_path.empty()) page.emplace_back(plot_path, TerrainPage(files, loaded, outcome));
  load::CommitTerrain(files, &outcome, std::move(page));
  spdlog::info("{}: {}", files.output, outcome.summary);
  for (const std::string& m : edit::UnmetMessages(outcome.edit)) {
    spdlog::warn("{}: warning: {}", files.terrain, m);
  }
  return outcome.exit;
}

}  // namespace

void AddTerrain(CLI::App& app, Commands* commands) {
  auto files = std::make_shared<load::TerrainFiles>();
  auto plot_path = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "terrain", "Walk a clip over a terrain: planted feet on the new ground, hips following");
  cmd->add_option("clip", files->clip, "BVH clip ('-' = standard input)")->required();
  cmd->add_option("--terrain", files->terrain,
                  "Terrain JSON: a height map (PGM/PNG) or a slope, steps or box")
      ->required();
  cmd->add_option("-o,--output", files->output, "Edited BVH ('-' = standard output)")->required();
  cmd->add_option("--report", files->report, "Per-contact report (JSON)");
  cmd->add_option("--plot", *plot_path,
                  "Also write the walk's page: one self-contained HTML file (as mwarp plot of "
                  "the output and the report)");
  cmd->add_flag("--align-feet", files->options.align_feet,
                "Turn planted feet to the terrain's normal (default: as captured)");
  cmd->add_option("--roles", files->roles, "Role overrides {\"roles\": {...}}");
  cmd->add_option("--limits", files->limits, "Joint limits (data/joint_limits.json form)");
  AddPositionChannels(cmd, &files->position_channels);
  commands->push_back({cmd, [files, plot_path] { return Run(*files, *plot_path); }});
}

}  // namespace mwarp::cli
