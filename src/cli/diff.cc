// `mwarp diff`: two clips compared by structure, world joint and End Site positions, world joint
// orientations and optionally channel values (cli.h AddDiff; the comparison: compare/compare.h).
#include <memory>
#include <string>

#include "cli/cli.h"
#include "cli/common.h"
#include "compare/compare.h"
#include "load/load.h"

namespace mwarp::cli {

namespace {

struct Args {
  std::string a, b;  // the two clips. Required.
  compare::Options compare;
  bool json = false;                                        // --json
  std::optional<skeleton::PositionMode> position_channels;  // for both clips (A's reading)
};

// kOk when the clips are the same within the tolerances, kDifferent otherwise (compare.h).
ExitCode Run(const Args& options) {
  if (const std::string error = options.compare.Validate(); !error.empty()) {
    throw UsageError(AsFlagMessage(error));
  }
  const bvh::Clip a = load::ReadClip(options.a);
  const bvh::Clip b = load::ReadClip(options.b);
  LogClipWarnings(a);
  LogClipWarnings(b);
  const figure::Figure fa(a, FigureSpec(options.position_channels, {}, "", ""));
  const compare::Outcome outcome = compare::Run(fa, b, options.compare);
  WriteStdout(options.json ? compare::Json(a, b, outcome) : compare::Text(a, outcome));
  return outcome.same ? ExitCode::kOk : ExitCode::kDifferent;
}

}  // namespace

void AddDiff(CLI::App& app, Commands* commands) {
  auto options = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "diff",
      "Compare two clips by structure, joint and End Site positions and joint orientations "
      "(exit 0 same, 1 different)");
  cmd->add_option("a", options->a, "First BVH clip")->required();
  cmd->add_option("b", options->b, "Second BVH clip")->required();
  cmd->add_option("--tolerance", options->compare.tolerance,
                  "Largest joint or End Site distance that counts as the same, file units "
                  "(default: 1e-9 x the figure's height)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--angle-tolerance", options->compare.angle_tolerance_degrees,
                  "Largest angle between a joint's world orientations that counts as the same, "
                  "degrees (default: 1e-6)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--channels", options->compare.channels,
                "Also compare channel values (rotation channels against --angle-tolerance, "
                "position channels against --tolerance)");
  cmd->add_flag("--json", options->json, "Print one JSON object");
  AddPositionChannels(cmd, &options->position_channels);
  commands->push_back({cmd, [options] { return Run(*options); }});
}

}  // namespace mwarp::cli
