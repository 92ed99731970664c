// `mwarp contacts`: foot contacts and ground of a clip (cli.h AddContacts; contacts.h).
#include "contacts/contacts.h"

#include <spdlog/fmt/fmt.h>

#include <memory>
#include <optional>
#include <string>

#include "cli/cli.h"
#include "cli/common.h"
#include "load/load.h"

namespace mwarp::cli {

namespace {

struct Args {
  std::string clip;             // BVH clip, "-" = standard input. Required.
  std::string format = "text";  // --json, --csv: "json" | "csv" | "text"
  // --height-share, --speed-share, --min-duration, --max-gap (contacts.h Options; defaults there).
  std::optional<double> height_share, speed_share, min_duration, max_gap;
  std::string roles;  // --roles FILE
  std::optional<skeleton::PositionMode> position_channels;
};

std::string AsText(const bvh::Clip& clip, const contacts::Result& r) {
  std::string text = fmt::format(
      "{}: {} contacts; ground: plane at {:.6g} along {} (per-contact spread {:.3g}); "
      "thresholds: height {:.4g}, speed {:.4g}/s (figure height {:.6g})\n",
      clip.source, r.contacts.size(), r.ground.height, r.ground.up_label, r.ground.spread,
      r.height_threshold, r.speed_threshold, r.figure_height);
  for (const contacts::Contact& c : r.contacts) {
    text += fmt::format("  {:<10} frames {:>5}..{:<5} at {:.6g} {:.6g} {:.6g}  ground {:.6g}\n",
                        contacts::PartName(c.part), c.start, c.end, c.position.x(), c.position.y(),
                        c.position.z(), c.ground_height);
  }
  return text;
}

// The foot (and toe) contacts of a clip and its ground (contacts.h), as text, JSON or CSV on
// standard output. kOk; unmapped ankles: InputError; bad thresholds: UsageError.
ExitCode Run(const Args& args) {
  contacts::Request request;
  contacts::Options& o = request.options;
  if (args.height_share) o.height_share = *args.height_share;
  if (args.speed_share) o.speed_share = *args.speed_share;
  if (args.min_duration) o.min_duration = *args.min_duration;
  if (args.max_gap) o.max_gap = *args.max_gap;
  if (const std::string m = o.Validate(); !m.empty()) throw UsageError(AsFlagMessage(m));
  const bvh::Clip clip = load::ReadClip(args.clip);
  LogClipWarnings(clip);
  request.clip = &clip;
  request.position_channels = args.position_channels;
  if (!args.roles.empty()) {
    request.roles = load::ReadRoles(args.roles);
    request.roles_source = args.roles;
  }
  const contacts::Outcome out = contacts::Run(request);
  const skeleton::Skeleton& skel = out.figure->skeleton();
  if (args.format == "json") {
    WriteStdout(contacts::ToJson(out.result, skel, clip.source));
  } else if (args.format == "csv") {
    WriteStdout(contacts::ToCsv(out.result, skel));
  } else {
    WriteStdout(AsText(clip, out.result));
  }
  return ExitCode::kOk;
}

}  // namespace

void AddContacts(CLI::App& app, Commands* commands) {
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "contacts", "Foot and toe contacts of a clip (spans, planted poses) and its ground");
  cmd->add_option("clip", args->clip, "BVH clip ('-' = standard input)")->required();
  cmd->add_flag_callback(
      "--json", [args] { args->format = "json"; }, "Print JSON");
  cmd->add_flag_callback(
      "--csv", [args] { args->format = "csv"; }, "Print one CSV row per contact");
  cmd->add_option("--height-share", args->height_share,
                  "Height above the resting level, share of the figure's height (default 0.03)");
  cmd->add_option("--speed-share", args->speed_share,
                  "Speed, figure heights per second (default 0.5)");
  cmd->add_option("--min-duration", args->min_duration, "Shortest contact, seconds (default 0.05)");
  cmd->add_option("--max-gap", args->max_gap,
                  "Longest gap joined into one contact, seconds (default 0.04)");
  cmd->add_option("--roles", args->roles, "Role overrides {\"roles\": {...}}");
  AddPositionChannels(cmd, &args->position_channels);
  commands->push_back({cmd, [args] { return Run(*args); }});
}

}  // namespace mwarp::cli
