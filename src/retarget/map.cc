// The options' names and checks, and the map file (retarget.h MapToJson, ParseMap).
#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "json/json.h"
#include "retarget/retarget.h"

namespace mwarp::retarget {

namespace {

std::optional<double> Number(std::string_view text) {
  double v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

std::string Shortest(double v) { return json_text::NumberText(v); }

}  // namespace

std::string PoseChoiceName(const PoseChoice& p) {
  return p.kind == PoseKind::kAuto   ? "auto"
         : p.kind == PoseKind::kRest ? "rest"
                                     : std::to_string(p.frame);
}

std::optional<PoseChoice> ParsePoseChoice(std::string_view text) {
  if (text == "auto") return PoseChoice{PoseKind::kAuto, 0};
  if (text == "rest") return PoseChoice{PoseKind::kRest, 0};
  int f = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), f);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || text.empty() || f < 0) {
    return std::nullopt;
  }
  return PoseChoice{PoseKind::kFrame, f};
}

std::string ScaleChoiceName(const ScaleChoice& s) {
  return s.mode == ScaleMode::kAuto   ? "auto"
         : s.mode == ScaleMode::kNone ? "none"
                                      : Shortest(s.factor);
}

std::optional<ScaleChoice> ParseScaleChoice(std::string_view text) {
  if (text == "auto") return ScaleChoice{ScaleMode::kAuto, 1.0};
  if (text == "none") return ScaleChoice{ScaleMode::kNone, 1.0};
  const std::optional<double> v = Number(text);
  if (!v || !(*v > 0)) return std::nullopt;
  return ScaleChoice{ScaleMode::kFactor, *v};
}

std::string FpsChoiceName(const FpsChoice& f) {
  return f.mode == FpsMode::kSource   ? "source"
         : f.mode == FpsMode::kTarget ? "target"
                                      : Shortest(f.rate);
}

std::optional<FpsChoice> ParseFpsChoice(std::string_view text) {
  if (text == "source") return FpsChoice{FpsMode::kSource, 0};
  if (text == "target") return FpsChoice{FpsMode::kTarget, 0};
  const std::optional<double> v = Number(text);
  if (!v || !(*v > 0 && *v <= kMaxFps)) return std::nullopt;
  return FpsChoice{FpsMode::kRate, *v};
}

std::string Options::Validate() const {
  for (const auto& [key, pose] :
       {std::pair{"source_pose", source_pose}, {"target_pose", target_pose}}) {
    if (pose.kind == PoseKind::kFrame && pose.frame < 0) {
      return fmt::format("{}: expected auto, rest or a frame number >= 0, found {}", key,
                         pose.frame);
    }
  }
  if (scale.mode == ScaleMode::kFactor && !(std::isfinite(scale.factor) && scale.factor > 0)) {
    return fmt::format("scale: expected auto, none or a factor > 0, found {}", scale.factor);
  }
  if (fps.mode == FpsMode::kRate &&
      !(std::isfinite(fps.rate) && fps.rate > 0 && fps.rate <= kMaxFps)) {
    return fmt::format("fps: expected source, target or a rate in (0, {}], found {}", kMaxFps,
                       fps.rate);
  }
  if (!(std::isfinite(hold_seconds) && hold_seconds >= 0)) {
    return fmt::format("hold_seconds: expected a number of seconds >= 0, found {}", hold_seconds);
  }
  if (std::string m = detection.Validate(); !m.empty()) return "contacts: " + m;
  return "";
}

std::string Request::Validate() const {
  if (std::string m = options.Validate(); !m.empty()) return m;
  if (!source || !source->decoded)
    return "a retarget needs a decoded source clip (Request::source)";
  if (!target || !target->decoded)
    return "a retarget needs a decoded target clip (Request::target)";
  return "";
}

// ---- The map ----

namespace {

constexpr std::string_view kPoseKinds[] = {"rest", "frame"};
constexpr auto kScaleNames = std::array<std::string_view, 3>{"auto", "none", "factor"};
constexpr auto kRuleNames = Names(kRules);

nlohmann::ordered_json PoseJson(const PoseRecord& p) {
  nlohmann::ordered_json j;
  j["pose"] = p.kind == PoseKind::kFrame ? "frame" : "rest";
  if (p.kind == PoseKind::kFrame) j["frame"] = p.frame;
  j["reason"] = p.reason;
  return j;
}

nlohmann::ordered_json RolesJson(const std::vector<std::pair<std::string, std::string>>& roles) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [k, v] : roles) j[k] = v;
  return j;
}

}  // namespace

std::string MapToJson(const Map& map) {
  nlohmann::ordered_json j;
  j["version"] = 1;
  j["source"] = {{"roles", RolesJson(map.source_roles)}, {"pose", PoseJson(map.source_pose)}};
  j["target"] = {{"roles", RolesJson(map.target_roles)}, {"pose", PoseJson(map.target_pose)}};
  j["scale"] = {{"mode", kScaleNames[static_cast<std::size_t>(map.scale_mode)]},
                {"horizontal", map.scale_horizontal},
                {"vertical", map.scale_vertical}};
  nlohmann::ordered_json joints = nlohmann::ordered_json::array();
  for (const JointRule& r : map.joints) {
    nlohmann::ordered_json e;
    e["target"] = r.target;
    e["rule"] = NameOf(kRules, r.rule);
    if (!r.role.empty()) e["role"] = r.role;
    if (!r.source.empty()) e["source"] = r.source;
    if (!r.next.empty()) e["next"] = r.next;
    if (r.rule == Rule::kFlexible || r.rule == Rule::kTwist) e["share"] = r.share;
    joints.push_back(std::move(e));
  }
  j["joints"] = std::move(joints);
  return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

Map ParseMap(std::string_view text, const std::string& source) {
  using json_text::Key;
  using json_text::kOptional;
  using json_text::kRequired;
  namespace type = json_text::type;
  const json_text::Document doc = json_text::ParseJsonText(text, source);
  const json_text::Value top(doc);
  static constexpr Key kTop[] = {{"version", kRequired, type::Integer(1, 1, "1")},
                                 {"source", kRequired, type::Object()},
                                 {"target", kRequired, type::Object()},
                                 {"scale", kRequired, type::Object()},
                                 {"joints", kRequired, type::Array()}};
  const json_text::Object o = top.AsObject(kTop, type::Object("a JSON object at the top level"));
  Map map;
  static constexpr Key kSide[] = {{"roles", kRequired, type::Object()},
                                  {"pose", kRequired, type::Object()}};
  static constexpr Key kPose[] = {
      {"pose", kRequired, type::OneOf(kPoseKinds)},
      {"frame", kOptional, type::Integer(0, 2147483647, "an integer >= 0")},
      {"reason", kOptional, type::String()}};
  auto side = [&](std::string_view key, std::vector<std::pair<std::string, std::string>>* roles,
                  PoseRecord* pose) {
    const json_text::Object s = o.Get(key).AsObject(kSide);
    for (const auto& [role, joint] : s.Get("roles").AsMap(type::Object())) {
      if (!figure::RoleFromKey(role))
        joint.Fail("unknown role; expected a role key such as left_wrist");
      roles->emplace_back(std::string(role), joint.AsString(type::String("a joint name")));
    }
    const json_text::Object p = s.Get("pose").AsObject(kPose);
    pose->kind = p.OneOf("pose") == 0 ? PoseKind::kRest : PoseKind::kFrame;
    if (pose->kind == PoseKind::kFrame) {
      if (!p.Has("frame"))
        p.FailAt("frame", "missing; expected an integer >= 0 with \"pose\": \"frame\"");
      pose->frame = static_cast<int>(p.Integer("frame"));
    }
    pose->reason = p.Has("reason") ? p.String("reason") : "from the map";
  };
  side("source", &map.source_roles, &map.source_pose);
  side("target", &map.target_roles, &map.target_pose);
  static constexpr Key kScale[] = {{"mode", kRequired, type::OneOf(kScaleNames)},
                                   {"horizontal", kRequired, type::Number({1e12, "1e12"})},
                                   {"vertical", kRequired, type::Number({1e12, "1e12"})}};
  const json_text::Object sc = o.Get("scale").AsObject(kScale);
  map.scale_mode = static_cast<ScaleMode>(sc.OneOf("mode"));
  map.scale_horizontal = sc.Number("horizontal");
  map.scale_vertical = sc.Number("vertical");
  for (const char* k : {"horizontal", "vertical"}) {
    if (!(sc.Number(k) > 0)) sc.Get(k).FailExpected("a number > 0");
  }
  static constexpr Key kJoint[] = {{"target", kRequired, type::String("a joint name")},
                                   {"rule", kRequired, type::OneOf(kRuleNames)},
                                   {"role", kOptional, type::String()},
                                   {"source", kOptional, type::String("a joint name")},
                                   {"next", kOptional, type::String()},
                                   {"share", kOptional, type::Number()}};
  for (const json_text::Value v : o.Get("joints").AsArray()) {
    const json_text::Object e = v.AsObject(kJoint);
    JointRule r;
    r.target = e.String("target");
    r.rule = static_cast<Rule>(e.OneOf("rule"));
    if (e.Has("role")) r.role = e.String("role");
    if (e.Has("source")) r.source = e.String("source");
    if (e.Has("next")) r.next = e.String("next");
    if (e.Has("share")) r.share = e.Number("share");
    const bool needs_source = r.rule == Rule::kHub || r.rule == Rule::kLimb ||
                              r.rule == Rule::kEnd || r.rule == Rule::kPaired;
    const bool needs_segment =
        r.rule == Rule::kFlexible || r.rule == Rule::kTwist || r.rule == Rule::kRigid;
    if (needs_source && r.source.empty()) {
      e.FailAt("source",
               fmt::format("missing; expected a joint name for rule {}", NameOf(kRules, r.rule)));
    }
    if (needs_source && r.rule != Rule::kPaired && r.role.empty()) {
      e.FailAt("role",
               fmt::format("missing; expected a role key for rule {}", NameOf(kRules, r.rule)));
    }
    if (needs_segment && (r.role.empty() || r.next.empty())) {
      e.FailAt(r.role.empty() ? "role" : "next",
               fmt::format("missing; expected a role key for rule {}", NameOf(kRules, r.rule)));
    }
    if ((r.rule == Rule::kFlexible || r.rule == Rule::kTwist) &&
        !(e.Has("share") && r.share >= 0 && r.share <= 1)) {
      e.FailAt("share", "expected a number from 0 to 1");
    }
    map.joints.push_back(std::move(r));
  }
  return map;
}

}  // namespace mwarp::retarget
