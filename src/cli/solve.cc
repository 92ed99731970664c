// `mwarp solve`: one goal at one frame, solved and printed as JSON (cli.h AddSolve). The goal is
// an edit job with one constraint (k = 0) made from the flags.
#include <spdlog/fmt/fmt.h>

#include <array>
#include <cmath>
#include <initializer_list>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>

#include "cli/cli.h"
#include "cli/common.h"
#include "constraints/constraints.h"
#include "edit/edit.h"
#include "load/load.h"
#include "report/report.h"

namespace mwarp::cli {

namespace {

struct Args {
  // The clip, --roles, --limits and the options (swivel, soft reach, position channels).
  load::EditFiles files;
  int frame = 0;                                  // --frame F, 0-based
  std::string effector;                           // --effector left_hand|right_hand|root|...
  std::optional<std::array<double, 3>> position;  // --position X Y Z (world, file units)
  std::optional<std::array<double, 3>> offset;    // --offset X Y Z (added to the current position)
  std::optional<std::array<double, 4>> quaternion;  // --quaternion W X Y Z (world orientation)
  std::optional<std::array<double, 3>> euler_deg;   // --euler A B C with --order (default ZXY)
  std::string order = "ZXY";
  std::optional<std::array<double, 3>> elbow;  // --elbow X Y Z (world)
};

// The report's constraint record and the new values of every channel that changed, as JSON on
// standard output. kOk when met, kUnreachable otherwise.
ExitCode Run(const Args& options) {
  const bool orientation = options.quaternion || options.euler_deg;
  if (!options.position && !options.offset && !orientation) {
    throw UsageError(
        "mwarp solve: give a target: --position X Y Z, --offset X Y Z, or an orientation alone "
        "(--quaternion W X Y Z or --euler A B C)");
  }
  ValidateEditOptions(options.files.options);
  const bvh::Clip clip = load::ReadClip(options.files.clip);
  // The command line becomes a one-constraint file, validated like any other.
  nlohmann::json c = {{"frame", options.frame}, {"effector", options.effector}, {"k", 0}};
  if (options.position) c["position"] = *options.position;
  if (options.offset) c["offset"] = *options.offset;
  if (options.quaternion) c["orientation"] = {{"quaternion", *options.quaternion}};
  if (options.euler_deg) {
    c["orientation"] = {{"euler_deg", *options.euler_deg}, {"order", options.order}};
  }
  if (options.elbow) c["elbow"] = *options.elbow;
  const nlohmann::json file = {{"version", 1}, {"constraints", nlohmann::json::array({c})}};
  edit::Request request;
  request.clip = &clip;
  request.clip_name = options.files.clip;
  request.options = options.files.options;
  load::LoadOptionFiles(options.files, &request);
  request.keep_values = true;
  // The constraint is made from flags: an error names the flag, not a JSON path.
  edit::Outcome result;
  try {
    request.constraints = constraints::Parse(file.dump(), "mwarp solve");
    result = edit::Run(request);
  } catch (const InputError& e) {
    if (e.file() != "mwarp solve") throw;
    std::string m = e.message();
    for (const auto& [path, flag] : std::initializer_list<std::pair<std::string, std::string>>{
             {"constraints[0].orientation.quaternion", "--quaternion"},
             {"constraints[0].orientation.euler_deg", "--euler"},
             {"constraints[0].orientation.order", "--order"},
             {"constraints[0].orientation", "--quaternion/--euler"},
             {"constraints[0].position", "--position"},
             {"constraints[0].offset", "--offset"},
             {"constraints[0].elbow", "--elbow"},
             {"constraints[0].frame", "--frame"},
             {"constraints[0].effector", "--effector"}}) {
      if (m.starts_with(path)) {
        m = flag + m.substr(path.size());
        break;
      }
    }
    throw InputError("mwarp solve", 0, 0, m);
  }
  LogWarnings(result);

  nlohmann::ordered_json out;
  out["clip"] = options.files.clip;
  out["result"] = report::ConstraintToJson(result.record.constraint_records.at(0));
  nlohmann::ordered_json joints = nlohmann::ordered_json::object();
  const std::span<const double> before = clip.Frame(options.frame);
  const std::size_t nc = static_cast<std::size_t>(clip.num_channels);
  for (const bvh::Joint& j : clip.joints) {
    nlohmann::ordered_json channels = nlohmann::ordered_json::object();
    for (std::size_t i = 0; i < j.channels.size(); ++i) {
      const std::size_t ch = static_cast<std::size_t>(j.first_channel) + i;
      const double v = result.values[static_cast<std::size_t>(options.frame) * nc + ch];
      // Re-deriving Euler angles from a recomposed matrix moves an untouched channel by ~1e-13
      // degrees (2.01 -> 2.0099999999999993); only changes beyond 1e-9 (degrees or file units)
      // are changes.
      if (std::abs(v - before[ch]) > 1e-9) {
        channels[std::string(bvh::ChannelName(j.channels[i]))] = v;
      }
    }
    if (!channels.empty()) joints[j.name] = std::move(channels);
  }
  out["changed_channels"] = std::move(joints);
  WriteStdout(out.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n");
  return result.exit;
}

}  // namespace

void AddSolve(CLI::App& app, Commands* commands) {
  auto options = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "solve", "Solve one effector goal at one frame and print the result record as JSON");
  cmd->add_option("clip", options->files.clip, "BVH clip")->required();
  cmd->add_option("--frame", options->frame, "Frame, 0-based")
      ->required()
      ->check(NonNegativeInteger());
  cmd->add_option("--effector", options->effector,
                  "One of " + constraints::EffectorNames([](const auto&) { return true; }))
      ->required();
  // Vectors: "X Y Z" or "X,Y,Z", as the help shows them.
  auto* position =
      cmd->add_option("--position", options->position, "World target X Y Z")->delimiter(',');
  auto* offset =
      cmd->add_option("--offset", options->offset, "Offset X Y Z from the current position")
          ->delimiter(',');
  position->excludes(offset);
  auto* quaternion = cmd->add_option("--quaternion", options->quaternion,
                                     "World orientation as a quaternion W X Y Z")
                         ->delimiter(',');
  auto* euler = cmd->add_option("--euler", options->euler_deg,
                                "World orientation as Euler angles A B C in degrees (--order)")
                    ->delimiter(',');
  quaternion->excludes(euler);
  cmd->add_option("--order", options->order, "Euler order of --euler (default ZXY)")->needs(euler);
  cmd->add_option("--elbow", options->elbow, "Elbow position X Y Z to swivel towards (hands)")
      ->delimiter(',');
  cmd->add_option("--roles", options->files.roles, "Role overrides file");
  cmd->add_option("--limits", options->files.limits, "Joint limits file");
  AddEditOptions(cmd, &options->files.options, /*solve_only=*/true);
  commands->push_back({cmd, [options] { return Run(*options); }});
}

}  // namespace mwarp::cli
