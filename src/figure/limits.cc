// Joint limits: defaults, validation, the data/joint_limits.json reader, widening and checks.
#include "figure/limits.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "json/json.h"

namespace mwarp::figure {

namespace {

// One number of the file: section.key (degrees on disk) -> a field of JointLimits (radians).
struct AngleField {
  const char* section;
  const char* key;
  double JointLimits::*field;
};
// One cone: section.cone_axis and section.swing_max_deg -> a field.
struct AxisField {
  const char* section;
  ConeLimit JointLimits::*cone;
};

constexpr AngleField kAngles[] = {
    {"spine", "flexion_max_deg", &JointLimits::spine_flexion_max},
    {"spine", "extension_max_deg", &JointLimits::spine_extension_max},
    {"spine", "lateral_max_deg", &JointLimits::spine_lateral_max},
    {"spine", "twist_max_deg", &JointLimits::spine_twist_max},
    {"shoulder", "twist_min_deg", &JointLimits::humeral_twist_min},
    {"shoulder", "twist_max_deg", &JointLimits::humeral_twist_max},
    {"elbow", "interior_min_deg", &JointLimits::elbow_interior_min},
    {"forearm", "twist_min_deg", &JointLimits::forearm_twist_min},
    {"forearm", "twist_max_deg", &JointLimits::forearm_twist_max},
    {"wrist", "swing_max_deg", &JointLimits::wrist_swing_max},
    {"hip", "twist_min_deg", &JointLimits::hip_twist_min},
    {"hip", "twist_max_deg", &JointLimits::hip_twist_max},
    {"knee", "interior_min_deg", &JointLimits::knee_interior_min},
    {"ankle", "dorsiflexion_max_deg", &JointLimits::ankle_dorsiflexion_max},
    {"ankle", "plantarflexion_max_deg", &JointLimits::ankle_plantarflexion_max},
    {"neck", "bend_max_deg", &JointLimits::neck_bend_max},
    {"head", "swing_max_deg", &JointLimits::head_swing_max},
    {"head", "twist_min_deg", &JointLimits::head_twist_min},
    {"head", "twist_max_deg", &JointLimits::head_twist_max},
};
constexpr AxisField kCones[] = {
    {"collar", &JointLimits::collar},
    {"shoulder", &JointLimits::shoulder},
    {"hip", &JointLimits::hip},
};
// The sections in file order of data/joint_limits.json; every section and every key in it is
// optional (an absent one keeps its built-in value).
constexpr const char* kSections[] = {"spine", "collar", "shoulder", "elbow", "forearm", "wrist",
                                     "hip",   "knee",   "ankle",    "neck",  "head"};

constexpr json_text::Type kAngle = json_text::type::Number();
constexpr json_text::Type kAxis = json_text::type::Numbers(3, {1e12, "1e12"});
constexpr json_text::Type kText = json_text::type::String();
constexpr json_text::Type kVersion = json_text::type::Integer(1, 2, "2");

// The declared keys of the top level and of each section, from the tables above.
struct Schema {
  // Version 1 passes the type check to get its own message below.
  std::vector<json_text::Key> top = {{"version", json_text::kRequired, kVersion},
                                     {"description", json_text::kOptional, kText},
                                     {"frame", json_text::kOptional, kText},
                                     {"sources", json_text::kOptional, json_text::type::Object()}};
  std::vector<std::vector<json_text::Key>> sections;  // parallel to kSections

  Schema() {
    for (const char* name : kSections) {
      top.push_back({name, json_text::kOptional, json_text::type::Object()});
      std::vector<json_text::Key>& keys = sections.emplace_back();
      for (const AxisField& c : kCones) {
        if (std::string_view(c.section) != name) continue;
        keys.push_back({"cone_axis", json_text::kOptional, kAxis});
        keys.push_back({"swing_max_deg", json_text::kOptional, kAngle});
      }
      for (const AngleField& f : kAngles) {
        if (std::string_view(f.section) == name) {
          keys.push_back({f.key, json_text::kOptional, kAngle});
        }
      }
      for (const char* doc : {"definition", "figure", "source", "note"}) {
        keys.push_back({doc, json_text::kOptional, kText});
      }
    }
  }
};

}  // namespace

std::string JointLimits::Validate() const {
  std::vector<double> all;
  for (const AngleField& f : kAngles) all.push_back(this->*f.field);
  for (const AxisField& c : kCones) {
    all.push_back((this->*c.cone).swing_max);
    const Vec3& a = (this->*c.cone).axis;
    all.insert(all.end(), {a.x(), a.y(), a.z()});
  }
  for (double a : all) {
    if (!std::isfinite(a)) return "1. every number must be finite";
  }
  for (double a :
       {spine_flexion_max, spine_extension_max, spine_lateral_max, spine_twist_max,
        collar.swing_max, shoulder.swing_max, wrist_swing_max, hip.swing_max,
        ankle_dorsiflexion_max, ankle_plantarflexion_max, neck_bend_max, head_swing_max}) {
    if (a < 0.0 || a > kPi) return "2. maxima and swings must lie in [0, 180] degrees";
  }
  for (auto [lo, hi] :
       {std::pair{humeral_twist_min, humeral_twist_max},
        std::pair{forearm_twist_min, forearm_twist_max}, std::pair{hip_twist_min, hip_twist_max},
        std::pair{head_twist_min, head_twist_max}}) {
    if (lo > 0.0 || hi < 0.0 || lo < -kPi || hi > kPi) {
      return "3. twist_min <= 0 <= twist_max, within [-180, 180] degrees";
    }
  }
  for (const AxisField& c : kCones) {
    if ((this->*c.cone).axis.norm() < 1e-12) return "4. cone axes must be non-zero";
  }
  for (double a : {elbow_interior_min, knee_interior_min}) {
    if (a < 0.0 || a >= kPi) return "5. interior minima must lie in [0, 180) degrees";
  }
  return {};
}

JointLimits DefaultJointLimits() { return JointLimits{}; }

JointLimits ParseJointLimits(std::string_view text, const std::string& source) {
  static const Schema schema;
  const json_text::Document doc = json_text::ParseJsonText(text, source);
  const json_text::Object file = json_text::Value(doc).AsObject(schema.top);
  if (file.Integer("version") == 1) {
    file.FailAt(
        "version",
        "1 is no longer read: version 2 measures the chest against the pelvis (spine), the ankle "
        "as dorsiflexion about the knee's hinge, the neck as a bend from rest, and adds shoulder, "
        "forearm and hip twist (see data/joint_limits.json)");
  }
  JointLimits l;
  for (std::size_t i = 0; i < std::size(kSections); ++i) {
    const std::optional<json_text::Value> value = file.Find(kSections[i]);
    if (!value) continue;
    const std::string_view name = kSections[i];
    const json_text::Object section = value->AsObject(schema.sections[i]);
    for (const AxisField& c : kCones) {
      if (name != c.section) continue;
      if (section.Has("cone_axis")) {
        const std::array<double, 3> a = section.Numbers<3>("cone_axis");
        (l.*c.cone).axis = Vec3(a[0], a[1], a[2]);
      }
      if (section.Has("swing_max_deg")) {
        (l.*c.cone).swing_max = section.Number("swing_max_deg") * kDegToRad;
      }
    }
    for (const AngleField& f : kAngles) {
      if (name == f.section && section.Has(f.key)) {
        l.*f.field = section.Number(f.key) * kDegToRad;
      }
    }
  }
  if (const std::string msg = l.Validate(); !msg.empty()) {
    throw InputError(source, 0, 0, "limits: " + msg);
  }
  for (const AxisField& c : kCones) (l.*c.cone).axis.normalize();
  return l;
}

double SpineSwingRatio(const JointLimits& l, double flexion, double lateral) {
  const double f = flexion >= 0.0 ? l.spine_flexion_max : l.spine_extension_max;
  const double a = f > 0.0 ? flexion / f : (flexion == 0.0 ? 0.0 : HUGE_VAL);
  const double b =
      l.spine_lateral_max > 0.0 ? lateral / l.spine_lateral_max : (lateral == 0.0 ? 0.0 : HUGE_VAL);
  return std::hypot(a, b);
}

JointLimits WidenedLimits(const JointLimits& limits, const LimitAngles& c, int side) {
  JointLimits l = limits;
  auto cone = [](ConeLimit* cl, double v) { cl->swing_max = std::max(cl->swing_max, v); };
  auto range = [](double* lo, double* hi, double v) {
    *lo = std::min(*lo, v);
    *hi = std::max(*hi, v);
  };
  if (c.spine.present) {
    const double ratio = SpineSwingRatio(limits, c.spine.flexion, c.spine.lateral);
    if (ratio > 1.0 && std::isfinite(ratio)) {
      l.spine_flexion_max *= ratio;
      l.spine_extension_max *= ratio;
      l.spine_lateral_max *= ratio;
    }
    l.spine_twist_max = std::max(l.spine_twist_max, std::abs(c.spine.twist));
  }
  if (c.head.present) {
    l.neck_bend_max = std::max(l.neck_bend_max, c.head.neck_bend);
    l.head_swing_max = std::max(l.head_swing_max, c.head.head_swing);
    range(&l.head_twist_min, &l.head_twist_max, c.head.head_twist);
  }
  if (side < 0 || side > 1) return l;
  if (const ArmAngles& a = c.arm[side]; a.present) {
    cone(&l.collar, a.collar_swing);
    cone(&l.shoulder, a.shoulder_swing);
    range(&l.humeral_twist_min, &l.humeral_twist_max, a.humeral_twist);
    l.elbow_interior_min = std::min(l.elbow_interior_min, a.elbow_interior);
    range(&l.forearm_twist_min, &l.forearm_twist_max, a.forearm_twist);
    l.wrist_swing_max = std::max(l.wrist_swing_max, a.wrist_swing);
  }
  if (const LegAngles& g = c.leg[side]; g.present) {
    cone(&l.hip, g.hip_swing);
    range(&l.hip_twist_min, &l.hip_twist_max, g.hip_twist);
    l.knee_interior_min = std::min(l.knee_interior_min, g.knee_interior);
    l.ankle_dorsiflexion_max = std::max(l.ankle_dorsiflexion_max, g.ankle_dorsiflexion);
    l.ankle_plantarflexion_max = std::max(l.ankle_plantarflexion_max, -g.ankle_dorsiflexion);
  }
  return l;
}

double TwistNear(double t, double near) {
  return std::abs(t - near) > kPi ? near + std::remainder(t - near, 2.0 * kPi) : t;
}

double TwistReading(double t, double near, double lo, double hi) {
  return t >= lo && t <= hi ? t : TwistNear(t, near);
}

std::vector<LimitViolation> CheckLimits(const JointLimits& limits, const LimitAngles& original,
                                        const LimitAngles& edited, double tolerance) {
  std::vector<LimitViolation> out;
  auto add = [&](std::string_view angle, int side, double excess) {
    if (excess > tolerance) out.push_back({angle, side, excess});
  };
  // Beyond [lo, hi] widened by the original value o.
  auto range = [&](std::string_view angle, int side, double lo, double hi, double o, double v) {
    add(angle, side, std::max(v - std::max(hi, o), std::min(lo, o) - v));
  };
  // A twist: within the range as read, or on the turn nearest the original's (a warped twist
  // carried past +-180 degrees is beyond the end it crossed, not the opposite one).
  auto twist = [&](std::string_view angle, int side, double lo, double hi, double o, double v) {
    range(angle, side, lo, hi, o,
          TwistReading(v, o, std::min(lo, o) - tolerance, std::max(hi, o) + tolerance));
  };
  auto max_only = [&](std::string_view angle, int side, double hi, double o, double v) {
    add(angle, side, v - std::max(hi, o));
  };
  auto min_only = [&](std::string_view angle, int side, double lo, double o, double v) {
    add(angle, side, std::min(lo, o) - v);
  };
  if (original.spine.present && edited.spine.present) {
    const SpineAngles& o = original.spine;
    const SpineAngles& e = edited.spine;
    // Swing: compare along the edited swing's direction, the ellipse widened by the original.
    const double ratio = SpineSwingRatio(limits, e.flexion, e.lateral);
    const double allowed = std::max(1.0, SpineSwingRatio(limits, o.flexion, o.lateral));
    const double swing = std::hypot(e.flexion, e.lateral);
    if (ratio > allowed && std::isfinite(ratio))
      add("spine_swing", -1, swing * (1.0 - allowed / ratio));
    twist("spine_twist", -1, -limits.spine_twist_max, limits.spine_twist_max, o.twist, e.twist);
  }
  if (original.head.present && edited.head.present) {
    const HeadAngles& o = original.head;
    const HeadAngles& e = edited.head;
    max_only("neck", -1, limits.neck_bend_max, o.neck_bend, e.neck_bend);
    max_only("head_swing", -1, limits.head_swing_max, o.head_swing, e.head_swing);
    twist("head_twist", -1, limits.head_twist_min, limits.head_twist_max, o.head_twist,
          e.head_twist);
  }
  for (int s = 0; s < 2; ++s) {
    const ArmAngles& o = original.arm[s];
    const ArmAngles& e = edited.arm[s];
    if (o.present && e.present) {
      max_only("collar", s, limits.collar.swing_max, o.collar_swing, e.collar_swing);
      max_only("shoulder", s, limits.shoulder.swing_max, o.shoulder_swing, e.shoulder_swing);
      twist("humeral_twist", s, limits.humeral_twist_min, limits.humeral_twist_max, o.humeral_twist,
            e.humeral_twist);
      min_only("elbow", s, limits.elbow_interior_min, o.elbow_interior, e.elbow_interior);
      twist("forearm_twist", s, limits.forearm_twist_min, limits.forearm_twist_max, o.forearm_twist,
            e.forearm_twist);
      max_only("wrist", s, limits.wrist_swing_max, o.wrist_swing, e.wrist_swing);
    }
    const LegAngles& lo = original.leg[s];
    const LegAngles& le = edited.leg[s];
    if (lo.present && le.present) {
      max_only("hip", s, limits.hip.swing_max, lo.hip_swing, le.hip_swing);
      twist("hip_twist", s, limits.hip_twist_min, limits.hip_twist_max, lo.hip_twist, le.hip_twist);
      min_only("knee", s, limits.knee_interior_min, lo.knee_interior, le.knee_interior);
      range("ankle", s, -limits.ankle_plantarflexion_max, limits.ankle_dorsiflexion_max,
            lo.ankle_dorsiflexion, le.ankle_dorsiflexion);
    }
  }
  return out;
}

}  // namespace mwarp::figure
