// `mwarp pose`: world positions and orientations of joints at frames (cli.h AddPose).
#include <spdlog/fmt/fmt.h>

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cli/cli.h"
#include "cli/common.h"
#include "constraints/constraints.h"
#include "core/euler.h"
#include "core/text.h"
#include "figure/roles.h"
#include "load/load.h"

namespace mwarp::cli {

namespace {

struct Args {
  std::string clip;  // BVH clip, "-" = standard input. Required.
  // Which frames (at most one of the three; none = frame 0): --frame F, --frames A:B (inclusive),
  // A: or A:B:S (ParseRange), --time T (seconds: the frame nearest T / frame time).
  std::optional<int> frame;
  std::optional<std::string> frames;
  std::optional<double> time;
  // --joints A,B: these joints only (joint, role or effector names); empty = all
  std::vector<std::string> joints;
  bool effectors = false;       // --effectors: one row per mapped effector instead of joints
  std::string format = "text";  // --json, --csv: "json" | "csv" | "text"
  std::string roles;            // --roles FILE (for --effectors)
  std::optional<skeleton::PositionMode> position_channels;
};

struct Row {
  // --effectors, or an effector or role name in --joints: that name; else empty.
  std::string effector;
  int joint = 0;
  bool role = false;  // `effector` is a role key ("right_wrist"): JSON key "role"
};

// Frames first, first + step, ... up to last (inclusive).
struct Frames {
  int first = 0;
  int last = 0;
  int step = 1;
};

// "A:B" (inclusive, A <= B), "A:" (A to the last frame) or "A:B:S" / "A::S" (every S-th frame
// from A, S >= 1), A and B within [0, frames).
Frames ParseRange(const std::string& text, int frames) {
  auto number = [](std::string_view s, int* out) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
    return r.ec == std::errc() && r.ptr == s.data() + s.size() && !s.empty();
  };
  const std::string_view t = text;
  const std::size_t colon = t.find(':');
  const std::size_t second = colon == std::string_view::npos ? colon : t.find(':', colon + 1);
  Frames out;
  out.last = frames - 1;
  bool ok = colon != std::string_view::npos && number(t.substr(0, colon), &out.first);
  if (ok) {
    const std::string_view b = t.substr(
        colon + 1, second == std::string_view::npos ? std::string_view::npos : second - colon - 1);
    if (!b.empty()) ok = number(b, &out.last);
    if (ok && second != std::string_view::npos) {
      ok = number(t.substr(second + 1), &out.step) && out.step >= 1;
    }
    // "A:" needs no B; "A:B" and "A:B:S" need A <= B.
    ok = ok && (b.empty() || out.first <= out.last);
  }
  if (!ok) {
    throw UsageError("--frames " + text +
                     ": expected A:B, A: or A:B:S, frame numbers with A <= B and a step S >= 1");
  }
  if (out.first < 0 || out.first >= frames || out.last >= frames) {
    throw UsageError(
        fmt::format("--frames {}: the clip has {} frames (0..{})", text, frames, frames - 1));
  }
  return out;
}

Frames ChosenFrames(const Args& o, const bvh::Clip& clip) {
  const int given = (o.frame ? 1 : 0) + (o.frames ? 1 : 0) + (o.time ? 1 : 0);
  if (given > 1) throw UsageError("mwarp pose: give at most one of --frame, --frames and --time");
  const int n = clip.num_frames;
  if (n == 0) throw UsageError("mwarp pose: " + clip.source + " has no frames");
  if (o.frames) return ParseRange(*o.frames, n);
  int f = o.frame.value_or(0);
  std::string what = fmt::format("--frame {}", f);
  if (o.time) {
    const double x = *o.time / clip.frame_time;
    if (!std::isfinite(x) || std::abs(x) > 1e9) {
      throw UsageError(fmt::format("--time {}: not a time within the clip", *o.time));
    }
    f = static_cast<int>(std::lround(x));
    what = fmt::format("--time {} (frame {} at {} s per frame)", *o.time, f, clip.frame_time);
  }
  if (f < 0 || f >= n) {
    throw UsageError(fmt::format("{}: the clip has {} frames (0..{}, {} s)", what, n, n - 1,
                                 (n - 1) * clip.frame_time));
  }
  return {f, f, 1};
}

std::vector<Row> ChosenRows(const Args& o, const figure::Figure& fig) {
  const skeleton::Skeleton& skel = fig.skeleton();
  std::vector<Row> rows;
  if (o.effectors && !o.joints.empty()) {
    throw UsageError("mwarp pose: give --joints or --effectors, not both");
  }
  if (o.effectors) {
    const figure::RoleMap& map = fig.roles();
    for (const constraints::EffectorInfo& e : constraints::Effectors()) {
      const int j = e.roles.empty() ? 0 : map[e.roles.back()];
      if (j >= 0) rows.push_back({std::string(e.name), j, false});
    }
    return rows;
  }
  if (o.joints.empty()) {
    for (int j = 0; j < skel.size(); ++j) rows.push_back({"", j, false});
    return rows;
  }
  // A joint's own name first; else a role key ("right_wrist") or an effector ("right_hand", on
  // its joint).
  for (const std::string& name : o.joints) {
    const int j = fig.clip().FindJoint(name);
    if (j >= 0) {
      rows.push_back({"", j, false});
      continue;
    }
    std::optional<figure::Role> role = figure::RoleFromKey(name);
    bool effector = false;
    if (!role) {
      for (const constraints::EffectorInfo& e : constraints::Effectors()) {
        if (e.name != name) continue;
        effector = true;
        if (e.roles.empty()) {
          rows.push_back({name, 0, false});  // root
        } else {
          role = e.roles.back();
        }
      }
      if (effector && !role) continue;
    }
    if (role) {
      const int rj = fig.roles()[*role];
      if (rj < 0) {
        throw UsageError("--joints: the role " + std::string(figure::RoleKey(*role)) +
                         " is not mapped in " + fig.clip().source +
                         " (mwarp info lists the roles; --roles FILE maps it)");
      }
      rows.push_back({name, rj, !effector});
      continue;
    }
    std::vector<std::string> known;
    for (const bvh::Joint& joint : fig.clip().joints) known.push_back(joint.name);
    for (int r = 0; r < figure::kNumRoles; ++r) {
      known.emplace_back(figure::RoleKey(static_cast<figure::Role>(r)));
    }
    for (const constraints::EffectorInfo& e : constraints::Effectors()) {
      known.emplace_back(e.name);
    }
    throw UsageError("--joints: no joint '" + name + "' in " + fig.clip().source +
                     DidYouMean(name, known) + " (joint names, role or effector names)");
  }
  return rows;
}

// A CSV field: quoted, with quotes doubled (joint names may hold spaces, commas or quotes), and
// neutralised when a spreadsheet would read it as a formula (core/text.h CsvText).
std::string CsvField(const std::string& s) { return CsvText(s, /*always=*/true); }

// The world position and orientation (quaternion w x y z, and Euler angles in the joint's own
// channel order, degrees) of every joint, the chosen joints or the effectors' joints at the chosen
// frames, by the FK the report uses (skeleton.h), in file units. Text, JSON or one CSV table on
// standard output. kOk; a frame outside the clip or an unknown joint is a UsageError.
ExitCode Run(const Args& options) {
  const bvh::Clip clip = load::ReadClip(options.clip);
  LogClipWarnings(clip);
  // The --roles file is read only for --effectors and --joints (joint names need no roles, role
  // names do).
  const bool roles = options.effectors || !options.joints.empty();
  const figure::Figure fig(
      clip, FigureSpec(options.position_channels, {}, "", roles ? options.roles : ""));
  const skeleton::Skeleton& skel = fig.skeleton();
  const Frames chosen = ChosenFrames(options, clip);
  const std::vector<Row> rows = ChosenRows(options, fig);

  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  std::string csv =
      "frame,time,effector,joint,x,y,z,qw,qx,qy,qz,order,euler0_deg,euler1_deg,"
      "euler2_deg\n";
  std::string text;
  const bool json = options.format == "json", csv_out = options.format == "csv";
  const bool text_out = !json && !csv_out;
  // Text: one header row naming the columns, then each frame's rows.
  if (text_out) {
    text += fmt::format("  {:<16} {:>11} {:>11} {:>11}   q {:>9} {:>9} {:>9} {:>9}   {}\n", "joint",
                        "x", "y", "z", "w", "x", "y", "z", "order euler_deg");
  }
  skeleton::Pose pose;
  for (int f = chosen.first; f <= chosen.last; f += chosen.step) {
    skeleton::ComputePose(skel, clip.Frame(f), &pose);
    const double t = f * clip.frame_time;
    nlohmann::ordered_json joints = nlohmann::ordered_json::array();
    if (text_out) text += fmt::format("frame {} ({:.6g} s)\n", f, t);
    for (const Row& r : rows) {
      const auto j = static_cast<std::size_t>(r.joint);
      const Vec3& p = pose.p_world[j];
      const Mat3& rot = pose.world_R_joint[j];
      Quat q(rot);
      q.normalize();
      if (q.w() < 0) q.coeffs() = -q.coeffs();  // one of the two signs: w >= 0
      const std::string& name = skel.joint(r.joint).name;
      const std::optional<EulerOrder>& order = skel.joint(r.joint).euler_order;
      Vec3 e = Vec3::Zero();
      if (order) e = MatrixToEuler(*order, rot) * kRadToDeg;
      if (json) {
        nlohmann::ordered_json row;
        if (!r.effector.empty()) row[r.role ? "role" : "effector"] = r.effector;
        row["joint"] = name;
        row["position"] = {p.x(), p.y(), p.z()};
        row["quaternion"] = {q.w(), q.x(), q.y(), q.z()};
        row["order"] = order ? nlohmann::ordered_json(order->ToString()) : nullptr;
        row["euler_deg"] = order ? nlohmann::ordered_json({e.x(), e.y(), e.z()}) : nullptr;
        joints.push_back(std::move(row));
      } else if (csv_out) {
        csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}", f, t, r.effector, CsvField(name),
                           p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z(),
                           order ? order->ToString() : std::string());
        csv += order ? fmt::format(",{},{},{}\n", e.x(), e.y(), e.z()) : std::string(",,,\n");
      } else {
        text += fmt::format(
            "  {:<16} {:>11.6g} {:>11.6g} {:>11.6g}   q {:>9.6f} {:>9.6f} {:>9.6f} {:>9.6f}",
            r.effector.empty() ? name : r.effector + " " + name, p.x(), p.y(), p.z(), q.w(), q.x(),
            q.y(), q.z());
        text += order ? fmt::format("   {} {:.6g} {:.6g} {:.6g}\n", order->ToString(), e.x(), e.y(),
                                    e.z())
                      : std::string("\n");
      }
    }
    if (json) frames.push_back({{"frame", f}, {"time", t}, {"joints", std::move(joints)}});
  }
  if (json) {
    nlohmann::ordered_json out;
    out["clip"] = clip.source;
    out["units"] = "file";
    out["frame_time"] = clip.frame_time;
    out["frames"] = std::move(frames);
    WriteStdout(out.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n");
  } else if (csv_out) {
    WriteStdout(csv);
  } else {
    WriteStdout(text);
  }
  return ExitCode::kOk;
}

}  // namespace

void AddPose(CLI::App& app, Commands* commands) {
  auto options = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "pose", "World position and orientation of joints at frames (for authoring targets)");
  cmd->add_option("clip", options->clip, "BVH clip ('-' = standard input)")->required();
  cmd->add_option("--frame", options->frame, "Frame, 0-based (default 0)");
  cmd->add_option("--frames", options->frames,
                  "Frames A:B (inclusive), A: (to the end) or A:B:S (every S-th): a trajectory");
  cmd->add_option("--time", options->time, "Time in seconds: the nearest frame");
  cmd->add_option("--joints", options->joints,
                  "These joints only, comma-separated: joint names, role names (right_wrist) or "
                  "effector names (right_hand)")
      ->delimiter(',');
  cmd->add_flag("--effectors", options->effectors,
                "One row per effector (left_hand ... root) on its joint, instead of joints");
  cmd->add_flag_callback(
      "--json", [options] { options->format = "json"; }, "Print JSON");
  cmd->add_flag_callback(
      "--csv", [options] { options->format = "csv"; },
      "Print one CSV table (a row per frame and joint)");
  cmd->add_option("--roles", options->roles, "Role overrides (for --effectors and role names)");
  AddPositionChannels(cmd, &options->position_channels);
  commands->push_back({cmd, [options] { return Run(*options); }});
}

}  // namespace mwarp::cli
