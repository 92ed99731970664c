// Joint limits: defaults, validation and the data/joint_limits.json reader.
#include <cmath>
#include <set>
#include <string>
#include <utility>

#include "core/error.h"
#include "ik/ik.h"
#include "io/io.h"
#include "json/json.h"

namespace mwarp::ik {

namespace {

using nlohmann::json;

bool Finite(const Vec3& v) { return v.allFinite(); }

class Reader {
 public:
  explicit Reader(const std::string& source) : source_(source) {}

  [[noreturn]] void Fail(const std::string& path, const std::string& msg) const {
    throw InputError(source_, 0, 0, path + ": " + msg);
  }

  const json& Object(const json& parent, const std::string& key, const std::string& path,
                     const std::set<std::string>& allowed) const {
    if (!parent.contains(key)) Fail(path, "missing");
    const json& v = parent.at(key);
    if (!v.is_object()) {
      Fail(path, "expected an object, found " + json_text::Describe(v));
    }
    CheckKeys(v, path, allowed);
    return v;
  }

  void CheckKeys(const json& obj, const std::string& path,
                 const std::set<std::string>& allowed) const {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      if (!allowed.contains(it.key())) Fail(path + "." + it.key(), "unknown key");
    }
  }

  double Number(const json& obj, const std::string& key, const std::string& path) const {
    if (!obj.contains(key)) Fail(path + "." + key, "missing");
    const json& v = obj.at(key);
    if (!v.is_number()) {
      Fail(path + "." + key, "expected a number, found " + json_text::Describe(v));
    }
    return v.get<double>();
  }

  Vec3 Vector(const json& obj, const std::string& key, const std::string& path) const {
    if (!obj.contains(key)) Fail(path + "." + key, "missing");
    const json& v = obj.at(key);
    if (!v.is_array() || v.size() != 3) {
      Fail(path + "." + key, "expected 3 numbers, found " + json_text::Describe(v));
    }
    Vec3 out;
    for (int i = 0; i < 3; ++i) {
      const json& e = v.at(static_cast<std::size_t>(i));
      if (!e.is_number()) {
        Fail(path + "." + key + "[" + std::to_string(i) + "]",
             "expected a number, found " + json_text::Describe(e));
      }
      out[i] = e.get<double>();
    }
    return out;
  }

 private:
  const std::string& source_;
};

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

JointLimits ParseJointLimits(std::string_view text, const std::string& source) {
  const json doc = json_text::ParseJsonText(text, source);
  const Reader r(source);
  if (!doc.is_object()) r.Fail("(top level)", "expected an object");
  r.CheckKeys(doc, "(top level)",
              {"version", "description", "frame", "sources", "chest", "collar", "shoulder", "elbow",
               "wrist", "hip", "knee", "ankle", "neck", "head"});
  if (!doc.contains("version") || !doc.at("version").is_number_integer() ||
      doc.at("version").get<int>() != 1) {
    r.Fail("version", "expected 1");
  }
  const std::set<std::string> doc_keys = {"source", "note"};
  auto with = [&](std::set<std::string> keys) {
    keys.insert(doc_keys.begin(), doc_keys.end());
    return keys;
  };
  JointLimits l;
  const json& chest =
      r.Object(doc, "chest", "chest", with({"swing_max_deg", "twist_min_deg", "twist_max_deg"}));
  l.chest_swing_max = r.Number(chest, "swing_max_deg", "chest") * kDegToRad;
  l.chest_twist_min = r.Number(chest, "twist_min_deg", "chest") * kDegToRad;
  l.chest_twist_max = r.Number(chest, "twist_max_deg", "chest") * kDegToRad;
  const json& collar = r.Object(doc, "collar", "collar", with({"cone_axis", "swing_max_deg"}));
  l.collar.axis = r.Vector(collar, "cone_axis", "collar");
  l.collar.swing_max = r.Number(collar, "swing_max_deg", "collar") * kDegToRad;
  const json& shoulder =
      r.Object(doc, "shoulder", "shoulder", with({"cone_axis", "swing_max_deg"}));
  l.shoulder.axis = r.Vector(shoulder, "cone_axis", "shoulder");
  l.shoulder.swing_max = r.Number(shoulder, "swing_max_deg", "shoulder") * kDegToRad;
  const json& elbow = r.Object(doc, "elbow", "elbow", with({"interior_min_deg"}));
  l.elbow_interior_min = r.Number(elbow, "interior_min_deg", "elbow") * kDegToRad;
  const json& wrist = r.Object(doc, "wrist", "wrist", with({"swing_max_deg"}));
  l.wrist_swing_max = r.Number(wrist, "swing_max_deg", "wrist") * kDegToRad;
  // Leg and head sections (issue 5) are optional: a file written for the arm alone keeps the
  // built-in leg and head limits.
  if (doc.contains("hip")) {
    const json& hip = r.Object(
        doc, "hip", "hip", with({"cone_axis", "swing_max_deg", "twist_min_deg", "twist_max_deg"}));
    l.hip.axis = r.Vector(hip, "cone_axis", "hip");
    l.hip.swing_max = r.Number(hip, "swing_max_deg", "hip") * kDegToRad;
    l.hip_twist_min = r.Number(hip, "twist_min_deg", "hip") * kDegToRad;
    l.hip_twist_max = r.Number(hip, "twist_max_deg", "hip") * kDegToRad;
  }
  if (doc.contains("knee")) {
    const json& knee = r.Object(doc, "knee", "knee", with({"interior_min_deg"}));
    l.knee_interior_min = r.Number(knee, "interior_min_deg", "knee") * kDegToRad;
  }
  if (doc.contains("ankle")) {
    const json& ankle = r.Object(doc, "ankle", "ankle", with({"min_deg", "max_deg"}));
    l.ankle_min = r.Number(ankle, "min_deg", "ankle") * kDegToRad;
    l.ankle_max = r.Number(ankle, "max_deg", "ankle") * kDegToRad;
  }
  if (doc.contains("neck")) {
    const json& neck = r.Object(doc, "neck", "neck", with({"interior_min_deg"}));
    l.neck_interior_min = r.Number(neck, "interior_min_deg", "neck") * kDegToRad;
  }
  if (doc.contains("head")) {
    const json& head =
        r.Object(doc, "head", "head", with({"swing_max_deg", "twist_min_deg", "twist_max_deg"}));
    l.head_swing_max = r.Number(head, "swing_max_deg", "head") * kDegToRad;
    l.head_twist_min = r.Number(head, "twist_min_deg", "head") * kDegToRad;
    l.head_twist_max = r.Number(head, "twist_max_deg", "head") * kDegToRad;
  }
  if (const std::string msg = l.Validate(); !msg.empty()) r.Fail("limits", msg);
  if (l.hip.axis.norm() > 0) l.hip.axis.normalize();
  if (l.collar.axis.norm() > 0) l.collar.axis.normalize();
  if (l.shoulder.axis.norm() > 0) l.shoulder.axis.normalize();
  return l;
}

JointLimits ReadJointLimits(const std::string& path) {
  return ParseJointLimits(io::ReadWholeFile(path), path);
}

}  // namespace mwarp::ik
