// `mwarp check`: a constraint file resolved on a clip and checked, without solving (cli.h).
#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "cli/cli.h"
#include "cli/common.h"
#include "constraints/constraints.h"
#include "edit/edit.h"
#include "load/load.h"

namespace mwarp::cli {

namespace {

struct Args {
  std::string clip;         // BVH file. Required.
  std::string constraints;  // constraint JSON (version 1). Required.
  std::string roles;        // --roles FILE, applied after the file's skeleton.roles
  std::optional<skeleton::PositionMode> position_channels;
  std::optional<int> k;  // --k, as edit takes it
  bool json = false;     // --json: print the resolved constraint file instead
  edit::Options checks;  // --out-of-range and --far-targets, as edit takes them
};

std::string VectorText(const Vec3& v) {
  return fmt::format("{:.6g} {:.6g} {:.6g}", v.x(), v.y(), v.z());
}

// "constraints[0]: right_hand at frame 120 (1.5 s), k 24 (0.2 s), offset 17.1 0 0 from head,
// orientation keep".
std::string ResolvedLine(const constraints::Constraint& c) {
  std::string s = fmt::format("{}: {} at frame {}", constraints::PathOf(c),
                              constraints::EffectorName(c.effector), c.frame);
  if (c.time) s += fmt::format(" ({:g} s)", *c.time);
  s += fmt::format(", k {}", c.k);
  if (c.k_seconds) s += fmt::format(" ({:g} s)", *c.k_seconds);
  s += c.hold ? std::string(", hold (its captured position)")
              : fmt::format(", {} {}", c.is_offset ? "offset" : "position", VectorText(c.target));
  if (c.relative_to) s += " from " + c.relative_to->name;
  if (c.orientation) {
    const Quat& q = *c.orientation;
    s += fmt::format(", orientation quaternion {:.6g} {:.6g} {:.6g} {:.6g}", q.w(), q.x(), q.y(),
                     q.z());
  } else if (c.relative) {
    s += c.relative->rotation.isZero(0.0)
             ? std::string(", orientation keep")
             : fmt::format(", orientation turned {} deg ({})",
                           VectorText(c.relative->rotation * kRadToDeg),
                           c.relative->parent_frame ? "parent" : "world");
  }
  if (c.elbow) s += ", elbow " + VectorText(*c.elbow);
  return s;
}

// What --json resolves beyond ResolveOnClip, on the captured pose of each constraint's frame, as
// `mwarp edit` resolves it (so edit gives the same bytes with either file): a hold becomes the
// effector joint's captured world position; a position relative_to a joint becomes that joint's
// captured world position plus it, when no constraint moves the root (edit takes the reference
// on the pose after the root moved, which only the solve knows; with root constraints relative_to
// is written as read).
void ResolveHoldsAndReferences(const figure::Figure& fig, constraints::ConstraintSet* set) {
  const bvh::Clip& clip = fig.clip();
  const skeleton::Skeleton& skel = fig.skeleton();
  const bool root_moves =
      std::any_of(set->constraints.begin(), set->constraints.end(),
                  [](const auto& c) { return c.effector == constraints::Effector::kRoot; });
  skeleton::Pose pose;
  int posed = -1;
  for (constraints::Constraint& c : set->constraints) {
    const bool reference = c.relative_to.has_value() && !root_moves;
    if (!c.hold && !reference) continue;
    if (posed != c.frame) {
      skeleton::ComputePose(skel, clip.Frame(c.frame), &pose);
      posed = c.frame;
    }
    if (c.hold) {
      const std::optional<figure::Role> role = constraints::EffectorRole(c.effector);
      const int j = role ? fig.roles()[*role] : 0;
      c.hold = false;
      c.is_offset = false;
      c.target = pose.p_world[static_cast<std::size_t>(j)];
    }
    if (reference) {
      const int ref = c.relative_to->role ? fig.roles()[*c.relative_to->role] : 0;
      c.target = pose.p_world[static_cast<std::size_t>(ref)] + c.target;
      c.relative_to.reset();
    }
  }
}

// Parses clip and constraints, applies skeleton.roles then --roles, resolves the file on the clip
// as edit does (times, k_seconds, height units; then --k), runs constraints::CheckAgainstClip and
// prints a summary line, the scale it resolved with and one line per constraint as resolved
// (frame, k, target in file units); with --json the resolved file (constraints::ToJson, holds and
// references resolved: ResolveHoldsAndReferences) instead.
ExitCode Run(const Args& options) {
  const bvh::Clip clip = load::ReadClip(options.clip);
  LogClipWarnings(clip);
  constraints::ConstraintSet set = load::ReadConstraints(options.constraints);
  const bool height_units = set.units == constraints::Units::kHeight;
  const constraints::Axes axes = set.axes;
  const figure::Figure fig(clip, FigureSpec(options.position_channels, set.role_overrides,
                                            options.constraints, options.roles));
  const constraints::ClipScale scale = edit::ScaleOf(fig);
  constraints::ResolveOnClip(scale, &set, options.checks.out_of_range);
  constraints::ApplyDefaultK(options.k, &set);
  constraints::CheckAgainstClip(set, clip.num_frames, fig.roles(), fig.skeleton());
  for (const std::string& w : edit::FarTargets(fig, set)) {
    if (options.checks.far_targets_error) {
      throw InputError(set.source, 0, 0, w + " (on " + clip.source + "; --far-targets error)");
    }
    spdlog::warn("{}: warning: {} (on {})", set.source, w, clip.source);
  }
  for (const constraints::ConstraintSet::OutOfRangeKey& k : set.out_of_range) {
    spdlog::warn("{}: warning: {} ({} at frame {}{}) is past the clip's end (frame {}): {}",
                 set.source, k.path, constraints::EffectorName(k.effector), k.frame,
                 k.time ? fmt::format(", {:g} s", *k.time) : "", clip.num_frames - 1,
                 k.skipped ? "skipped" : fmt::format("clamped to frame {}", k.clamped_to));
  }
  if (options.json) {
    ResolveHoldsAndReferences(fig, &set);
    WriteStdout(constraints::ToJson(set));
    return ExitCode::kOk;
  }

  std::map<constraints::Effector, int> per_effector;
  int first = 0, last = 0;
  for (std::size_t i = 0; i < set.constraints.size(); ++i) {
    const constraints::Constraint& c = set.constraints[i];
    ++per_effector[c.effector];
    first = i == 0 ? c.frame : std::min(first, c.frame);
    last = i == 0 ? c.frame : std::max(last, c.frame);
  }
  std::string effectors;
  for (const auto& [e, n] : per_effector) {
    effectors +=
        fmt::format("{}{} {}", effectors.empty() ? "" : ", ", constraints::EffectorName(e), n);
  }
  std::string out =
      fmt::format("{}: ok: {} constraint{} on {} ({} frames)", set.source, set.constraints.size(),
                  set.constraints.size() == 1 ? "" : "s", clip.source, clip.num_frames);
  if (!set.constraints.empty()) {
    out += fmt::format(", frames {}..{}, effectors: {}", first, last, effectors);
  }
  const figure::BodyMeasures& body = fig.measures();
  const std::string axes_text =
      axes == constraints::Axes::kWorld ? std::string("world (the clip's own)")
      : axes == constraints::Axes::kUp
          ? fmt::format("up (file +Y = the clip's up axis {})", body.up_label)
          : fmt::format(
                "figure (file +X = the figure's left, +Y = the clip's up axis {}, +Z = "
                "its forward, at each key's frame)",
                body.up_label);
  out += fmt::format(
      "\nresolved on {}: lengths {} (figure height {:.6g} file units), axes {}, frame time {:g} s "
      "({:.6g} fps)\n",
      clip.source, height_units ? "in heights, x the figure's height" : "in file units",
      scale.height, axes_text, clip.frame_time, 1.0 / clip.frame_time);
  for (const constraints::Constraint& c : set.constraints) out += "  " + ResolvedLine(c) + "\n";
  WriteStdout(out);
  return ExitCode::kOk;
}

}  // namespace

void AddCheck(CLI::App& app, Commands* commands) {
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("check", "Validate a constraint file against a clip, without solving");
  cmd->add_option("clip", args->clip, "BVH clip")->required();
  cmd->add_option("constraints", args->constraints, "Constraint file (JSON, version 1)")
      ->required();
  cmd->add_option("--roles", args->roles,
                  "Role overrides, applied after the constraint file's skeleton.roles");
  cmd->add_option("--k", args->k, "Radius of constraints without their own k, as edit takes it")
      ->check(NonNegativeInteger());
  cmd->add_flag("--json", args->json,
                "Print the file as resolved on the clip (frames, file units), a file edit takes");
  AddPositionChannels(cmd, &args->position_channels);
  AddConstraintChecks(cmd, &args->checks);
  commands->push_back({cmd, [args] { return Run(*args); }});
}

}  // namespace mwarp::cli
