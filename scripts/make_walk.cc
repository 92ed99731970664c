// Generates data/walk.bvh: a procedural walk on a plausible adult skeleton (about 169 cm), made by
// the project so the repository ships a clip it may redistribute. The rig uses the paper's joint
// names (Hip, Chest, Neck, Head, lCollar ... rAnkle) with an Abdomen joint between Hip and Chest;
// every rotation channel line is "Zrotation Xrotation Yrotation" (the paper's Z-X-Y), the root
// has "Xposition Yposition Zposition" first. Y is up, the figure walks towards +Z, its left is +X.
// Units: centimetres. 150 frames at 30 frames per second (5 s, four and a half strides).
//
// Poses are built as rotation matrices (e.g. "arm lowered from the T-pose, then swung about the
// world X axis") and decomposed into the channel order with mwarp::MatrixToEuler, so the file is
// what a capture of such a motion would hold. Output is deterministic ("%.6f"), LF line endings.
//
// Usage: mwarp_make_walk > data/walk.bvh   (a test checks that data/walk.bvh is this output)
//        mwarp_make_walk --metres --fps 120 > data/walk_m120.bvh
// The variant is the same walk in metres (every length / 100, still "%.6f") sampled at 120 frames
// per second (600 frames): a clip of another scale and frame rate for library-wide constraint
// files (README "A constraint file for a whole library"; a test checks it too).
//        mwarp_make_walk --planted > data/walk_planted.bvh
//        mwarp_make_walk --planted --contacts > data/walk_planted.contacts.json
// The classic walk's feet slide (its legs swing by formula); the planted walk (below) puts each
// foot down and keeps it there, and --contacts writes the spans it planted them for: the ground
// truth of tests/contacts.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "core/euler.h"
#include "core/types.h"

namespace {

using mwarp::AxisRotation;
using mwarp::kDegToRad;
using mwarp::kRadToDeg;
using mwarp::Mat3;
using mwarp::Vec3;

constexpr int kX = 0, kY = 1, kZ = 2;
constexpr double kSeconds = 5.0;
constexpr double kStride = 1.1;  // seconds per gait cycle (two steps)
constexpr double kSpeed = 120;   // cm per second

Mat3 R(int axis, double deg) { return AxisRotation(axis, deg * kDegToRad); }

// Lengths are written in centimetres x this (1, or 0.01 for metres).
double g_scale = 1.0;
// Frames and their time (--fps; 150 at 1/30 s by default).
int g_frames = 150;
double g_frame_time = 1.0 / 30.0;

struct Out {
  std::string text;
  void Line(int depth, const std::string& s) {
    text.append(static_cast<size_t>(depth), '\t');
    text += s;
    text += '\n';
  }
};

std::string Offset(double x, double y, double z) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "OFFSET %.6f %.6f %.6f", x * g_scale, y * g_scale, z * g_scale);
  return buf;
}

void Joint(Out& o, int depth, const char* kind, const char* name, Vec3 off, bool root = false) {
  o.Line(depth, std::string(kind) + " " + name);
  o.Line(depth, "{");
  o.Line(depth + 1, Offset(off.x(), off.y(), off.z()));
  o.Line(depth + 1, root ? "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
                         : "CHANNELS 3 Zrotation Xrotation Yrotation");
}

void EndSite(Out& o, int depth, Vec3 off) {
  o.Line(depth, "End Site");
  o.Line(depth, "{");
  o.Line(depth + 1, Offset(off.x(), off.y(), off.z()));
  o.Line(depth, "}");
}

void Close(Out& o, int depth) { o.Line(depth, "}"); }

// Channel values (degrees) of a local rotation in Z-X-Y order.
void Push(std::vector<double>& v, const Mat3& local) {
  static const mwarp::EulerOrder kZXY = *mwarp::EulerOrder::FromString("ZXY");
  const Vec3 e = mwarp::MatrixToEuler(kZXY, local) * kRadToDeg;
  v.insert(v.end(), {e[0], e[1], e[2]});
}

// Root rotation at gait phase `ph` (radians).
Mat3 RootRotation(double ph) { return R(kY, 6 * std::sin(ph)) * R(kZ, 3 * std::cos(ph)); }

// Root rotation, spine, neck, head and arms at gait phase `ph`: the channels after the root's
// position and before the legs.
void UpperBody(std::vector<double>& v, double ph) {
  const double sw = std::sin(ph);
  Push(v, RootRotation(ph));
  Push(v, R(kX, 4 + std::cos(2 * ph)) * R(kY, -3 * sw));  // Abdomen: lean forward
  Push(v, R(kY, -5 * sw) * R(kX, 3));                     // Chest: counter-rotation
  Push(v, R(kX, -5));                                     // Neck
  Push(v, R(kY, 2 * sw) * R(kX, -2));                     // Head keeps the gaze level
  for (int s = 0; s < 2; ++s) {
    const double x = s == 0 ? 1.0 : -1.0;
    const double swing = (s == 0 ? -1.0 : 1.0) * 22 * sw;  // arms swing against the legs
    Push(v, R(kZ, 2 * x * std::cos(2 * ph)));              // Collar: a slight shrug
    // Shoulder: lowered 78 degrees from the T-pose, then swung about the world X axis.
    Push(v, R(kX, -swing) * R(kZ, -78 * x));
    // Elbow: flexed forward more on the forward swing; forearm turned a little.
    const double flex = 18 + 14 * std::max(0.0, -swing / 22);
    Push(v, R(kY, -flex * x) * R(kX, 5 * x));
    Push(v, R(kZ, -8 * x) * R(kY, 4 * x * sw));  // Wrist
  }
}

// One frame line, "%.6f" values.
void FrameLine(Out& o, const std::vector<double>& v) {
  std::string line;
  char buf[32];
  for (size_t i = 0; i < v.size(); ++i) {
    double value = std::abs(v[i]) < 5e-7 ? 0.0 : v[i];  // no "-0.000000"
    std::snprintf(buf, sizeof buf, "%.6f", value);
    if (i) line += ' ';
    line += buf;
  }
  o.Line(0, line);
}

void Header(Out& o) {
  o.Line(0, "HIERARCHY");
  Joint(o, 0, "ROOT", "Hip", {0, 0, 0}, true);
  Joint(o, 1, "JOINT", "Abdomen", {0, 10, 0});
  Joint(o, 2, "JOINT", "Chest", {0, 15, 0});
  Joint(o, 3, "JOINT", "Neck", {0, 22, 0});
  Joint(o, 4, "JOINT", "Head", {0, 9, 0});
  EndSite(o, 5, {0, 18, 0});
  Close(o, 4);
  Close(o, 3);
  const char* sides[2] = {"l", "r"};
  for (int s = 0; s < 2; ++s) {
    const double x = s == 0 ? 1.0 : -1.0;  // left arm along +X in the T-pose
    const std::string p = sides[s];
    Joint(o, 3, "JOINT", (p + "Collar").c_str(), {3 * x, 18, 0});
    Joint(o, 4, "JOINT", (p + "Shoulder").c_str(), {15 * x, 0, 0});
    Joint(o, 5, "JOINT", (p + "Elbow").c_str(), {28 * x, 0, 0});
    Joint(o, 6, "JOINT", (p + "Wrist").c_str(), {25 * x, 0, 0});
    EndSite(o, 7, {17 * x, 0, 0});
    for (int d = 6; d >= 3; --d) Close(o, d);
  }
  Close(o, 2);
  Close(o, 1);
  for (int s = 0; s < 2; ++s) {
    const double x = s == 0 ? 1.0 : -1.0;
    const std::string p = sides[s];
    Joint(o, 1, "JOINT", (p + "Hip").c_str(), {9 * x, -3, 0});
    Joint(o, 2, "JOINT", (p + "Knee").c_str(), {0, -43, 0});
    Joint(o, 3, "JOINT", (p + "Ankle").c_str(), {0, -42, 0});
    EndSite(o, 4, {0, -7, 15});
    for (int d = 3; d >= 1; --d) Close(o, d);
  }
  Close(o, 0);
  o.Line(0, "MOTION");
  o.Line(0, "Frames: " + std::to_string(g_frames));
  char frame_time[32];
  std::snprintf(frame_time, sizeof frame_time, "Frame Time: %.6f", g_frame_time);
  o.Line(0, frame_time);
}

void ClassicWalk(Out& o) {
  std::vector<double> v;
  for (int f = 0; f < g_frames; ++f) {
    v.clear();
    const double t = f * g_frame_time;
    const double ph = 2 * mwarp::kPi * t / kStride;  // gait phase; left foot forward at ph = pi/2
    const double sw = std::sin(ph);
    // Root: forward travel, double-frequency bob and a small sideways sway, a little hip yaw.
    v.insert(v.end(), {2.0 * std::sin(ph) * g_scale, (93.0 + 2.0 * std::cos(2 * ph)) * g_scale,
                       kSpeed * t * g_scale});
    UpperBody(v, ph);
    for (int s = 0; s < 2; ++s) {
      const double leg = s == 0 ? sw : -sw;  // > 0: this leg swings forward
      const double c = s == 0 ? std::cos(ph) : -std::cos(ph);
      Push(v, R(kX, -25 * leg) * R(kZ, (s == 0 ? -2.0 : 2.0)));  // Hip flexion
      // Knee: flexes during swing (leg moving forward), nearly straight in stance.
      const double knee = 6 + 55 * std::max(0.0, c) * std::max(0.0, c);
      Push(v, R(kX, knee));
      Push(v, R(kX, -10 * leg - 0.4 * knee + 8));  // Ankle keeps the foot roughly level
    }
    FrameLine(o, v);
  }
}

// ---- The planted walk (--planted): feet that rest on the ground ----
// Ground y = 0. Each foot is in stance for the first kStanceShare of its gait cycle (the right
// foot half a cycle after the left), resting flat (world orientation identity: End Site 7 cm
// below and 15 cm ahead of the ankle, so the toe touches y = 0) with its ankle at (+-10,
// kAnkleHeight, z_k); in swing it travels to the next plant, z_k + kPlantedSpeed x kStride, along
// (1 - cos(pi u)) / 2 and lifted by kLift x sin(pi u), u in [0, 1) the share of the swing. The
// hips travel at kPlantedSpeed, bob with the steps and sway; the legs are solved by two-bone IK
// (knee bending forward), the upper body is the classic walk's.
constexpr double kStanceShare = 0.6;
constexpr double kPlantedSpeed = 100;  // cm per second
constexpr double kAnkleHeight = 7;     // cm, a flat foot on y = 0
constexpr double kLift = 10;           // cm, swing clearance at mid-swing
constexpr double kThigh = 43, kShin = 42;

// Gait phase of foot s (0 left, 1 right) at time t, in [0, 1), and its cycle index.
double FootPhase(int s, double t, int* cycle) {
  const double c = t / kStride - (s == 0 ? 0.0 : 0.5);
  const double k = std::floor(c);
  *cycle = static_cast<int>(k);
  return c - k;
}

bool InStance(int s, double t) {
  int k = 0;
  return FootPhase(s, t, &k) < kStanceShare;
}

// Where cycle k's stance plants foot s: under the hips at mid-stance.
Vec3 Plant(int s, int k) {
  const double t_mid = kStride * (k + (s == 0 ? 0.0 : 0.5) + kStanceShare / 2);
  return {s == 0 ? 10.0 : -10.0, kAnkleHeight, kPlantedSpeed * t_mid};
}

Vec3 AnkleAt(int s, double t) {
  int k = 0;
  const double phase = FootPhase(s, t, &k);
  if (phase < kStanceShare) return Plant(s, k);
  const double u = (phase - kStanceShare) / (1 - kStanceShare);
  const Vec3 a = Plant(s, k), b = Plant(s, k + 1);
  Vec3 p = a + (b - a) * (1 - std::cos(mwarp::kPi * u)) / 2;
  p.y() += kLift * std::sin(mwarp::kPi * u);
  return p;
}

Vec3 RootAt(double t) {
  const double ph = 2 * mwarp::kPi * t / kStride;
  // Highest at each foot's mid-stance (t / kStride = 0.3, 0.8), lowest in double support.
  const double bob = std::cos(4 * mwarp::kPi * (t / kStride - kStanceShare / 2));
  return {1.5 * std::sin(ph), 86.0 + 1.5 * bob, kPlantedSpeed * t};
}

// world_R_bone for a leg bone pointing along `dir` (its rest direction is -Y), knee hinge axis
// along p x dir where p is the forward direction perpendicular to the leg.
Mat3 BoneFrame(const Vec3& dir, const Vec3& p) {
  Mat3 r;
  r.col(0) = p.cross(dir).normalized();
  r.col(1) = -dir;
  r.col(2) = r.col(0).cross(r.col(1));
  return r;
}

void PlantedWalk(Out& o) {
  std::vector<double> v;
  for (int f = 0; f < g_frames; ++f) {
    v.clear();
    const double t = f * g_frame_time;
    const double ph = 2 * mwarp::kPi * t / kStride;
    const Vec3 root = RootAt(t);
    v.insert(v.end(), {root.x() * g_scale, root.y() * g_scale, root.z() * g_scale});
    UpperBody(v, ph);
    const Mat3 world_R_root = RootRotation(ph);
    for (int s = 0; s < 2; ++s) {
      const Vec3 hip = root + world_R_root * Vec3(s == 0 ? 9.0 : -9.0, -3, 0);
      const Vec3 ankle = AnkleAt(s, t);
      const Vec3 d = ankle - hip;
      const double len = d.norm();
      if (len > kThigh + kShin - 1) {
        std::fprintf(stderr, "make_walk: frame %d: leg %d out of reach (%g)\n", f, s, len);
        std::exit(1);
      }
      const Vec3 dn = d / len;
      const Vec3 fwd = (Vec3::UnitZ() - Vec3::UnitZ().dot(dn) * dn).normalized();
      const double cos_a = (kThigh * kThigh + len * len - kShin * kShin) / (2 * kThigh * len);
      const double a = std::acos(cos_a);
      const Vec3 thigh = std::cos(a) * dn + std::sin(a) * fwd;
      const Vec3 knee = hip + kThigh * thigh;
      const Vec3 shin = (ankle - knee).normalized();
      const Mat3 world_R_thigh = BoneFrame(thigh, fwd);
      const Mat3 world_R_shin = BoneFrame(shin, fwd);
      Push(v, world_R_root.transpose() * world_R_thigh);
      Push(v, world_R_thigh.transpose() * world_R_shin);
      Push(v, world_R_shin.transpose());  // the foot level: world_R_foot = identity
    }
    FrameLine(o, v);
  }
}

// The planted walk's contacts as the generator made them (--planted --contacts): per foot, every
// run of stance frames with its plant.
void PlantedContacts(Out& o) {
  o.Line(0, "{");
  o.Line(1, "\"clip\": \"walk_planted.bvh\",");
  o.Line(1, "\"ground_height\": 0,");
  o.Line(1, "\"contacts\": [");
  std::vector<std::string> rows;
  for (int s = 0; s < 2; ++s) {
    int start = -1;
    for (int f = 0; f <= g_frames; ++f) {
      const bool on = f < g_frames && InStance(s, f * g_frame_time);
      if (on && start < 0) start = f;
      if (!on && start >= 0) {
        int k = 0;
        FootPhase(s, start * g_frame_time, &k);
        const Vec3 p = Plant(s, k) * g_scale;
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "{\"effector\": \"%s\", \"start\": %d, \"end\": %d, \"position\": [%.6f, "
                      "%.6f, %.6f]}",
                      s == 0 ? "left_foot" : "right_foot", start, f - 1, p.x(), p.y(), p.z());
        rows.push_back(buf);
        start = -1;
      }
    }
  }
  for (size_t i = 0; i < rows.size(); ++i) o.Line(2, rows[i] + (i + 1 < rows.size() ? "," : ""));
  o.Line(1, "]");
  o.Line(0, "}");
}

}  // namespace

int main(int argc, char** argv) {
  int fps = 30;
  bool planted = false, contacts = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--metres") == 0) {
      g_scale = 0.01;
    } else if (std::strcmp(argv[i], "--fps") == 0 && i + 1 < argc) {
      fps = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--planted") == 0) {
      planted = true;
    } else if (std::strcmp(argv[i], "--contacts") == 0) {
      contacts = true;
    } else {
      std::fprintf(stderr,
                   "usage: mwarp_make_walk [--metres] [--fps N] [--planted [--contacts]]\n");
      return 2;
    }
  }
  if (fps < 1 || fps > 1000) {
    std::fprintf(stderr, "mwarp_make_walk: --fps must be 1 to 1000\n");
    return 2;
  }
  if (contacts && !planted) {
    std::fprintf(stderr, "mwarp_make_walk: --contacts needs --planted\n");
    return 2;
  }
  g_frames = static_cast<int>(std::lround(kSeconds * fps));
  g_frame_time = 1.0 / fps;
  Out o;
  if (contacts) {
    PlantedContacts(o);
  } else {
    Header(o);
    if (planted) {
      PlantedWalk(o);
    } else {
      ClassicWalk(o);
    }
  }
  std::fwrite(o.text.data(), 1, o.text.size(), stdout);
  return 0;
}
