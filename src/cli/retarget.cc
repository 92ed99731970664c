// `mwarp retarget`: a clip put on another character from files (cli.h AddRetarget;
// retarget/retarget.h).
#include "retarget/retarget.h"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>
#include <string>

#include "cli/cli.h"
#include "cli/common.h"
#include "load/load.h"

namespace mwarp::cli {

namespace {

// Retargets the clip onto the target's skeleton and writes the BVH (and the report, and the map)
// atomically. kOk, or kUnreachable when some hold was not met (written anyway). Refuses outputs
// that name an input (UsageError).
ExitCode Run(const load::RetargetFiles& files) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string m = files.options.Validate(); !m.empty()) {
    throw UsageError(AsFlagMessage(m));
  }
  load::CheckRetargetPaths(files);
  const load::LoadedRetarget loaded = load::LoadRetarget(files);
  retarget::Outcome outcome = retarget::Run(loaded.request);
  for (const std::string& w : outcome.warnings) spdlog::warn("{}", w);
  const std::string summary = outcome.summary_line;
  load::CommitRetarget(files, &outcome);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  spdlog::info("{}: {}, {:.1f} ms", files.output, summary, ms);
  return outcome.exit;
}

// A CLI11 option whose text a parser of retarget.h turns into a value.
template <class T, class Parse>
void AddChoice(CLI::App* cmd, const std::string& flag, T* target, Parse parse,
               const std::string& expected, const std::string& help) {
  cmd->add_option_function<std::string>(
         flag, [target, parse](const std::string& v) { *target = *parse(v); }, help)
      ->check(CLI::Validator(
          [parse, expected](std::string& v) -> std::string {
            return parse(v) ? "" : "expected " + expected + ", found '" + v + "'";
          },
          expected));
}

}  // namespace

void AddRetarget(CLI::App& app, Commands* commands) {
  auto f = std::make_shared<load::RetargetFiles>();
  retarget::Options& o = f->options;
  CLI::App* cmd = app.add_subcommand(
      "retarget", "Put a clip on another character: its skeleton, proportions and contacts");
  cmd->add_option("source", f->source, "BVH clip to retarget ('-' = standard input)")->required();
  cmd->add_option("--to", f->target,
                  "Any BVH of the target character: its HIERARCHY (and a frame as its pose)")
      ->required();
  cmd->add_option("-o,--output", f->output, "Retargeted BVH ('-' = standard output)")->required();
  cmd->add_option("--report", f->report,
                  "Report per frame and foot, per effector, mapping and poses: R.json or R.csv");
  cmd->add_option("--map", f->map, "Reuse the decisions of an earlier run (--write-map)");
  cmd->add_option("--write-map", f->write_map,
                  "Write every decision (roles, joint rules and shares, poses, scale) as JSON");
  cmd->add_option("--source-roles", f->source_roles,
                  "Role overrides of the source {\"roles\": {...}}");
  cmd->add_option("--target-roles", f->target_roles,
                  "Role overrides of the target {\"roles\": {...}}");
  AddChoice(cmd, "--source-pose", &o.source_pose, retarget::ParsePoseChoice,
            "auto, rest or a frame",
            "The source's reference pose: auto (default), rest, or a frame number");
  AddChoice(cmd, "--target-pose", &o.target_pose, retarget::ParsePoseChoice,
            "auto, rest or a frame",
            "The target's reference pose: auto (default), rest, or a frame number");
  AddChoice(cmd, "--scale", &o.scale, retarget::ParseScaleChoice, "auto, none or a factor > 0",
            "Root travel and holds: auto (by the legs, default), none, or a factor");
  AddChoice(cmd, "--fps", &o.fps, retarget::ParseFpsChoice,
            "source, target or frames per second in (0, 1000]",
            "Frame rate written: source (default, no resampling), target, or N fps");
  cmd->add_option_function<std::string>(
         "--contacts",
         [f](const std::string& v) { f->options.contacts = *ValueOf(retarget::kContactsModes, v); },
         "Source foot contacts held on the target: keep (default) or off")
      ->check(CLI::IsMember(Names(retarget::kContactsModes)));
  cmd->add_option_function<std::string>(
         "--hands",
         [f](const std::string& v) { f->options.hands = *ValueOf(retarget::kHandsModes, v); },
         "Hand goals on every frame: off (default), body or world")
      ->check(CLI::IsMember(Names(retarget::kHandsModes)));
  cmd->add_option("--hold-seconds", o.hold_seconds,
                  "Radius over which the holds fade in and out, seconds (default 0.2)");
  cmd->add_option("--limits", f->limits, "Joint limits file (data/joint_limits.json form)");
  AddPositionChannels(cmd, &f->position_channels);
  commands->push_back({cmd, [f] { return Run(*f); }});
}

}  // namespace mwarp::cli
