#include "figure/roles.h"

#include <algorithm>
#include <cctype>
#include <initializer_list>
#include <limits>

#include "core/error.h"
#include "json/json.h"

namespace mwarp::figure {

namespace {

constexpr std::array<std::string_view, kNumRoles> kRoleKeys = {
    "hips",       "chest",      "neck",         "head",           "left_collar", "left_shoulder",
    "left_elbow", "left_wrist", "right_collar", "right_shoulder", "right_elbow", "right_wrist",
    "left_hip",   "left_knee",  "left_ankle",   "right_hip",      "right_knee",  "right_ankle",
};

enum class Side { kNone, kLeft, kRight };

// A joint name split into side and base word: "mixamorig:LeftForeArm" -> (left, "forearm"),
// "Shoulder_L" -> (left, "shoulder"), "upperarm01.L" -> (left, "upperarm"), "rShldr" -> (right,
// "shldr"), "Spine1" -> (none, "spine"). The base keeps letters only, lower case.
struct NameParts {
  Side side = Side::kNone;
  std::string base;
};

// Base words of the vocabulary below; used to accept a bare "l"/"r" prefix on an all-lower-case
// name ("lhand") without reading "lowerback" as a left "owerback".
bool IsKnownBase(const std::string& b) {
  static const std::initializer_list<std::string_view> kWords = {
      "collar", "clavicle", "shoulder", "arm",      "upperarm", "shldr",   "humerus",
      "uparm",  "forearm",  "elbow",    "lowerarm", "lowarm",   "hand",    "wrist",
      "upleg",  "thigh",    "upperleg", "hip",      "femur",    "leg",     "knee",
      "shin",   "lowerleg", "calf",     "lowleg",   "foot",     "ankle",   "toe",
      "toes",   "toebase",  "buttock",  "hipjoint", "thumb",    "fingers", "eye"};
  return std::find(kWords.begin(), kWords.end(), b) != kWords.end();
}

std::string LettersLower(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (std::isalpha(static_cast<unsigned char>(c))) {
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
  }
  return out;
}

NameParts SplitName(std::string_view full) {
  // Namespace prefixes: "mixamorig:Hips", "Character1|Hips".
  std::size_t cut = full.find_last_of(":|");
  std::string_view name = cut == std::string_view::npos ? full : full.substr(cut + 1);
  NameParts parts;

  std::string lower;
  for (char c : name) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  auto take_word = [&](std::string_view word, Side side) {
    std::size_t at = lower.find(word);
    if (at == std::string::npos) return false;
    parts.side = side;
    std::string rest(name.substr(0, at));
    rest += name.substr(at + word.size());
    parts.base = LettersLower(rest);
    return true;
  };
  if (take_word("left", Side::kLeft) || take_word("right", Side::kRight)) return parts;

  auto side_of = [](char c) {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return c == 'l' ? Side::kLeft : c == 'r' ? Side::kRight : Side::kNone;
  };
  const std::size_t n = name.size();
  // Suffixes "_L", ".R", "-l", " r".
  if (n >= 3 && side_of(name[n - 1]) != Side::kNone &&
      (name[n - 2] == '_' || name[n - 2] == '.' || name[n - 2] == '-' || name[n - 2] == ' ')) {
    parts.side = side_of(name[n - 1]);
    parts.base = LettersLower(name.substr(0, n - 2));
    return parts;
  }
  // Prefixes "L_", "r.", "l-".
  if (n >= 3 && side_of(name[0]) != Side::kNone &&
      (name[1] == '_' || name[1] == '.' || name[1] == '-' || name[1] == ' ')) {
    parts.side = side_of(name[0]);
    parts.base = LettersLower(name.substr(2));
    return parts;
  }
  if (n >= 2 && side_of(name[0]) != Side::kNone) {
    // Camel case: "lCollar", "rShldr", "LHipJoint", "RThumb" (but not "ROOT": the letter after the
    // capital must be lower case, or the name must end there).
    const bool upper1 = std::isupper(static_cast<unsigned char>(name[1])) != 0;
    const bool camel = upper1 && (n == 2 || std::islower(static_cast<unsigned char>(name[2])) != 0);
    std::string rest = LettersLower(name.substr(1));
    if (camel || (!upper1 && IsKnownBase(rest))) {
      parts.side = side_of(name[0]);
      parts.base = rest;
      return parts;
    }
  }
  // Suffix "L"/"R" glued to a known word: "HandL", "shoulderR".
  if (n >= 3 && side_of(name[n - 1]) != Side::kNone &&
      std::islower(static_cast<unsigned char>(name[n - 2])) != 0) {
    std::string rest = LettersLower(name.substr(0, n - 1));
    if (IsKnownBase(rest)) {
      parts.side = side_of(name[n - 1]);
      parts.base = rest;
      return parts;
    }
  }
  parts.base = LettersLower(name);
  return parts;
}

using Words = std::initializer_list<std::string_view>;

bool In(const std::string& base, Words words) {
  return std::find(words.begin(), words.end(), base) != words.end();
}

// Role vocabulary (base words). Tiers: an earlier list wins over a later one on the same chain.
const Words kHipsWords = {"hips", "hip", "pelvis", "root"};
const Words kHeadWords = {"head"};
const Words kSpineWords = {"chest", "spine", "abdomen", "torso", "upperchest", "back"};
const Words kCollarWords = {"collar", "clavicle"};
const Words kShoulderWords = {"arm", "upperarm", "shldr", "humerus", "uparm"};
const Words kShoulderOrCollarWords = {"shoulder"};
const Words kElbowWords = {"forearm", "elbow", "lowerarm", "lowarm"};
const Words kWristWords = {"hand", "wrist"};
const Words kLegHipWords = {"upleg", "thigh", "upperleg", "hip", "femur"};
const Words kKneeWords = {"leg", "knee", "shin", "lowerleg", "calf", "lowleg"};
const Words kAnkleWords = {"foot", "ankle"};

class Detector {
 public:
  explicit Detector(const skeleton::Skeleton& s) : s_(s) {
    parts_.reserve(static_cast<std::size_t>(s.size()));
    depth_.resize(static_cast<std::size_t>(s.size()), 0);
    for (int j = 0; j < s.size(); ++j) {
      parts_.push_back(SplitName(s.joint(j).name));
      const int p = s.joint(j).parent;
      depth_[static_cast<std::size_t>(j)] =
          p == kNoParent ? 0 : depth_[static_cast<std::size_t>(p)] + 1;
    }
  }

  RoleMap Run() {
    RoleMap map;
    DetectLimb(Side::kLeft, {kWristWords}, {kElbowWords}, {kShoulderWords, kShoulderOrCollarWords},
               {kCollarWords, kShoulderOrCollarWords}, Role::kLeftWrist, Role::kLeftElbow,
               Role::kLeftShoulder, Role::kLeftCollar, &map);
    DetectLimb(Side::kRight, {kWristWords}, {kElbowWords}, {kShoulderWords, kShoulderOrCollarWords},
               {kCollarWords, kShoulderOrCollarWords}, Role::kRightWrist, Role::kRightElbow,
               Role::kRightShoulder, Role::kRightCollar, &map);
    DetectLimb(Side::kLeft, {kAnkleWords}, {kKneeWords}, {kLegHipWords}, {}, Role::kLeftAnkle,
               Role::kLeftKnee, Role::kLeftHip, std::nullopt, &map);
    DetectLimb(Side::kRight, {kAnkleWords}, {kKneeWords}, {kLegHipWords}, {}, Role::kRightAnkle,
               Role::kRightKnee, Role::kRightHip, std::nullopt, &map);
    int chest = ArmsAttachment(map);
    const int head = DetectHead(chest);
    if (chest < 0 && head >= 0) chest = SpineAbove(head);
    map[Role::kChest] = chest;
    map[Role::kHead] = head;
    if (head >= 0 && chest >= 0 && head != chest) map[Role::kNeck] = DetectNeck(chest, head);
    map[Role::kHips] = DetectHips(chest, map);
    return map;
  }

 private:
  // Chest: the joint the arms hang from (nearest common ancestor of the arm chains' parents).
  int ArmsAttachment(const RoleMap& map) const {
    const int left_arm = LimbAttachment(
        map, {Role::kLeftCollar, Role::kLeftShoulder, Role::kLeftElbow, Role::kLeftWrist});
    const int right_arm = LimbAttachment(
        map, {Role::kRightCollar, Role::kRightShoulder, Role::kRightElbow, Role::kRightWrist});
    if (left_arm >= 0 && right_arm >= 0) return CommonAncestor(left_arm, right_arm);
    return left_arm >= 0 ? left_arm : right_arm;
  }

  // Head: an unsided "head" joint, below the chest when there is one; the topmost such joint.
  int DetectHead(int chest) const {
    return Topmost([&](int j) {
      return parts_[U(j)].side == Side::kNone && In(parts_[U(j)].base, kHeadWords) &&
             (chest < 0 || IsAncestor(chest, j));
    });
  }

  // A chest without arms: the nearest spine-named ancestor of the head; -1 when none.
  int SpineAbove(int head) const {
    for (int a = s_.joint(head).parent; a != kNoParent; a = s_.joint(a).parent) {
      if (parts_[U(a)].side == Side::kNone && In(parts_[U(a)].base, kSpineWords)) return a;
    }
    return -1;
  }

  // Neck: strictly between chest and head; a joint named exactly "neck" (digits aside) wins over
  // "lowerneck"-like names; among equals the one nearest the chest.
  int DetectNeck(int chest, int head) const {
    int exact = -1, partial = -1;
    for (int a = s_.joint(head).parent; a != chest && a != kNoParent; a = s_.joint(a).parent) {
      const std::string& b = parts_[U(a)].base;
      if (parts_[U(a)].side != Side::kNone) continue;
      if (b == "neck")
        exact = a;
      else if (b.find("neck") != std::string::npos)
        partial = a;
    }
    return exact >= 0 ? exact : partial;
  }

  // Hips: an unsided hips-named joint that is an ancestor of the chest and of both leg chains;
  // otherwise their nearest common ancestor (none when that is the chest: the legs hang from it).
  int DetectHips(int chest, const RoleMap& map) const {
    std::vector<int> below;
    if (chest >= 0) below.push_back(chest);
    for (Role r : {Role::kLeftHip, Role::kLeftKnee, Role::kLeftAnkle}) {
      if (map[r] >= 0) {
        below.push_back(map[r]);
        break;
      }
    }
    for (Role r : {Role::kRightHip, Role::kRightKnee, Role::kRightAnkle}) {
      if (map[r] >= 0) {
        below.push_back(map[r]);
        break;
      }
    }
    int hips = -1;
    for (std::string_view word : kHipsWords) {  // in order of preference
      hips = Topmost([&](int j) {
        if (parts_[U(j)].side != Side::kNone || parts_[U(j)].base != word) return false;
        for (int b : below) {
          if (b == j || !IsAncestor(j, b)) return false;
        }
        return true;
      });
      if (hips >= 0) break;
    }
    if (hips < 0 && below.size() >= 2) {
      hips = below[0];
      for (std::size_t i = 1; i < below.size(); ++i) hips = CommonAncestor(hips, below[i]);
      if (hips == chest) hips = -1;  // the legs hang from the chest: no separate hips joint
    }
    return hips;
  }

  bool IsAncestor(int a, int j) const {  // a is a strict ancestor of j
    for (int p = s_.joint(j).parent; p != kNoParent; p = s_.joint(p).parent) {
      if (p == a) return true;
    }
    return false;
  }

  int CommonAncestor(int a, int b) const {
    while (depth_[U(a)] > depth_[U(b)]) a = s_.joint(a).parent;
    while (depth_[U(b)] > depth_[U(a)]) b = s_.joint(b).parent;
    while (a != b && a != kNoParent) {
      a = s_.joint(a).parent;
      b = s_.joint(b).parent;
    }
    return a;
  }

  template <typename Pred>
  int Topmost(Pred pred) const {
    int best = -1;
    for (int j = 0; j < s_.size(); ++j) {
      if (pred(j) && (best < 0 || depth_[U(j)] < depth_[U(best)])) best = j;
    }
    return best;
  }

  // The topmost same-side ancestor of `from` (within its unbroken run of same-side ancestors)
  // whose base is in the first tier that matches; -1 when none.
  int FindAbove(int from, Side side, std::initializer_list<Words> tiers) const {
    for (Words tier : tiers) {
      int found = -1;
      for (int a = s_.joint(from).parent; a != kNoParent && parts_[U(a)].side == side;
           a = s_.joint(a).parent) {
        if (In(parts_[U(a)].base, tier)) found = a;
      }
      if (found >= 0) return found;
    }
    return -1;
  }

  int FindAnywhere(Side side, std::initializer_list<Words> tiers) const {
    for (Words tier : tiers) {
      int found =
          Topmost([&](int j) { return parts_[U(j)].side == side && In(parts_[U(j)].base, tier); });
      if (found >= 0) return found;
    }
    return -1;
  }

  // A limb of three or four joints, found from its end upwards: each joint is searched among the
  // same-side ancestors of the one below it (so parent/child order and side are guaranteed); a
  // joint whose lower neighbour is missing is searched over the whole skeleton.
  void DetectLimb(Side side, std::initializer_list<Words> end_w, std::initializer_list<Words> mid_w,
                  std::initializer_list<Words> top_w, std::initializer_list<Words> base_w,
                  Role end_r, Role mid_r, Role top_r, std::optional<Role> base_r,
                  RoleMap* map) const {
    const int end = FindAnywhere(side, end_w);
    const int mid = end >= 0 ? FindAbove(end, side, mid_w) : FindAnywhere(side, mid_w);
    int top = -1;
    if (mid >= 0)
      top = FindAbove(mid, side, top_w);
    else if (end < 0)
      top = FindAnywhere(side, top_w);
    (*map)[end_r] = end;
    (*map)[mid_r] = mid;
    (*map)[top_r] = top;
    if (base_r) {
      int base = -1;
      if (top >= 0)
        base = FindAbove(top, side, base_w);
      else if (mid < 0 && end < 0)
        base = FindAnywhere(side, base_w);
      (*map)[*base_r] = base;
    }
  }

  // The first unsided ancestor of the topmost mapped joint of a limb: where the limb hangs from.
  int LimbAttachment(const RoleMap& map, std::initializer_list<Role> chain) const {
    int top = -1;
    for (Role r : chain) {
      if (map[r] >= 0) {
        top = map[r];
        break;
      }
    }
    if (top < 0) return -1;
    int a = s_.joint(top).parent;
    while (a != kNoParent && parts_[U(a)].side != Side::kNone) a = s_.joint(a).parent;
    return a;
  }

  const skeleton::Skeleton& s_;
  std::vector<NameParts> parts_;
  std::vector<int> depth_;
};

}  // namespace

std::string_view RoleKey(Role r) { return kRoleKeys[static_cast<std::size_t>(r)]; }

std::optional<Role> RoleFromKey(std::string_view key) {
  for (int i = 0; i < kNumRoles; ++i) {
    if (kRoleKeys[static_cast<std::size_t>(i)] == key) return static_cast<Role>(i);
  }
  return std::nullopt;
}

std::vector<Role> RoleMap::Missing() const {
  std::vector<Role> missing;
  for (int i = 0; i < kNumRoles; ++i) {
    if (joint[static_cast<std::size_t>(i)] < 0) missing.push_back(static_cast<Role>(i));
  }
  return missing;
}

RoleMap DetectRoles(const skeleton::Skeleton& s) { return Detector(s).Run(); }

void ApplyOverrides(const skeleton::Skeleton& s, const RoleOverrides& overrides,
                    const std::string& source, const std::string& json_path, RoleMap* map) {
  for (const auto& [key, joint_name] : overrides) {
    const std::string where = json_path + "." + key;
    const std::optional<Role> role = RoleFromKey(key);
    if (!role) {
      std::string all;
      for (std::string_view k : kRoleKeys) {
        if (!all.empty()) all += ", ";
        all += k;
      }
      throw InputError(source, 0, 0, where + ": unknown role; expected one of " + all);
    }
    const int j = s.Find(joint_name);
    if (j < 0) {
      throw InputError(source, 0, 0,
                       where + ": the clip has no joint named " +
                           nlohmann::json(joint_name)
                               .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    }
    (*map)[*role] = j;
    map->overridden[static_cast<std::size_t>(*role)] = true;
  }
}

RoleOverrides ReadOverrides(const json_text::Value& table) {
  RoleOverrides out;
  for (const auto& [key, value] :
       table.AsMap(json_text::type::Object("an object of role: joint name"))) {
    if (!RoleFromKey(key)) value.Fail("unknown role");
    out[std::string(key)] = value.AsString(json_text::type::String("a joint name (string)"));
  }
  return out;
}

RoleOverrides ParseRolesFile(std::string_view text, const std::string& source) {
  static constexpr json_text::Key kKeys[] = {
      {"roles", json_text::kRequired, json_text::type::Object("an object of role: joint name")}};
  const json_text::Document doc = json_text::ParseJsonText(text, source);
  return ReadOverrides(json_text::Value(doc).AsObject(kKeys).Get("roles"));
}

BodyMeasures Measure(const skeleton::Skeleton& s, const RoleMap& map,
                     std::span<const double> frame) {
  BodyMeasures m;
  skeleton::Pose pose;
  skeleton::ComputePose(s, frame, &pose);
  auto p = [&](Role r) { return pose.p_world[static_cast<std::size_t>(map[r])]; };
  auto dist = [&](Role a, Role b) {
    return map[a] >= 0 && map[b] >= 0 ? (p(a) - p(b)).norm() : 0.0;
  };
  m.upper_arm[0] = dist(Role::kLeftShoulder, Role::kLeftElbow);
  m.upper_arm[1] = dist(Role::kRightShoulder, Role::kRightElbow);
  m.lower_arm[0] = dist(Role::kLeftElbow, Role::kLeftWrist);
  m.lower_arm[1] = dist(Role::kRightElbow, Role::kRightWrist);
  m.upper_leg[0] = dist(Role::kLeftHip, Role::kLeftKnee);
  m.upper_leg[1] = dist(Role::kRightHip, Role::kRightKnee);
  m.lower_leg[0] = dist(Role::kLeftKnee, Role::kLeftAnkle);
  m.lower_leg[1] = dist(Role::kRightKnee, Role::kRightAnkle);

  // Up: from the feet (mean of the mapped ankles, else the hips) towards the head (else neck,
  // chest), snapped to the nearest signed world axis. +Y when neither end is mapped.
  std::optional<Vec3> low, high;
  if (map[Role::kLeftAnkle] >= 0 || map[Role::kRightAnkle] >= 0) {
    Vec3 sum = Vec3::Zero();
    int n = 0;
    for (Role r : {Role::kLeftAnkle, Role::kRightAnkle}) {
      if (map[r] >= 0) {
        sum += p(r);
        ++n;
      }
    }
    low = sum / n;
  } else if (map[Role::kHips] >= 0) {
    low = p(Role::kHips);
  }
  for (Role r : {Role::kHead, Role::kNeck, Role::kChest}) {
    if (map[r] >= 0) {
      high = p(r);
      break;
    }
  }
  if (low && high && (*high - *low).norm() > 0) {
    const Vec3 d = *high - *low;
    int axis = 0;
    d.cwiseAbs().maxCoeff(&axis);
    const double sign = d[axis] >= 0 ? 1.0 : -1.0;
    m.up = Vec3::Zero();
    m.up[axis] = sign;
    m.up_label = std::string(sign > 0 ? "+" : "-") + "XYZ"[axis];
  }

  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (int j = 0; j < s.size(); ++j) {
    const double h = m.up.dot(pose.p_world[static_cast<std::size_t>(j)]);
    lo = std::min(lo, h);
    hi = std::max(hi, h);
    if (s.joint(j).has_end_site) {
      const double e = m.up.dot(pose.EndSite(s, j));
      lo = std::min(lo, e);
      hi = std::max(hi, e);
    }
  }
  m.height = s.size() > 0 ? hi - lo : 0.0;
  return m;
}

}  // namespace mwarp::figure
