// `mwarp contacts`: foot contacts and ground of a clip (cli.h, RunContacts; contacts.h).
#include "contacts/contacts.h"

#include <spdlog/fmt/fmt.h>

#include <string>

#include "cli/cli.h"

namespace mwarp::cli {

ExitCode RunContacts(const ContactsOptions& options) {
  const bvh::Clip clip = bvh::ReadFile(options.clip_path);
  LogClipWarnings(clip);
  const figure::Figure fig(clip, FigureSpec(options.position_channels, {}, "", options.roles_path));
  const skeleton::Skeleton& skel = fig.skeleton();
  contacts::Options o;
  if (options.height_share) o.height_share = *options.height_share;
  if (options.speed_share) o.speed_share = *options.speed_share;
  if (options.min_duration) o.min_duration = *options.min_duration;
  if (options.max_gap) o.max_gap = *options.max_gap;
  if (const std::string m = o.Validate(); !m.empty()) throw UsageError("mwarp contacts: " + m);
  const contacts::Result r = contacts::Find(fig, o);
  if (options.format == "json") {
    WriteStdout(contacts::ToJson(r, skel, clip.source));
  } else if (options.format == "csv") {
    WriteStdout(contacts::ToCsv(r, skel));
  } else {
    std::string text = fmt::format(
        "{}: {} contacts; ground: plane at {:.6g} along {} (per-contact spread {:.3g}); "
        "thresholds: height {:.4g}, speed {:.4g}/s (figure height {:.6g})\n",
        clip.source, r.contacts.size(), r.ground.height, r.ground.up_label, r.ground.spread,
        r.height_threshold, r.speed_threshold, r.figure_height);
    for (const contacts::Contact& c : r.contacts) {
      text += fmt::format("  {:<10} frames {:>5}..{:<5} at {:.6g} {:.6g} {:.6g}  ground {:.6g}\n",
                          contacts::PartName(c.part), c.start, c.end, c.position.x(),
                          c.position.y(), c.position.z(), c.ground_height);
    }
    WriteStdout(text);
  }
  return ExitCode::kOk;
}

}  // namespace mwarp::cli
