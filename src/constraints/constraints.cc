#include "constraints/constraints.h"

#include <array>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <utility>

#include "core/error.h"
#include "core/euler.h"
#include "io/io.h"
#include "json/json.h"

namespace mwarp::constraints {

namespace {

using json_text::Describe;
using nlohmann::json;

constexpr std::array<std::string_view, 6> kEffectorNames = {"left_hand",  "right_hand", "left_foot",
                                                            "right_foot", "head",       "root"};

// A quaternion whose norm is below this is "zero": normalising it would blow rounding noise up by
// more than 1e9, so its direction is meaningless.
constexpr double kMinQuaternionNorm = 1e-9;

// Largest magnitude of any number in a position, offset, elbow, quaternion or Euler angle. Beyond
// it the solver's squared lengths (and a root moved by it) leave the range of a double; 1e12 is
// a million kilometres in millimetres.
constexpr double kMaxMagnitude = 1e12;

std::string Join(std::initializer_list<std::string_view> words) {
  std::string s;
  for (std::string_view w : words) {
    if (!s.empty()) s += ", ";
    s += w;
  }
  return s;
}

class Validator {
 public:
  explicit Validator(const std::string& source) : source_(source) {}

  [[noreturn]] void Fail(const std::string& path, const std::string& message) const {
    throw InputError(source_, 0, 0, path.empty() ? message : path + ": " + message);
  }

  void OnlyKeys(const json& object, const std::string& path,
                std::initializer_list<std::string_view> allowed) const {
    for (const auto& [key, value] : object.items()) {
      bool ok = false;
      for (std::string_view a : allowed) ok = ok || a == key;
      if (!ok) {
        Fail(path.empty() ? key : path + "." + key,
             "unknown key; expected one of " + Join(allowed));
      }
    }
  }

  const json& Object(const json& v, const std::string& path) const {
    if (!v.is_object()) Fail(path, "expected an object, found " + Describe(v));
    return v;
  }

  // An integer >= 0 (JSON integer literal, no fraction or exponent).
  int NonNegativeInt(const json& v, const std::string& path) const {
    if (!v.is_number_integer() || v.get<std::int64_t>() < 0 ||
        v.get<std::int64_t>() > std::numeric_limits<int>::max()) {
      Fail(path, "expected an integer >= 0, found " + Describe(v));
    }
    return static_cast<int>(v.get<std::int64_t>());
  }

  template <int N>
  std::array<double, N> Numbers(const json& v, const std::string& path) const {
    const std::string expected = "expected " + std::to_string(N) + " numbers";
    if (!v.is_array()) Fail(path, expected + ", found " + Describe(v));
    if (v.size() != static_cast<std::size_t>(N)) {
      Fail(path, expected + ", found " + std::to_string(v.size()));
    }
    std::array<double, N> out{};
    for (int i = 0; i < N; ++i) {
      const json& e = v[static_cast<std::size_t>(i)];
      const std::string ep = path + "[" + std::to_string(i) + "]";
      if (!e.is_number()) Fail(ep, "expected a number, found " + Describe(e));
      out[static_cast<std::size_t>(i)] = e.get<double>();
      if (!std::isfinite(out[static_cast<std::size_t>(i)])) {
        Fail(ep, "expected a finite number, found " + Describe(e));
      }
      if (std::abs(out[static_cast<std::size_t>(i)]) > kMaxMagnitude) {
        Fail(ep, "expected a number of magnitude at most 1e12, found " + Describe(e));
      }
    }
    return out;
  }

  Vec3 Vector(const json& v, const std::string& path) const {
    const auto a = Numbers<3>(v, path);
    return Vec3(a[0], a[1], a[2]);
  }

  Quat Orientation(const json& v, const std::string& path) const {
    Object(v, path);
    OnlyKeys(v, path, {"quaternion", "euler_deg", "order"});
    const bool has_q = v.contains("quaternion");
    const bool has_e = v.contains("euler_deg");
    if (has_q == has_e) {
      Fail(path, has_q ? "expected exactly one of quaternion and euler_deg, found both"
                       : "expected exactly one of quaternion and euler_deg, found neither");
    }
    if (has_q) {
      if (v.contains("order")) Fail(path + ".order", "only allowed with euler_deg");
      const auto q = Numbers<4>(v["quaternion"], path + ".quaternion");  // [w, x, y, z]
      Quat quat(q[0], q[1], q[2], q[3]);
      const double norm = quat.norm();
      if (!(norm >= kMinQuaternionNorm)) {
        Fail(path + ".quaternion",
             "expected a non-zero quaternion [w, x, y, z], found norm " + json(norm).dump());
      }
      quat.coeffs() /= norm;
      return quat;
    }
    const auto e = Numbers<3>(v["euler_deg"], path + ".euler_deg");
    if (!v.contains("order")) Fail(path + ".order", "missing; expected e.g. \"ZXY\"");
    const json& o = v["order"];
    std::optional<EulerOrder> order;
    if (o.is_string()) order = EulerOrder::FromString(o.get<std::string>());
    if (!order) {
      Fail(path + ".order",
           "expected three distinct letters of X, Y, Z such as \"ZXY\", found " + Describe(o));
    }
    const Mat3 r = EulerToMatrix(*order, Vec3(e[0], e[1], e[2]) * kDegToRad);
    return Quat(r).normalized();
  }

  ConstraintSet Run(const json& doc) {
    ConstraintSet set;
    set.source = source_;
    if (!doc.is_object())
      Fail("", "expected a JSON object at the top level, found " + Describe(doc));
    OnlyKeys(doc, "", {"version", "skeleton", "defaults", "constraints"});

    if (!doc.contains("version")) Fail("version", "missing; expected 1");
    const json& version = doc["version"];
    if (!version.is_number_integer() || version.get<std::int64_t>() != 1) {
      Fail("version", "expected 1, found " + Describe(version));
    }

    if (doc.contains("skeleton")) {
      const json& sk = Object(doc["skeleton"], "skeleton");
      OnlyKeys(sk, "skeleton", {"roles"});
      if (sk.contains("roles")) {
        const json& r = Object(sk["roles"], "skeleton.roles");
        for (const auto& [key, value] : r.items()) {
          const std::string p = "skeleton.roles." + key;
          if (!roles::RoleFromKey(key)) Fail(p, "unknown role");
          if (!value.is_string()) {
            Fail(p, "expected a joint name (string), found " + Describe(value));
          }
          set.role_overrides[key] = value.get<std::string>();
        }
      }
    }

    if (doc.contains("defaults")) {
      const json& d = Object(doc["defaults"], "defaults");
      OnlyKeys(d, "defaults", {"k"});
      if (d.contains("k")) set.default_k = NonNegativeInt(d["k"], "defaults.k");
    }

    if (!doc.contains("constraints")) Fail("constraints", "missing; expected an array");
    const json& list = doc["constraints"];
    if (!list.is_array()) Fail("constraints", "expected an array, found " + Describe(list));
    for (std::size_t i = 0; i < list.size(); ++i) {
      set.constraints.push_back(One(list[i], static_cast<int>(i), set.default_k));
    }
    return set;
  }

 private:
  Constraint One(const json& c, int index, int default_k) const {
    const std::string path = "constraints[" + std::to_string(index) + "]";
    Object(c, path);
    OnlyKeys(c, path, {"frame", "effector", "position", "offset", "orientation", "elbow", "k"});
    Constraint out;
    out.index = index;

    if (!c.contains("frame")) Fail(path + ".frame", "missing; expected an integer >= 0");
    out.frame = NonNegativeInt(c["frame"], path + ".frame");

    const std::string expected_effector =
        "expected one of left_hand, right_hand, left_foot, right_foot, head, root";
    if (!c.contains("effector")) Fail(path + ".effector", "missing; " + expected_effector);
    const json& e = c["effector"];
    bool found = false;
    if (e.is_string()) {
      for (std::size_t k = 0; k < kEffectorNames.size(); ++k) {
        if (kEffectorNames[k] == e.get<std::string>()) {
          out.effector = static_cast<Effector>(k);
          found = true;
        }
      }
    }
    if (!found) Fail(path + ".effector", expected_effector + ", found " + Describe(e));

    const bool has_pos = c.contains("position");
    const bool has_off = c.contains("offset");
    if (has_pos == has_off) {
      Fail(path, has_pos ? "expected exactly one of position and offset, found both"
                         : "expected exactly one of position and offset, found neither");
    }
    out.is_offset = has_off;
    out.target =
        has_pos ? Vector(c["position"], path + ".position") : Vector(c["offset"], path + ".offset");

    if (c.contains("orientation")) {
      if (out.effector == Effector::kRoot) {
        Fail(path + ".orientation", "not allowed on effector root (it only moves the figure)");
      }
      out.orientation = Orientation(c["orientation"], path + ".orientation");
    }
    if (c.contains("elbow")) {
      if (out.effector != Effector::kLeftHand && out.effector != Effector::kRightHand) {
        Fail(path + ".elbow", "only allowed on left_hand and right_hand, found effector " +
                                  std::string(EffectorName(out.effector)));
      }
      out.elbow = Vector(c["elbow"], path + ".elbow");
    }
    out.k_given = c.contains("k");
    out.k = out.k_given ? NonNegativeInt(c["k"], path + ".k") : default_k;
    return out;
  }

  const std::string& source_;
};

}  // namespace

std::string_view EffectorName(Effector e) { return kEffectorNames[static_cast<std::size_t>(e)]; }

ConstraintSet Parse(std::string_view text, const std::string& source) {
  const json doc = json_text::ParseJsonText(text, source);
  return Validator(source).Run(doc);
}

ConstraintSet ReadFile(const std::string& path) {
  const std::string text = io::ReadWholeFile(path);
  return Parse(text, path);
}

std::vector<roles::Role> RequiredRoles(Effector e) {
  using roles::Role;
  switch (e) {
    case Effector::kLeftHand:
      return {Role::kChest, Role::kLeftCollar, Role::kLeftShoulder, Role::kLeftElbow,
              Role::kLeftWrist};
    case Effector::kRightHand:
      return {Role::kChest, Role::kRightCollar, Role::kRightShoulder, Role::kRightElbow,
              Role::kRightWrist};
    case Effector::kLeftFoot:
      return {Role::kLeftHip, Role::kLeftKnee, Role::kLeftAnkle};
    case Effector::kRightFoot:
      return {Role::kRightHip, Role::kRightKnee, Role::kRightAnkle};
    case Effector::kHead:
      return {Role::kChest, Role::kNeck, Role::kHead};
    case Effector::kRoot:
      return {};
  }
  return {};
}

std::optional<roles::Role> EffectorRole(Effector e) {
  const std::vector<roles::Role> chain = RequiredRoles(e);
  if (chain.empty()) return std::nullopt;
  return chain.back();
}

void CheckAgainstClip(const ConstraintSet& set, int num_frames, const roles::RoleMap& map,
                      const skeleton::Skeleton& skeleton) {
  auto fail = [&](const std::string& msg) { throw InputError(set.source, 0, 0, msg); };
  std::map<std::pair<int, Effector>, int> seen;  // (frame, effector) -> constraint index
  for (const Constraint& c : set.constraints) {
    const std::string path = "constraints[" + std::to_string(c.index) + "]";
    if (c.frame < 0 || c.frame >= num_frames) {
      fail(path + ".frame = " + std::to_string(c.frame) + " is outside [0, " +
           std::to_string(num_frames - 1) + "] (the clip has " + std::to_string(num_frames) +
           " frames)");
    }
    std::string missing;
    for (roles::Role r : RequiredRoles(c.effector)) {
      if (map[r] < 0) {
        if (!missing.empty()) missing += ", ";
        missing += roles::RoleKey(r);
      }
    }
    if (!missing.empty()) {
      fail(path + ".effector: " + std::string(EffectorName(c.effector)) +
           " needs roles that are not mapped in this clip: " + missing +
           " (map them in skeleton.roles or with --roles)");
    }
    if (c.effector == Effector::kRoot) {
      bool has_position = false;
      for (int a : skeleton.joint(0).position_channel) has_position = has_position || a >= 0;
      if (!has_position) {
        fail(path + ".effector: root needs position channels on the root joint " +
             nlohmann::json(skeleton.joint(0).name)
                 .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
             ", which has none");
      }
    }
    auto [it, inserted] = seen.emplace(std::make_pair(c.frame, c.effector), c.index);
    if (!inserted) {
      fail(path + ".frame: constraints[" + std::to_string(it->second) + "] and " + path +
           " both constrain " + std::string(EffectorName(c.effector)) + " at frame " +
           std::to_string(c.frame));
    }
  }
}

}  // namespace mwarp::constraints
