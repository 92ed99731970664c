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

}  // namespace

int main(int argc, char** argv) {
  int fps = 30;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--metres") == 0) {
      g_scale = 0.01;
    } else if (std::strcmp(argv[i], "--fps") == 0 && i + 1 < argc) {
      fps = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: mwarp_make_walk [--metres] [--fps N]\n");
      return 2;
    }
  }
  if (fps < 1 || fps > 1000) {
    std::fprintf(stderr, "mwarp_make_walk: --fps must be 1 to 1000\n");
    return 2;
  }
  const int frames = static_cast<int>(std::lround(kSeconds * fps));
  const double frame_time_s = 1.0 / fps;
  Out o;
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
  o.Line(0, "Frames: " + std::to_string(frames));
  char frame_time[32];
  std::snprintf(frame_time, sizeof frame_time, "Frame Time: %.6f", frame_time_s);
  o.Line(0, frame_time);

  std::vector<double> v;
  for (int f = 0; f < frames; ++f) {
    v.clear();
    const double t = f * frame_time_s;
    const double ph = 2 * mwarp::kPi * t / kStride;  // gait phase; left foot forward at ph = pi/2
    const double sw = std::sin(ph);
    // Root: forward travel, double-frequency bob and a small sideways sway, a little hip yaw.
    v.insert(v.end(), {2.0 * std::sin(ph) * g_scale, (93.0 + 2.0 * std::cos(2 * ph)) * g_scale,
                       kSpeed * t * g_scale});
    Push(v, R(kY, 6 * sw) * R(kZ, 3 * std::cos(ph)));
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
    for (int s = 0; s < 2; ++s) {
      const double leg = s == 0 ? sw : -sw;  // > 0: this leg swings forward
      const double c = s == 0 ? std::cos(ph) : -std::cos(ph);
      Push(v, R(kX, -25 * leg) * R(kZ, (s == 0 ? -2.0 : 2.0)));  // Hip flexion
      // Knee: flexes during swing (leg moving forward), nearly straight in stance.
      const double knee = 6 + 55 * std::max(0.0, c) * std::max(0.0, c);
      Push(v, R(kX, knee));
      Push(v, R(kX, -10 * leg - 0.4 * knee + 8));  // Ankle keeps the foot roughly level
    }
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
  std::fwrite(o.text.data(), 1, o.text.size(), stdout);
  return 0;
}
