// `mwarp terrain`: the terrain walk (cli.h, RunTerrain; terrain/terrain.h).
#include "terrain/terrain.h"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <string>

#include "cli/cli.h"
#include "ground/ground.h"
#include "io/io.h"

namespace mwarp::cli {

ExitCode RunTerrain(const TerrainOptions& options) {
  for (const auto& [output, what] :
       {std::pair{&options.output_path, "-o"}, std::pair{&options.report_path, "--report"}}) {
    if (output->empty() || *output == "-") continue;
    for (const std::string* in :
         {&options.clip_path, &options.terrain_path, &options.roles_path, &options.limits_path}) {
      if (!in->empty() && *in != "-" && (*in == *output || io::SameFile(*in, *output))) {
        throw UsageError(std::string(what) + " would overwrite the input '" + *in +
                         "'; choose another output path");
      }
    }
  }
  if (!options.report_path.empty() && options.report_path == options.output_path) {
    throw UsageError("-o and --report name the same file '" + options.report_path + "'");
  }
  const bvh::Clip clip = bvh::ReadFile(options.clip_path);
  terrain::TerrainRequest request;
  request.clip = &clip;
  request.ground = ground::ReadFile(options.terrain_path);
  request.terrain_source = options.terrain_path;
  request.plan.align_feet = options.align_feet;
  if (!options.roles_path.empty()) {
    request.roles =
        figure::ParseRolesFile(io::ReadWholeFile(options.roles_path), options.roles_path);
    request.roles_source = options.roles_path;
  }
  if (!options.limits_path.empty()) {
    request.limits =
        figure::ParseJointLimits(io::ReadWholeFile(options.limits_path), options.limits_path);
    request.limits_source = options.limits_path;
  }
  request.position_channels = options.position_channels;
  request.output_name = options.output_path;
  terrain::TerrainOutcome outcome = terrain::RunTerrain(request);
  for (const std::string& w : outcome.warnings) spdlog::warn("{}", w);
  io::AtomicOutputs out;
  out.Add(options.output_path, outcome.bvh.Views());
  if (!options.report_path.empty()) out.Add(options.report_path, std::move(outcome.report));
  out.Commit();
  spdlog::info("{}: {}", options.output_path, outcome.summary);
  for (const std::string& m : edit::UnmetMessages(outcome.edit)) {
    spdlog::warn("{}: warning: {}", options.terrain_path, m);
  }
  return outcome.exit;
}

}  // namespace mwarp::cli
