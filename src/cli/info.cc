// `mwarp info`: a clip described (cli.h AddInfo): what it holds, then as text or JSON.
#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli/cli.h"
#include "cli/common.h"
#include "load/load.h"

namespace mwarp::cli {

namespace {

using figure::Role;
using Json = nlohmann::ordered_json;

struct Args {
  std::string clip;   // BVH file, "-" = standard input. Required.
  bool json = false;  // --json: one JSON object on standard output instead of text
  std::string roles;  // --roles FILE: {"roles": {...}} overrides; empty = none
  std::optional<skeleton::PositionMode> position_channels;  // --position-channels
};

struct Limb {
  const char* name;
  double upper;
  double lower;
};

std::vector<Limb> Limbs(const figure::BodyMeasures& m) {
  return {{"left_arm", m.upper_arm[0], m.lower_arm[0]},
          {"right_arm", m.upper_arm[1], m.lower_arm[1]},
          {"left_leg", m.upper_leg[0], m.lower_leg[0]},
          {"right_leg", m.upper_leg[1], m.lower_leg[1]}};
}

// What info says of a clip: its figure (roles, measures at frame 0 when it has frames) and the
// roles it could not map.
struct Described {
  const bvh::Clip& clip;
  const figure::Figure& figure;
  std::vector<Role> missing;
  std::optional<figure::BodyMeasures> measures;  // none without frames
};

Json JointsJson(const bvh::Clip& clip) {
  Json joints = Json::array();
  for (const bvh::Joint& bj : clip.joints) {
    Json e;
    e["name"] = bj.name;
    e["parent"] = bj.parent == kNoParent
                      ? Json(nullptr)
                      : Json(clip.joints[static_cast<std::size_t>(bj.parent)].name);
    Json ch = Json::array();
    for (bvh::Channel c : bj.channels) ch.push_back(bvh::ChannelName(c));
    e["channels"] = ch;
    joints.push_back(e);
  }
  return joints;
}

// How common clients read one group of joints' position channels (the ROOTs, or the others), and
// whether their readings differ on this clip. Blender 3.4's importer (io_anim_bvh) and Assimp's
// BVHLoader take the values as the joint's translation, replacing the OFFSET (Assimp axis by axis,
// an axis without a channel keeping the OFFSET's coordinate); three.js's BVHLoader adds the OFFSET
// to them. The readings differ only where a joint with position channels has a non-zero OFFSET
// coordinate on an axis with a channel (scripts/blender_position_check.py checks Blender by hand).
struct ClientReading {
  const char* group;  // "root" or "others"
  int joints = 0;     // joints of the group with position channels
  int example = -1;   // the first of them whose OFFSET makes the readings differ, or -1
  skeleton::PositionMode mwarp = skeleton::PositionMode::kAdd;  // mwarp's reading of the group
  bool differs() const { return example >= 0; }
};
constexpr skeleton::PositionMode kBlender = skeleton::PositionMode::kReplace;
constexpr skeleton::PositionMode kAssimp = skeleton::PositionMode::kReplace;
constexpr skeleton::PositionMode kThreeJs = skeleton::PositionMode::kAdd;

std::vector<ClientReading> ClientReadings(const bvh::Clip& clip,
                                          const skeleton::PositionPolicy& policy) {
  std::vector<ClientReading> out = {{"root", 0, -1, policy.root}, {"others", 0, -1, policy.others}};
  for (std::size_t i = 0; i < clip.joints.size(); ++i) {
    const bvh::Joint& j = clip.joints[i];
    ClientReading& r = out[j.parent == kNoParent ? 0 : 1];
    bool positions = false, differs = false;
    for (bvh::Channel c : j.channels) {
      if (bvh::IsRotation(c)) continue;
      positions = true;
      differs = differs || j.offset[bvh::AxisOf(c)] != 0.0;
    }
    if (positions) ++r.joints;
    if (differs && r.example < 0) r.example = static_cast<int>(i);
  }
  return out;
}

std::string ReadingText(const bvh::Clip& clip, const ClientReading& r) {
  if (r.joints == 0)
    return fmt::format("  {}: no position channels: every client reads the same\n", r.group);
  if (!r.differs()) {
    return fmt::format(
        "  {}: OFFSETs zero on the position channels' axes: every client reads the same\n",
        r.group);
  }
  const bvh::Joint& j = clip.joints[static_cast<std::size_t>(r.example)];
  return fmt::format(
      "  {}: Blender {}, Assimp {}, three.js {}; mwarp {} ({} has OFFSET {:g} {:g} {:g})\n",
      r.group, skeleton::PositionModeName(kBlender), skeleton::PositionModeName(kAssimp),
      skeleton::PositionModeName(kThreeJs), skeleton::PositionModeName(r.mwarp), j.name,
      j.offset.x(), j.offset.y(), j.offset.z());
}

std::string AsJson(const Described& d) {
  const bvh::Clip& clip = d.clip;
  const figure::RoleMap& map = d.figure.roles();
  const skeleton::PositionPolicy& policy = d.figure.skeleton().policy();
  Json j;
  j["file"] = clip.source;
  j["frames"] = clip.num_frames;
  j["declared_frames"] = clip.declared_frames;
  j["frame_time"] = clip.frame_time;
  j["joints"] = JointsJson(clip);
  Json r = Json::object();
  Json overridden = Json::array();
  for (int i = 0; i < figure::kNumRoles; ++i) {
    const Role role = static_cast<Role>(i);
    if (map[role] >= 0)
      r[std::string(figure::RoleKey(role))] = d.figure.skeleton().joint(map[role]).name;
    if (map.overridden[static_cast<std::size_t>(i)]) overridden.push_back(figure::RoleKey(role));
  }
  j["roles"] = r;
  Json miss = Json::array();
  for (Role role : d.missing) miss.push_back(figure::RoleKey(role));
  j["missing_roles"] = miss;
  j["overridden_roles"] = overridden;
  if (d.measures) {
    Json m;
    for (const Limb& l : Limbs(*d.measures)) {
      m[l.name] = {{"upper", l.upper}, {"lower", l.lower}, {"reach", l.upper + l.lower}};
    }
    m["height"] = d.measures->height;
    m["up_axis"] = d.measures->up_label;
    m["frame"] = 0;
    j["measures"] = m;
  } else {
    j["measures"] = nullptr;
  }
  j["position_channels"] = {{"root", skeleton::PositionModeName(policy.root)},
                            {"others", skeleton::PositionModeName(policy.others)},
                            {"reason", policy.reason}};
  Json clients = Json::object();
  for (const ClientReading& c : ClientReadings(clip, policy)) {
    Json g;
    g["joints_with_position_channels"] = c.joints;
    g["readings_differ"] = c.differs();
    g["blender"] = skeleton::PositionModeName(kBlender);
    g["assimp"] = skeleton::PositionModeName(kAssimp);
    g["threejs"] = skeleton::PositionModeName(kThreeJs);
    g["mwarp"] = skeleton::PositionModeName(c.mwarp);
    clients[c.group] = g;
  }
  j["client_readings"] = clients;
  j["warnings"] = clip.warnings;
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

std::string AsText(const Described& d) {
  const bvh::Clip& clip = d.clip;
  const figure::RoleMap& map = d.figure.roles();
  const skeleton::PositionPolicy& policy = d.figure.skeleton().policy();
  std::string out;
  out += fmt::format("file: {}\n", clip.source);
  out += fmt::format("frames: {} (declared {}), frame time {} s ({:.3f} fps)\n", clip.num_frames,
                     clip.declared_frames, clip.frame_time, 1.0 / clip.frame_time);
  out += fmt::format("position channels: root {}, others {}: {}\n",
                     skeleton::PositionModeName(policy.root),
                     skeleton::PositionModeName(policy.others), policy.reason);
  out += "position channels in other clients (they differ on OFFSET plus position channels):\n";
  for (const ClientReading& c : ClientReadings(clip, policy)) out += ReadingText(clip, c);
  out += fmt::format("joints: {}, channels: {}\n", clip.joints.size(), clip.num_channels);
  for (const bvh::Joint& bj : clip.joints) {
    const std::string parent =
        bj.parent == kNoParent ? "-" : clip.joints[static_cast<std::size_t>(bj.parent)].name;
    out += fmt::format("  {:<24} parent {:<24} {}\n", bj.name, parent, ChannelList(bj));
  }
  out += "roles:\n";
  for (int i = 0; i < figure::kNumRoles; ++i) {
    const Role role = static_cast<Role>(i);
    const std::string joint =
        map[role] >= 0 ? d.figure.skeleton().joint(map[role]).name : "- (not mapped)";
    out += fmt::format("  {:<15} {}{}\n", figure::RoleKey(role), joint,
                       map.overridden[static_cast<std::size_t>(i)] ? " (override)" : "");
  }
  if (d.measures) {
    out += "measures (frame 0, file units):\n";
    for (const Limb& l : Limbs(*d.measures)) {
      out += fmt::format("  {:<10} upper {:.6g}  lower {:.6g}  reach {:.6g}\n", l.name, l.upper,
                         l.lower, l.upper + l.lower);
    }
    out += fmt::format("  height     {:.6g} along {} (up axis guess: feet to head)\n",
                       d.measures->height, d.measures->up_label);
  }
  return out;
}

ExitCode Run(const Args& args) {
  const bvh::Clip clip = load::ReadClip(args.clip);
  LogClipWarnings(clip);
  const figure::Figure fig(clip, FigureSpec(args.position_channels, {}, "", args.roles));
  Described d{clip, fig, fig.roles().Missing(), std::nullopt};
  // mwarp's automatic reading against Blender's, where they differ on this clip.
  if (!args.position_channels) {
    for (const ClientReading& c : ClientReadings(clip, fig.skeleton().policy())) {
      if (!c.differs() || c.mwarp == kBlender) continue;
      spdlog::warn(
          "{}: warning: mwarp reads the {} position channels as {}, Blender (and Assimp) as {}: "
          "joint positions differ from Blender's import by the OFFSET of {} (--position-channels "
          "{} reads them as Blender does)",
          clip.source, c.group, skeleton::PositionModeName(c.mwarp),
          skeleton::PositionModeName(kBlender),
          clip.joints[static_cast<std::size_t>(c.example)].name,
          skeleton::PositionModeName(kBlender));
    }
  }
  if (clip.num_frames > 0) d.measures = fig.measures();
  WriteStdout(args.json ? AsJson(d) : AsText(d));
  if (d.missing.empty()) return ExitCode::kOk;
  std::string names;
  for (Role role : d.missing) {
    if (!names.empty()) names += ", ";
    names += figure::RoleKey(role);
  }
  spdlog::error("{}: error: could not map {} of {} roles: {} (map them with --roles FILE)",
                clip.source, d.missing.size(), figure::kNumRoles, names);
  return ExitCode::kRolesIncomplete;
}

}  // namespace

void AddInfo(CLI::App& app, Commands* commands) {
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "info", "Describe a clip: joints, channels, roles, limb lengths, height, up axis");
  cmd->add_option("clip", args->clip, "BVH clip ('-' = standard input)")->required();
  cmd->add_flag("--json", args->json, "Print one JSON object instead of text");
  cmd->add_option("--roles", args->roles,
                  "Role overrides, a JSON file {\"roles\": {\"right_wrist\": \"RightHand\"}}");
  AddPositionChannels(cmd, &args->position_channels);
  commands->push_back({cmd, [args] { return Run(*args); }});
}

}  // namespace mwarp::cli
