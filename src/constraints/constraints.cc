#include "constraints/constraints.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <utility>

#include "core/error.h"
#include "core/euler.h"
#include "json/json.h"

namespace mwarp::constraints {

namespace {

namespace type = json_text::type;
using json_text::Key;
using json_text::kOptional;
using json_text::kRequired;

using figure::Role;

constexpr Role kLeftArm[] = {Role::kChest, Role::kLeftCollar, Role::kLeftShoulder, Role::kLeftElbow,
                             Role::kLeftWrist};
constexpr Role kRightArm[] = {Role::kChest, Role::kRightCollar, Role::kRightShoulder,
                              Role::kRightElbow, Role::kRightWrist};
constexpr Role kLeftLeg[] = {Role::kLeftHip, Role::kLeftKnee, Role::kLeftAnkle};
constexpr Role kRightLeg[] = {Role::kRightHip, Role::kRightKnee, Role::kRightAnkle};
constexpr Role kHeadChain[] = {Role::kChest, Role::kNeck, Role::kHead};

// The effector table (constraints.h), in Effector order.
constexpr EffectorInfo kEffectors[] = {
    {Effector::kLeftHand, "left_hand", "the left wrist joint", Chain::kArm, 0, kLeftArm, true,
     true},
    {Effector::kRightHand, "right_hand", "the right wrist joint", Chain::kArm, 1, kRightArm, true,
     true},
    {Effector::kLeftFoot, "left_foot", "the left ankle joint", Chain::kLeg, 0, kLeftLeg, true,
     false},
    {Effector::kRightFoot, "right_foot", "the right ankle joint", Chain::kLeg, 1, kRightLeg, true,
     false},
    {Effector::kHead, "head", "the head joint", Chain::kHead, -1, kHeadChain, true, false},
    {Effector::kRoot,
     "root",
     "every joint, moved by one vector",
     Chain::kRoot,
     -1,
     {},
     false,
     false},
};

// The names for the reader's "one of ..." check, from the table.
constexpr std::array<std::string_view, std::size(kEffectors)> kEffectorNames = [] {
  std::array<std::string_view, std::size(kEffectors)> names{};
  for (std::size_t i = 0; i < names.size(); ++i) names[i] = kEffectors[i].name;
  return names;
}();

// A quaternion whose norm is below this is "zero": normalising it would blow rounding noise up by
// more than 1e9, so its direction is meaningless.
constexpr double kMinQuaternionNorm = 1e-9;

// Largest magnitude of any number in a position, offset, elbow, quaternion or Euler angle. Beyond
// it the solver's squared lengths (and a root moved by it) leave the range of a double; 1e12 is
// a million kilometres in millimetres.
constexpr json_text::Bound kMaxMagnitude{1e12, "1e12"};

// Largest time or k_seconds: 1e9 s is 30 years of capture, and keeps time / frame time far inside
// a double's exact integers for any frame time a clip can have.
constexpr json_text::Bound kMaxSeconds{1e9, "1e9"};
constexpr std::string_view kUnitNames[] = {"file", "height"};
constexpr std::string_view kAxesNames[] = {"world", "up", "figure"};

constexpr json_text::Type kNonNegativeInt =
    type::Integer(0, std::numeric_limits<int>::max(), "an integer >= 0");
constexpr json_text::Type kVector = type::Numbers(3, kMaxMagnitude);

// The file's schema (constraints.h). Order: as messages list the keys.
constexpr Key kFileKeys[] = {
    {"version", kRequired, type::Integer(1, 1, "1")}, {"units", kOptional, type::OneOf(kUnitNames)},
    {"axes", kOptional, type::OneOf(kAxesNames)},     {"skeleton", kOptional, type::Object()},
    {"defaults", kOptional, type::Object()},          {"constraints", kRequired, type::Array()},
};
constexpr Key kSkeletonKeys[] = {{"roles", kOptional, type::Any()}};  // figure::ReadOverrides
constexpr Key kDefaultsKeys[] = {{"k", kOptional, kNonNegativeInt},
                                 {"k_seconds", kOptional, type::Number(kMaxSeconds)}};
constexpr Key kConstraintKeys[] = {
    {"frame", kOptional, kNonNegativeInt},
    {"time", kOptional, type::Number(kMaxSeconds)},
    {"effector", kRequired, type::OneOf(kEffectorNames)},
    {"position", kOptional, kVector},
    {"offset", kOptional, kVector},
    {"hold", kOptional, type::Any()},            // true (ReadHold)
    {"relative_to", kOptional, type::String()},  // ReadReference
    {"orientation", kOptional, type::Any()},     // an object, or "keep" (ReadOrientation)
    {"elbow", kOptional, kVector},
    {"k", kOptional, kNonNegativeInt},
    {"k_seconds", kOptional, type::Number(kMaxSeconds)},
};
constexpr Key kTrackKeys[] = {
    {"frames", kRequired, type::Array("an array of two frames [a, b]")},
    {"effector", kRequired, type::OneOf(kEffectorNames)},
    {"positions", kOptional, type::Array("an array of positions [[x, y, z], ...]")},
    {"hold", kOptional, type::Any()},
    {"k", kOptional, kNonNegativeInt},
    {"k_seconds", kOptional, type::Number(kMaxSeconds)},
};
// Longest track: a day at 120 fps, far beyond any clip, against a hostile "frames" range.
constexpr std::int64_t kMaxTrackFrames = 10368000;
constexpr std::string_view kRotationFrames[] = {"world", "parent"};
constexpr Key kOrientationKeys[] = {
    {"quaternion", kOptional, type::Numbers(4, kMaxMagnitude)},
    {"euler_deg", kOptional, kVector},
    {"order", kOptional, type::String("three distinct letters of X, Y, Z such as \"ZXY\"")},
    {"rotate_deg", kOptional, kVector},
    {"frame", kOptional, type::OneOf(kRotationFrames)},
};

Vec3 ToVec3(const std::array<double, 3>& a) { return Vec3(a[0], a[1], a[2]); }

// A number of seconds >= 0 at `key` of `o`.
double Seconds(const json_text::Object& o, std::string_view key) {
  const double s = o.Number(key);
  if (s < 0) {
    o.FailAt(key, "expected a number of seconds >= 0, found " + json_text::NumberText(s));
  }
  return s;
}

// What "relative_to" may name: the effectors' joints, then every role (roles.h) not already one.
const std::vector<std::string_view>& ReferenceNames() {
  static const std::vector<std::string_view> names = [] {
    std::vector<std::string_view> n;
    for (const EffectorInfo& e : kEffectors) n.push_back(e.name);
    for (int i = 0; i < figure::kNumRoles; ++i) {
      const std::string_view key = figure::RoleKey(static_cast<Role>(i));
      if (std::find(n.begin(), n.end(), key) == n.end()) n.push_back(key);
    }
    return n;
  }();
  return names;
}

Reference ReadReference(const json_text::Value& v) {
  const std::string name = v.AsString();
  Reference r;
  r.name = name;
  for (const EffectorInfo& e : kEffectors) {
    if (e.name == name) {
      if (!e.roles.empty()) r.role = e.roles.back();
      return r;
    }
  }
  r.role = figure::RoleFromKey(name);
  if (!r.role) {
    std::string list;
    const std::vector<std::string_view>& names = ReferenceNames();
    for (std::size_t i = 0; i < names.size(); ++i) {
      list += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + std::string(names[i]);
    }
    v.FailExpected("an effector or a role: " + list);
  }
  return r;
}

Quat ReadAbsolute(const json_text::Object& o) {
  if (!o.Has("quaternion") && !o.Has("euler_deg")) {
    o.Fail("expected one of quaternion, euler_deg and rotate_deg (or \"keep\"), found none");
  }
  if (o.ExactlyOneOf("quaternion", "euler_deg") == 0) {
    if (const auto order = o.Find("order")) order->Fail("only allowed with euler_deg");
    const auto q = o.Numbers<4>("quaternion");  // [w, x, y, z]
    Quat quat(q[0], q[1], q[2], q[3]);
    const double norm = quat.norm();
    if (!(norm >= kMinQuaternionNorm)) {
      o.Get("quaternion")
          .Fail("expected a non-zero quaternion [w, x, y, z], found norm " +
                json_text::NumberText(norm));
    }
    quat.coeffs() /= norm;
    return quat;
  }
  const auto e = o.Numbers<3>("euler_deg");
  const std::optional<json_text::Value> order_value = o.Find("order");
  // Required only beside euler_deg, so not declared required.
  if (!order_value) o.FailAt("order", "missing; expected e.g. \"ZXY\"");
  const std::string text = order_value->AsString(kOrientationKeys[2].type);
  const std::optional<EulerOrder> order = EulerOrder::FromString(text);
  if (!order) order_value->FailExpected(kOrientationKeys[2].type.Expected());
  const Mat3 r = EulerToMatrix(*order, Vec3(e[0], e[1], e[2]) * kDegToRad);
  return Quat(r).normalized();
}

// An absolute orientation (quaternion, euler_deg) into c->orientation, or a relative one
// (rotate_deg, "keep") into c->relative.
void ReadOrientation(const json_text::Value& v, Constraint* c) {
  if (v.is_string()) {
    if (v.AsString() != "keep") v.FailExpected("\"keep\" or an object");
    c->relative = RelativeOrientation{};
    return;
  }
  if (!v.is_object()) v.FailExpected("\"keep\" or an object");
  const json_text::Object o = v.AsObject(kOrientationKeys);
  if (o.Has("rotate_deg")) {
    for (const char* other : {"quaternion", "euler_deg", "order"}) {
      if (const auto x = o.Find(other)) x->Fail("not allowed with rotate_deg");
    }
    RelativeOrientation r;
    r.rotation = ToVec3(o.Numbers<3>("rotate_deg")) * kDegToRad;
    if (o.Has("frame")) r.parent_frame = o.OneOf("frame") == 1;
    c->relative = r;
    return;
  }
  if (const auto frame = o.Find("frame")) frame->Fail("only allowed with rotate_deg");
  c->orientation = ReadAbsolute(o);
}

// "hold": only true.
void ReadHold(const json_text::Value& v) {
  if (!v.is_boolean() || !v.ToNlohmann().get<bool>()) v.FailExpected("true");
}

// k or k_seconds of a constraint or track object into out (else the default).
void ReadK(const json_text::Object& c, int default_k, Constraint* out) {
  out->k_given = c.Has("k") || c.Has("k_seconds");
  out->k = default_k;
  if (out->k_given) {
    if (c.ExactlyOneOf("k", "k_seconds") == 0) {
      out->k = static_cast<int>(c.Integer("k"));
    } else {
      out->k_seconds = Seconds(c, "k_seconds");
    }
  }
}

// Whether an entry of "constraints" is a track (has a "frames" key).
bool IsTrack(const json_text::Value& v) {
  if (!v.is_object()) return false;
  for (const auto& [key, value] : v.AsMap(type::Object())) {
    if (key == "frames") return true;
  }
  return false;
}

// A track entry, expanded into one constraint per frame appended to `out`.
void ReadTrack(const json_text::Value& v, int entry, int default_k, std::vector<Constraint>* out) {
  const json_text::Object t = v.AsObject(kTrackKeys);
  const json_text::Value frames = t.Get("frames");
  if (frames.size() != 2) frames.FailExpected("an array of two frames [a, b]");
  std::int64_t range[2] = {0, 0};
  int i = 0;
  for (const json_text::Value f : frames.AsArray()) range[i++] = f.AsInteger(kNonNegativeInt);
  if (range[1] < range[0]) {
    frames.Fail("expected [a, b] with a <= b, found [" + std::to_string(range[0]) + ", " +
                std::to_string(range[1]) + "]");
  }
  const std::int64_t count = range[1] - range[0] + 1;
  if (count > kMaxTrackFrames) {
    frames.Fail("a track of " + std::to_string(count) + " frames; expected at most " +
                std::to_string(kMaxTrackFrames));
  }
  Constraint key;
  key.effector = static_cast<Effector>(t.OneOf("effector"));
  const bool hold = t.ExactlyOneOf("positions", "hold") == 1;
  std::vector<Vec3> positions;
  if (hold) {
    ReadHold(t.Get("hold"));
    if (Info(key.effector).chain == Chain::kRoot) {
      t.Get("hold").Fail("not allowed on root (it moves the body)");
    }
  } else {
    const json_text::Value list = t.Get("positions");
    if (static_cast<std::int64_t>(list.size()) != count) {
      list.Fail("expected " + std::to_string(count) + " positions (frames " +
                std::to_string(range[0]) + " to " + std::to_string(range[1]) + "), found " +
                std::to_string(list.size()));
    }
    positions.reserve(static_cast<std::size_t>(count));
    for (const json_text::Value p : list.AsArray())
      positions.push_back(ToVec3(p.AsNumbers<3>(kVector)));
  }
  ReadK(t, default_k, &key);
  key.hold = hold;
  for (std::int64_t f = range[0]; f <= range[1]; ++f) {
    Constraint c = key;
    c.index = static_cast<int>(out->size());
    c.frame = static_cast<int>(f);
    c.entry = entry;
    c.track_offset = static_cast<int>(f - range[0]);
    if (!hold) c.target = positions[static_cast<std::size_t>(f - range[0])];
    out->push_back(c);
  }
}

Constraint ReadConstraint(const json_text::Value& v, int index, int default_k) {
  const json_text::Object c = v.AsObject(kConstraintKeys);
  Constraint out;
  out.index = index;
  if (c.ExactlyOneOf("frame", "time") == 0) {
    out.frame = static_cast<int>(c.Integer("frame"));
  } else {
    out.time = Seconds(c, "time");
  }
  out.effector = static_cast<Effector>(c.OneOf("effector"));
  // An orientation-only goal keeps the effector where it is: an offset of zero.
  if (const auto hold = c.Find("hold")) {
    for (const char* other : {"position", "offset"}) {
      if (const auto x = c.Find(other)) x->Fail("not allowed with hold");
    }
    ReadHold(*hold);
    if (Info(out.effector).chain == Chain::kRoot)
      hold->Fail("not allowed on root (it moves the body)");
    out.hold = true;
  } else if (!c.Has("position") && !c.Has("offset") && c.Has("orientation")) {  // abs. or rel.
    out.is_offset = true;
    out.target = Vec3::Zero();
  } else {
    if (!c.Has("position") && !c.Has("offset")) {
      c.Fail("expected one of position, offset and hold (or an orientation alone), found none");
    }
    out.is_offset = c.ExactlyOneOf("position", "offset") == 1;
    out.target = ToVec3(c.Numbers<3>(out.is_offset ? "offset" : "position"));
  }
  const EffectorInfo& info = Info(out.effector);
  auto only_on = [&](const json_text::Value& value, bool (*accepts)(const EffectorInfo&)) {
    value.Fail("only allowed on " + EffectorNames(accepts) + ", found effector " +
               std::string(info.name));
  };
  if (const auto reference = c.Find("relative_to")) {
    if (!c.Has("position")) reference->Fail("only allowed with position");
    if (info.chain == Chain::kRoot) {
      only_on(*reference, [](const EffectorInfo& e) { return e.chain != Chain::kRoot; });
    }
    out.relative_to = ReadReference(*reference);
  }
  if (const auto orientation = c.Find("orientation")) {
    if (!info.orientation)
      only_on(*orientation, [](const EffectorInfo& e) { return e.orientation; });
    ReadOrientation(*orientation, &out);
  }
  if (const auto elbow = c.Find("elbow")) {
    if (!info.elbow) only_on(*elbow, [](const EffectorInfo& e) { return e.elbow; });
    out.elbow = ToVec3(c.Numbers<3>("elbow"));
  }
  ReadK(c, default_k, &out);
  return out;
}

}  // namespace

std::span<const EffectorInfo> Effectors() { return kEffectors; }

std::string_view AxesName(Axes a) { return kAxesNames[static_cast<std::size_t>(a)]; }

std::string PathOf(const Constraint& c, std::string_view key) {
  std::string p = "constraints[" + std::to_string(c.entry) + "]";
  if (!key.empty()) {
    p += '.';
    p += c.track_offset && key == "frame" ? std::string_view("frames") : key;
  }
  if (c.track_offset) p += " (frame " + std::to_string(c.frame) + ")";
  return p;
}

const EffectorInfo& Info(Effector e) {
  const EffectorInfo& info = kEffectors[static_cast<std::size_t>(e)];
  MWARP_ASSERT(info.effector == e, "effector table out of order");
  return info;
}

std::string_view EffectorName(Effector e) { return Info(e).name; }

std::string EffectorNames(bool (*accepts)(const EffectorInfo&)) {
  std::vector<std::string_view> names;
  for (const EffectorInfo& e : kEffectors) {
    if (accepts(e)) names.push_back(e.name);
  }
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) s += i + 1 == names.size() ? " and " : ", ";
    s += names[i];
  }
  return s;
}

void ApplyDefaultK(std::optional<int> k, ConstraintSet* set) {
  if (!k) return;
  set->default_k = *k;
  for (Constraint& c : set->constraints) {
    if (!c.k_given) c.k = *k;
  }
}

ConstraintSet Parse(std::string_view text, const std::string& source) {
  const json_text::Document doc = json_text::ParseJsonText(text, source);
  const json_text::Object file = json_text::Value(doc).AsObject(kFileKeys);
  ConstraintSet set;
  set.source = source;
  file.Integer("version");
  if (const auto skeleton = file.Find("skeleton")) {
    const json_text::Object sk = skeleton->AsObject(kSkeletonKeys);
    if (const auto r = sk.Find("roles")) set.role_overrides = figure::ReadOverrides(*r);
  }
  if (file.Has("units")) set.units = file.OneOf("units") == 1 ? Units::kHeight : Units::kFile;
  set.axes = set.units == Units::kHeight ? Axes::kUp : Axes::kWorld;
  if (file.Has("axes")) set.axes = static_cast<Axes>(file.OneOf("axes"));
  if (const auto defaults = file.Find("defaults")) {
    const json_text::Object d = defaults->AsObject(kDefaultsKeys);
    if (d.Has("k") || d.Has("k_seconds")) {
      if (d.ExactlyOneOf("k", "k_seconds") == 0) {
        set.default_k = static_cast<int>(d.Integer("k"));
      } else {
        set.default_k_seconds = Seconds(d, "k_seconds");
      }
    }
  }
  const json_text::Value::Elements list = file.Get("constraints").AsArray();
  set.constraints.reserve(list.size());
  int entry = 0;
  for (const json_text::Value c : list) {
    const int index = static_cast<int>(set.constraints.size());
    if (IsTrack(c)) {
      ReadTrack(c, entry, set.default_k, &set.constraints);
    } else {
      set.constraints.push_back(ReadConstraint(c, index, set.default_k));
      set.constraints.back().entry = entry;
    }
    ++entry;
  }
  return set;
}

std::optional<figure::Role> EffectorRole(Effector e) {
  const std::span<const figure::Role> chain = Info(e).roles;
  if (chain.empty()) return std::nullopt;
  return chain.back();
}

namespace {

// world_R_file of "axes": "up": the fixed turn carrying +Y onto the clip's up axis (constraints.h).
Mat3 UpTurn(const Vec3& up) {
  const int axis = up.cwiseAbs().maxCoeff() == std::abs(up.x())   ? 0
                   : up.cwiseAbs().maxCoeff() == std::abs(up.y()) ? 1
                                                                  : 2;
  const bool negative = up[axis] < 0;
  Mat3 r = Mat3::Identity();
  if (axis == 1) {
    if (negative) r = Vec3(1, -1, -1).asDiagonal();  // 180 degrees about +X
  } else if (axis == 2) {
    const double s = negative ? -1.0 : 1.0;  // +-90 degrees about +X: Y -> +-Z, Z -> -+Y
    r << 1, 0, 0, 0, 0, -s, 0, s, 0;
  } else {
    const double s = negative ? 1.0 : -1.0;  // -+90 degrees about +Z: Y -> +-X, X -> -+Y
    r << 0, -s, 0, s, 0, 0, 0, 0, 1;
  }
  return r;
}

}  // namespace

void ResolveOnClip(const ClipScale& clip, ConstraintSet* set, OutOfRange out_of_range) {
  auto fail = [&](const std::string& msg) { throw InputError(set->source, 0, 0, msg); };
  // Seconds to the nearest frame; a time beyond the last frame is left for the range check.
  auto frames = [&](double seconds) {
    MWARP_ASSERT(clip.frame_time > 0, "a clip's frame time is > 0");
    return std::round(seconds / clip.frame_time);
  };
  auto seconds = [](double s) { return fmt::format("{:g} s", s); };
  if (set->default_k_seconds) {
    const double k = frames(*set->default_k_seconds);
    if (k > std::numeric_limits<int>::max()) {
      fail("defaults.k_seconds = " + seconds(*set->default_k_seconds) + " is more than " +
           std::to_string(std::numeric_limits<int>::max()) + " frames");
    }
    set->default_k = static_cast<int>(k);
    set->default_k_seconds.reset();
    for (Constraint& c : set->constraints) {
      if (!c.k_given) c.k = set->default_k;
    }
  }
  const double scale = set->units == Units::kHeight ? clip.height : 1.0;
  if (set->units == Units::kHeight && !(clip.height > 0)) {
    fail("units: \"height\" needs the figure's height, and this clip has none (" +
         (clip.num_frames == 0 ? std::string("no frames") : "every joint at one height") + ")");
  }
  const Axes axes = set->axes;
  if (axes == Axes::kFigure && !clip.figure_axes) {
    fail("axes: \"figure\" needs the figure's hips or shoulders, and this clip has none");
  }
  const Mat3 up_turn = UpTurn(clip.up);
  const bool turn_up = axes == Axes::kUp && !up_turn.isIdentity(0.0);
  std::map<std::pair<int, Effector>, bool> keyed;  // (frame, effector) of the kept keys
  if (out_of_range == OutOfRange::kClamp) {
    for (const Constraint& c : set->constraints) {
      const double f = c.time ? frames(*c.time) : c.frame;
      if (f < clip.num_frames) keyed[{static_cast<int>(f), c.effector}] = true;
    }
  }
  std::vector<Constraint> kept;
  kept.reserve(set->constraints.size());
  int figure_frame = -1;
  Mat3 world_R_figure = Mat3::Identity();
  for (Constraint& c : set->constraints) {
    std::int64_t frame = c.frame;
    if (c.time) {
      const double f = frames(*c.time);
      if (f >= clip.num_frames) {
        if (out_of_range == OutOfRange::kError) {
          fail(PathOf(c, "time") + " = " + seconds(*c.time) + " is frame " +
               fmt::format("{:.0f}", f) + ", outside [0, " + std::to_string(clip.num_frames - 1) +
               "] (the clip has " + std::to_string(clip.num_frames) + " frames, " +
               fmt::format("{:.3f}", clip.num_frames * clip.frame_time) + " s)");
        }
        frame = static_cast<std::int64_t>(std::min(f, 9e18));
      } else {
        c.frame = static_cast<int>(f);
        frame = c.frame;
      }
    }
    if (frame >= clip.num_frames && out_of_range != OutOfRange::kError) {
      ConstraintSet::OutOfRangeKey key;
      key.path = PathOf(c);
      key.effector = c.effector;
      key.frame = frame;
      key.time = c.time;
      if (out_of_range == OutOfRange::kClamp && clip.num_frames > 0 &&
          keyed.emplace(std::make_pair(clip.num_frames - 1, c.effector), true).second) {
        key.skipped = false;
        key.clamped_to = clip.num_frames - 1;
        c.frame = clip.num_frames - 1;
        c.clamped_from = frame;
      }
      set->out_of_range.push_back(key);
      if (key.skipped) continue;
    }
    if (c.k_seconds) {
      const double k = frames(*c.k_seconds);
      if (k > std::numeric_limits<int>::max()) {
        fail(PathOf(c, "k_seconds") + " = " + seconds(*c.k_seconds) + " is more than " +
             std::to_string(std::numeric_limits<int>::max()) + " frames");
      }
      c.k = static_cast<int>(k);
    }
    if (scale != 1.0) {
      c.target *= scale;
      if (c.elbow) *c.elbow *= scale;
    }
    if (axes == Axes::kFigure || turn_up) {
      if (axes == Axes::kFigure && c.frame < clip.num_frames && c.frame != figure_frame) {
        const std::optional<Mat3> r = clip.figure_axes(c.frame);
        if (!r) {
          fail(
              PathOf(c, "frame") + ": axes \"figure\" need the figure's left and right hips or " +
              "shoulders (roles left_hip and right_hip, left_shoulder and right_shoulder) mapped " +
              "and apart across the up axis, and at frame " + std::to_string(c.frame) +
              " they are not");
        }
        world_R_figure = *r;
        figure_frame = c.frame;
      }
      const Mat3& turn = axes == Axes::kFigure ? world_R_figure : up_turn;
      const bool absolute = !c.hold && !c.is_offset && !c.relative_to;
      if (axes == Axes::kFigure && (absolute || c.elbow)) {
        const std::string key = absolute ? (c.track_offset ? "positions" : "position") : "elbow";
        fail(PathOf(c, key) + ": an absolute position in axes \"figure\" (they turn with the " +
             "figure and have no origin); give an offset or a position relative_to a joint, or " +
             "write the file in axes \"up\" or \"world\"");
      }
      if (!c.hold) c.target = turn * c.target;
      if (c.elbow) *c.elbow = turn * *c.elbow;
      if (c.orientation)
        c.orientation = Quat(turn * c.orientation->toRotationMatrix()).normalized();
      if (c.relative && !c.relative->parent_frame)
        c.relative->rotation = turn * c.relative->rotation;
    }
    kept.push_back(std::move(c));
  }
  if (kept.size() != set->constraints.size()) {
    for (std::size_t i = 0; i < kept.size(); ++i) kept[i].index = static_cast<int>(i);
  }
  set->constraints = std::move(kept);
  set->units = Units::kFile;
  set->axes = Axes::kWorld;
}

std::string ToJson(const ConstraintSet& set) {
  MWARP_ASSERT(set.units == Units::kFile && !set.default_k_seconds,
               "constraints::ToJson writes a resolved set (ResolveOnClip)");
  using nlohmann::ordered_json;
  auto vec = [](const Vec3& v) { return ordered_json::array({v.x(), v.y(), v.z()}); };
  auto dump = [](const ordered_json& j) {
    return j.dump(-1, ' ', false, ordered_json::error_handler_t::replace);
  };
  // One line per constraint, as the examples are written.
  std::string out = "{\"version\": 1,\n";
  if (!set.role_overrides.empty()) {
    out += " \"skeleton\": {\"roles\": " + dump(ordered_json(set.role_overrides)) + "},\n";
  }
  out += " \"defaults\": {\"k\": " + std::to_string(set.default_k) + "},\n \"constraints\": [";
  for (const Constraint& c : set.constraints) {
    ordered_json o;
    o["frame"] = c.frame;
    o["effector"] = EffectorName(c.effector);
    const bool orientation_only =
        c.is_offset && c.target.isZero(0.0) && !c.relative_to && (c.orientation || c.relative);
    if (c.hold) {
      o["hold"] = true;
    } else if (!orientation_only) {
      o[c.is_offset ? "offset" : "position"] = vec(c.target);
    }
    if (c.relative_to) o["relative_to"] = c.relative_to->name;
    if (c.orientation) {
      const Quat& q = *c.orientation;
      o["orientation"] = {{"quaternion", {q.w(), q.x(), q.y(), q.z()}}};
    } else if (c.relative) {
      if (c.relative->rotation.isZero(0.0) && !c.relative->parent_frame) {
        o["orientation"] = "keep";
      } else {
        o["orientation"] = {{"rotate_deg", vec(c.relative->rotation * kRadToDeg)},
                            {"frame", c.relative->parent_frame ? "parent" : "world"}};
      }
    }
    if (c.elbow) o["elbow"] = vec(*c.elbow);
    if (c.k_given) o["k"] = c.k;
    out += (c.index == 0 ? "\n  " : ",\n  ") + dump(o);
  }
  out += set.constraints.empty() ? "]}\n" : "\n ]}\n";
  return out;
}

void CheckAgainstClip(const ConstraintSet& set, int num_frames, const figure::RoleMap& map,
                      const skeleton::Skeleton& skeleton) {
  auto fail = [&](const std::string& msg) { throw InputError(set.source, 0, 0, msg); };
  std::map<std::pair<int, Effector>, int> seen;  // (frame, effector) -> constraint index
  for (const Constraint& c : set.constraints) {
    const std::string path = PathOf(c);
    if (c.frame < 0 || c.frame >= num_frames) {
      fail(PathOf(c, "frame") + " = " + std::to_string(c.frame) + " is outside [0, " +
           std::to_string(num_frames - 1) + "] (the clip has " + std::to_string(num_frames) +
           " frames)");
    }
    std::string missing;
    for (figure::Role r : Info(c.effector).roles) {
      if (map[r] < 0) {
        if (!missing.empty()) missing += ", ";
        missing += figure::RoleKey(r);
      }
    }
    if (!missing.empty()) {
      fail(PathOf(c, "effector") + ": " + std::string(EffectorName(c.effector)) +
           " needs roles that are not mapped in this clip: " + missing +
           " (map them in skeleton.roles or with --roles)");
    }
    if (c.relative_to && c.relative_to->role && map[*c.relative_to->role] < 0) {
      fail(PathOf(c, "relative_to") + ": " + c.relative_to->name + " needs the role " +
           std::string(figure::RoleKey(*c.relative_to->role)) +
           ", which is not mapped in this clip (map it in skeleton.roles or with --roles)");
    }
    if (Info(c.effector).chain == Chain::kRoot) {
      bool has_position = false;
      for (int a : skeleton.joint(0).position_channel) has_position = has_position || a >= 0;
      if (!has_position) {
        fail(PathOf(c, "effector") + ": root needs position channels on the root joint " +
             nlohmann::json(skeleton.joint(0).name)
                 .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
             ", which has none");
      }
    }
    auto [it, inserted] = seen.emplace(std::make_pair(c.frame, c.effector), c.index);
    if (!inserted) {
      fail(PathOf(c, "frame") + ": " +
           PathOf(set.constraints[static_cast<std::size_t>(it->second)]) + " and " + path +
           " both constrain " + std::string(EffectorName(c.effector)) + " at frame " +
           std::to_string(c.frame));
    }
  }
}

}  // namespace mwarp::constraints
