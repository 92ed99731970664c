// Joint limits: defaults, validation and the reader of data/joint_limits.json.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "ik/ik.h"
#include "json/json.h"

namespace mwarp::ik {

namespace {

bool Finite(const Vec3& v) { return v.allFinite(); }

}  // namespace

std::string JointLimits::Validate() const {
  const double angles[] = {chest_swing_max,  chest_twist_min,    chest_twist_max,
                           collar.swing_max, shoulder.swing_max, elbow_interior_min,
                           wrist_swing_max};
  for (double a : angles) {
    if (!std::isfinite(a)) return "1. every number must be finite";
  }
  if (!Finite(collar.axis) || !Finite(shoulder.axis)) return "1. every number must be finite";
  for (double a : {chest_swing_max, collar.swing_max, shoulder.swing_max, wrist_swing_max}) {
    if (a < 0.0 || a > kPi) return "2. swing maxima must lie in [0, 180] degrees";
  }
  if (chest_twist_min > 0.0 || chest_twist_max < 0.0 || chest_twist_min < -kPi ||
      chest_twist_max > kPi) {
    return "3. twist_min <= 0 <= twist_max, within [-180, 180] degrees";
  }
  if (collar.axis.norm() < 1e-12 || shoulder.axis.norm() < 1e-12) {
    return "4. cone axes must be non-zero";
  }
  if (elbow_interior_min < 0.0 || elbow_interior_min >= kPi) {
    return "5. elbow interior_min must lie in [0, 180) degrees";
  }
  for (double a : {hip.swing_max, knee_interior_min, ankle_min, ankle_max, neck_interior_min,
                   head_swing_max, hip_twist_min, hip_twist_max, head_twist_min, head_twist_max}) {
    if (!std::isfinite(a)) return "1. every number must be finite";
  }
  if (!Finite(hip.axis)) return "1. every number must be finite";
  for (double a : {hip.swing_max, head_swing_max}) {
    if (a < 0.0 || a > kPi) return "2. swing maxima must lie in [0, 180] degrees";
  }
  for (auto [lo, hi] :
       {std::pair{hip_twist_min, hip_twist_max}, std::pair{head_twist_min, head_twist_max}}) {
    if (lo > 0.0 || hi < 0.0 || lo < -kPi || hi > kPi) {
      return "3. twist_min <= 0 <= twist_max, within [-180, 180] degrees";
    }
  }
  if (hip.axis.norm() < 1e-12) return "4. cone axes must be non-zero";
  for (double a : {knee_interior_min, neck_interior_min}) {
    if (a < 0.0 || a >= kPi) return "6. knee and neck interior_min must lie in [0, 180) degrees";
  }
  if (ankle_min < 0.0 || ankle_min > ankle_max || ankle_max > kPi) {
    return "7. 0 <= ankle min_deg <= max_deg <= 180";
  }
  return {};
}

JointLimits DefaultJointLimits() { return JointLimits{}; }

// ---- The limits file ----

namespace {

using json_text::kOptional;
using json_text::kRequired;
using json_text::Presence;
using L = JointLimits;

// One object of the file: a joint's limits.
struct Section {
  std::string_view name;
  Presence presence;
};
constexpr Section kSections[] = {
    {"chest", kRequired},
    {"collar", kRequired},
    {"shoulder", kRequired},
    {"elbow", kRequired},
    {"wrist", kRequired},
    // Leg and head sections (issue 5) are optional: a file written for the arm alone keeps the
    // built-in leg and head limits.
    {"hip", kOptional},
    {"knee", kOptional},
    {"ankle", kOptional},
    {"neck", kOptional},
    {"head", kOptional},
};

// One number (or cone axis) of a section and where it goes. Angles are degrees in the file and
// radians in JointLimits; axes are 3 numbers of magnitude at most 1e12 (so that their length is
// finite), normalised after Validate(). A field absent from a present section is "missing" when
// required, and keeps its built-in value when optional.
struct Field {
  std::string_view section;
  std::string_view key;
  double& (*angle)(L&) = nullptr;
  Vec3& (*axis)(L&) = nullptr;
  Presence presence = kRequired;
};
constexpr Field Angle(std::string_view section, std::string_view key, double& (*ref)(L&),
                      Presence presence = kRequired) {
  return {section, key, ref, nullptr, presence};
}
constexpr Field Axis(std::string_view section, std::string_view key, Vec3& (*ref)(L&),
                     Presence presence = kRequired) {
  return {section, key, nullptr, ref, presence};
}

// Adding a limit to the file is one line here (and its check in JointLimits::Validate).
constexpr Field kFields[] = {
    Angle("chest", "swing_max_deg", [](L& l) -> double& { return l.chest_swing_max; }),
    Angle("chest", "twist_min_deg", [](L& l) -> double& { return l.chest_twist_min; }),
    Angle("chest", "twist_max_deg", [](L& l) -> double& { return l.chest_twist_max; }),
    Axis("collar", "cone_axis", [](L& l) -> Vec3& { return l.collar.axis; }),
    Angle("collar", "swing_max_deg", [](L& l) -> double& { return l.collar.swing_max; }),
    Axis("shoulder", "cone_axis", [](L& l) -> Vec3& { return l.shoulder.axis; }),
    Angle("shoulder", "swing_max_deg", [](L& l) -> double& { return l.shoulder.swing_max; }),
    Angle("elbow", "interior_min_deg", [](L& l) -> double& { return l.elbow_interior_min; }),
    Angle("wrist", "swing_max_deg", [](L& l) -> double& { return l.wrist_swing_max; }),
    Axis("hip", "cone_axis", [](L& l) -> Vec3& { return l.hip.axis; }),
    Angle("hip", "swing_max_deg", [](L& l) -> double& { return l.hip.swing_max; }),
    Angle("hip", "twist_min_deg", [](L& l) -> double& { return l.hip_twist_min; }),
    Angle("hip", "twist_max_deg", [](L& l) -> double& { return l.hip_twist_max; }),
    Angle("knee", "interior_min_deg", [](L& l) -> double& { return l.knee_interior_min; }),
    Angle("ankle", "min_deg", [](L& l) -> double& { return l.ankle_min; }),
    Angle("ankle", "max_deg", [](L& l) -> double& { return l.ankle_max; }),
    Angle("neck", "interior_min_deg", [](L& l) -> double& { return l.neck_interior_min; }),
    Angle("head", "swing_max_deg", [](L& l) -> double& { return l.head_swing_max; }),
    Angle("head", "twist_min_deg", [](L& l) -> double& { return l.head_twist_min; }),
    Angle("head", "twist_max_deg", [](L& l) -> double& { return l.head_twist_max; }),
};

constexpr json_text::Type kAngle = json_text::type::Number();
constexpr json_text::Type kAxis = json_text::type::Numbers(3, {1e12, "1e12"});

// The declared keys of the top level and of each section, from the tables above.
struct Schema {
  std::vector<json_text::Key> top = {{"version", kRequired, json_text::type::Integer(1, 1, "1")},
                                     {"description", kOptional, json_text::type::Any()},
                                     {"frame", kOptional, json_text::type::Any()},
                                     {"sources", kOptional, json_text::type::Any()}};
  std::vector<std::vector<json_text::Key>> sections;  // parallel to kSections

  Schema() {
    for (const Section& s : kSections) {
      top.push_back({s.name, s.presence, json_text::type::Object()});
      std::vector<json_text::Key>& keys = sections.emplace_back();
      for (const Field& f : kFields) {
        if (f.section == s.name) keys.push_back({f.key, f.presence, f.angle ? kAngle : kAxis});
      }
      keys.push_back({"source", kOptional, json_text::type::Any()});
      keys.push_back({"note", kOptional, json_text::type::Any()});
    }
  }
};

}  // namespace

JointLimits ParseJointLimits(std::string_view text, const std::string& source) {
  static const Schema schema;
  const json_text::Document doc = json_text::ParseJsonText(text, source);
  const json_text::Object file = json_text::Value(doc).AsObject(schema.top);
  file.Integer("version");
  JointLimits l;
  for (std::size_t i = 0; i < std::size(kSections); ++i) {
    const std::optional<json_text::Value> value = file.Find(kSections[i].name);
    if (!value) continue;
    const json_text::Object section = value->AsObject(schema.sections[i]);
    for (const Field& f : kFields) {
      // Absent fields are optional ones: AsObject found every required one.
      if (f.section != kSections[i].name || !section.Has(f.key)) continue;
      if (f.angle) {
        f.angle(l) = section.Number(f.key) * kDegToRad;
      } else {
        const std::array<double, 3> a = section.Numbers<3>(f.key);
        f.axis(l) = Vec3(a[0], a[1], a[2]);
      }
    }
  }
  if (const std::string msg = l.Validate(); !msg.empty()) {
    throw InputError(source, 0, 0, "limits: " + msg);
  }
  for (const Field& f : kFields) {
    if (f.axis && f.axis(l).norm() > 0) f.axis(l).normalize();
  }
  return l;
}

}  // namespace mwarp::ik
