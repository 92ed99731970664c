// Large JSON inputs generated in memory, for the linear-time test (tests/constraints) and the JSON
// benchmark (bench/json). Deterministic: the same arguments give the same bytes on every machine.
#pragma once

#include <cstddef>
#include <string>

namespace mwarp::testdata {

// A valid constraint file (version 1) of `n` constraints, one per line, about 96 bytes each
// (100,000 constraints: 9.6 MB; 523,000: 50 MB). Every effector, position and offset, quaternion
// and Euler orientations, elbows and k appear; frames are 0 .. n-1 (so CheckAgainstClip would
// need a clip of n frames; Parse alone does not look at the clip).
inline std::string GenerateConstraintFile(int n) {
  static constexpr const char* kEffectors[] = {"right_hand", "left_foot", "head",
                                               "left_hand",  "root",      "right_foot"};
  std::string text = "{\"version\": 1, \"defaults\": {\"k\": 20}, \"constraints\": [\n";
  text.reserve(static_cast<std::size_t>(n) * 100 + 100);
  for (int i = 0; i < n; ++i) {
    const int e = i % 6;
    const std::string x = std::to_string((i * 37) % 1000) + "." + std::to_string(i % 97);
    const std::string y = std::to_string(100 + (i * 11) % 60) + ".25";
    std::string z = "-";  // (not "-" + s: a GCC 12 -Wrestrict false positive)
    z += std::to_string((i * 7) % 300) + ".5";
    text += "  {\"frame\": " + std::to_string(i) + ", \"effector\": \"" + kEffectors[e] + "\", ";
    text += (i % 3 == 0 ? "\"offset\": [" : "\"position\": [") + x + ", " + y + ", " + z + "]";
    if (e == 0 || e == 3) {
      if (i % 4 == 0) text += ", \"elbow\": [" + z + ", " + y + ", 10]";
      if (i % 4 == 1) text += ", \"orientation\": {\"quaternion\": [0.7071, 0, 0.7071, 0]}";
    } else if (e == 2 && i % 4 == 2) {
      text += ", \"orientation\": {\"euler_deg\": [10, 20.5, -30], \"order\": \"ZXY\"}";
    }
    if (i % 5 == 0) text += ", \"k\": " + std::to_string(i % 40);
    text += i + 1 < n ? "},\n" : "}\n";
  }
  text += "]}\n";
  return text;
}

// `{"version": 1, "constraints": [{}, {}, ...]}` with `n` empty objects (3 bytes each):
// syntactically valid, rejected by validation ("constraints[0].effector: missing; ..."). The
// issue's worst case for the old parser, whose time grew with the square of the number of objects
// in one array.
inline std::string GenerateEmptyObjects(int n) {
  std::string text = "{\"version\": 1, \"constraints\": [";
  text.reserve(static_cast<std::size_t>(n) * 3 + 40);
  for (int i = 0; i < n; ++i) text += i + 1 < n ? "{}," : "{}";
  text += "]}";
  return text;
}

}  // namespace mwarp::testdata
