// Terrain: a ground height over the horizontal plane of a clip, from a height map or an analytic
// form, described by a JSON file (version 1):
//
//   {"version": 1, "height_map": "stairs.pgm", "origin": [x, z], "cell_size": c,
//    "height_scale": s, "height_offset": h}
//   {"version": 1, "slope": {"origin": [u, v], "direction": [du, dv], "angle_deg": a,
//                            "height": h}}
//   {"version": 1, "steps": {"origin": [u, v], "direction": [du, dv], "rise": r, "run": w,
//                            "count": n, "height": h}}
//   {"version": 1, "box": {"min": [u, v], "max": [u, v], "top": t, "height": h}}
//
// plus an optional "note" (anything). Exactly one of height_map, slope, steps and box.
//
// Axes: (u, v) are the two world axes perpendicular to the clip's up axis, in the order X, Y, Z
// without the up axis: X, Z for a Y-up clip, X, Y for a Z-up clip (Y, Z for X-up). A height is a
// coordinate along the up vector (p . up, so for a "-Y" up axis it is -y). World units of the
// clip (file units), angles in degrees in the file.
//
// Forms:
// - height_map: a grayscale image, binary PGM (P5, maxval 1..65535: 8-bit samples up to 255,
//   16-bit big-endian beyond) or PNG (colour type 0, bit depth 1, 2, 4, 8 or 16, interlaced or
//   not; decoded by libpng). The file name is relative to the JSON file's folder. Sample (column
//   i, row j) is the raw integer value as stored (not divided by maxval; a PNG's 0 .. 2^depth - 1,
//   so 0 .. 255 at 8 bits and 0 .. 65535 at 16); it is the height height_offset + height_scale x
//   value at (u, v) = origin + (i, j) x cell_size. Between samples: bilinear; beyond the map: the
//   nearest edge value (the position is clamped into the map). cell_size > 0; height_scale
//   (default 1) and height_offset (default 0) any finite numbers.
//   A PNG's gamma, colour-space and transparency chunks (gAMA, cHRM, sRGB, iCCP, cICP, tRNS) are
//   ignored: a height map is numbers, not light, and libpng would convert them. Colour and alpha
//   (colour types 2, 3, 4 and 6) are refused rather than converted (a colour's luminance is not a
//   height): save the map as grayscale. At most 1000000 columns and rows (libpng's limit).
// Limits, checked from the header with overflow-safe arithmetic before anything is allocated for
//   the image (a header may claim 4294967295 x 4294967295): width and height each 1 ..
//   kMaxSamples and their product at most kMaxSamples (2^26 samples: 128 MiB as 16-bit samples); a
//   PGM's data exactly width x height samples; a PNG's IDAT chunks at least 1/1032 of the
//   samples' bytes (deflate's largest ratio), so a 70-byte file cannot cost 640 MB.
// - slope: height + tan(angle_deg) x ((u, v) - origin) . d, d = direction normalised (non-zero);
//   |angle_deg| < 90.
// - steps: s = ((u, v) - origin) . d; height for s < 0, else height + rise x min(count, floor(s /
//   run) + 1): the first step's edge at the origin, each step run deep. run > 0, count >= 1.
// - box: top where min <= (u, v) <= max (both axes, inclusive), height elsewhere; min <= max.
// Normals: the unit upward normal of the surface, from the height's gradient (bilinear within a
// cell, zero beyond the map's edge along a clamped axis; zero on a step's or a box's flat parts
// and, by convention, on their edges).
//
// Errors: InputError(json, 0, 0, "<json path>: ...") for the JSON (json/json.h wording),
// InputError(map file, 0, 0, "...") for a malformed image: for a PNG the chunk framing, the header
// and the size are checked first ("PNG: truncated chunk at byte 57", "PNG: colour type 2: ...",
// "image size ..."), then whatever libpng finds is "PNG: <libpng's message>" ("PNG: IDAT: CRC
// error", "PNG: Not enough image data"), its warnings too (a damaged ancillary chunk, image data
// beyond the last row: the map is not what was written). An unreadable image is an IoError naming
// it. Every number is finite and of magnitude at most 1e12.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"

namespace mwarp::ground {

// Samples of a grayscale image, row-major: value(i, j) = values[j * width + i], raw integers,
// stored at the image's own precision (16 bits at most: 128 MiB for the largest map, not 512 as
// doubles) and converted to double where they are read (exactly: every sample is an integer below
// 2^16).
struct HeightMap {
  int width = 0, height = 0;
  int max_value = 0;  // PGM maxval; PNG 2^bit depth - 1 (255 at 8 bits, 65535 at 16)
  std::vector<std::uint16_t> values;
};

// Largest image accepted (width x height), against hostile headers: 2^26 samples. Checked before
// anything is allocated for the image.
inline constexpr std::int64_t kMaxSamples = std::int64_t{1} << 26;

// Decoders of the two formats (`source` names the file in messages).
HeightMap DecodePgm(std::string_view bytes, const std::string& source);
HeightMap DecodePng(std::string_view bytes, const std::string& source);
// By content: "P5" -> PGM, the PNG signature -> PNG, else InputError.
HeightMap DecodeImage(std::string_view bytes, const std::string& source);

enum class Form { kHeightMap, kSlope, kSteps, kBox };

struct Terrain {
  Form form = Form::kSlope;
  std::string map_path;  // height_map: the image file as opened (folder of the JSON + name)
  HeightMap map;
  double origin[2] = {0, 0};                        // height_map, slope, steps: (u, v)
  double cell_size = 1;                             // height_map
  double height_scale = 1;                          // height_map
  double height_offset = 0;                         // height_map
  double direction[2] = {1, 0};                     // slope, steps: unit
  double slope = 0;                                 // slope: tan(angle)
  double rise = 0, run = 1;                         // steps
  int count = 1;                                    // steps
  double box_min[2] = {0, 0}, box_max[2] = {0, 0};  // box
  double top = 0;                                   // box
  double height = 0;  // slope: at the origin; steps: below the first; box: outside

  // Ground height at (u, v).
  double Height(double u, double v) const;
  // (dh/du, dh/dv) at (u, v).
  std::array<double, 2> Gradient(double u, double v) const;
};

// Which world axes are u, v and the height, for an up vector (a unit +-X/Y/Z axis).
struct Axes {
  int u = 0, v = 2;
  Vec3 up = Vec3::UnitY();
};
Axes AxesFor(const Vec3& up);

// The terrain's height under a world point (along up), and its unit upward normal there (world).
double HeightUnder(const Terrain& t, const Axes& a, const Vec3& p_world);
Vec3 NormalUnder(const Terrain& t, const Axes& a, const Vec3& p_world);

// Reads a file's bytes (load::ReadTerrain's reader; a table in tests).
using FileReader = std::function<std::string(const std::string& path)>;
// The height map's path: `name` as written in the terrain file when absolute, else beside the
// terrain file `source` (its folder, up to the last '/', joined with `name`).
std::string MapPath(const std::string& source, const std::string& name);
// Parses the JSON text of `source`; a height map's file is read with `read` at the path formed
// from the folder of `source` and the file's name.
Terrain Parse(std::string_view text, const std::string& source, const FileReader& read);

}  // namespace mwarp::ground
