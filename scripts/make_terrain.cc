// Generates examples/terrain/stairs_slope.pgm: the height map of the terrain example (README
// "Terrain"), made by the project. A binary 16-bit PGM (P5, maxval 65535), 25 columns x 131 rows,
// one sample per 5 cm over x in [-60, 60] cm and z in [-50, 600] cm (examples/terrain/
// stairs_slope.json says so); each sample is the height in millimetres (height_scale 0.1 cm).
// Along +z, the way data/walk_planted.bvh walks: level ground until z = 60, four stairs of 12 cm
// rise and 40 cm run, a landing at 48 cm from z = 220 to 320, then a 10-degree slope down to the
// ground again, level beyond. Deterministic, no dependencies.
//
// Usage: mwarp_make_terrain > examples/terrain/stairs_slope.pgm   (a test checks the file)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace {

constexpr int kColumns = 25, kRows = 131;
constexpr double kCell = 5, kZ0 = -50;

double HeightCm(double z) {
  if (z < 60) return 0;
  if (z < 220) return 12 * (std::floor((z - 60) / 40) + 1);
  if (z < 320) return 48;
  return std::max(0.0, 48 - std::tan(10 * 3.14159265358979323846 / 180) * (z - 320));
}

}  // namespace

int main() {
  std::string out = "P5\n# mwarp examples/terrain: stairs and a slope, millimetres\n" +
                    std::to_string(kColumns) + " " + std::to_string(kRows) + "\n65535\n";
  for (int j = 0; j < kRows; ++j) {
    const int mm = static_cast<int>(std::lround(10 * HeightCm(kZ0 + kCell * j)));
    for (int i = 0; i < kColumns; ++i) {
      out += static_cast<char>((mm >> 8) & 0xFF);
      out += static_cast<char>(mm & 0xFF);
    }
  }
  std::fwrite(out.data(), 1, out.size(), stdout);
  return 0;
}
