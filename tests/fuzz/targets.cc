#include "fuzz/targets.h"

#include <bit>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "bvh/bvh.h"
#include "constraints/constraints.h"
#include "core/error.h"
#include "edit/edit.h"
#include "report/report.h"
#include "roles/roles.h"
#include "skeleton/skeleton.h"

#ifndef MWARP_SOURCE_DIR
#error "MWARP_SOURCE_DIR must name the source tree (for data/walk.bvh)"
#endif

namespace mwarp::fuzz {
namespace {

// A broken property is a bug: report it and abort, so libFuzzer (and the replay test) see it.
[[noreturn]] void Broken(const char* what) {
  std::fprintf(stderr, "fuzz property broken: %s\n", what);
  std::abort();
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  }
  return true;
}

// Parse(Write(clip, values)) must give `values` back exactly, and nothing non-finite is written.
void CheckRoundTrip(const bvh::Clip& clip, const std::vector<double>& values) {
  for (double v : values) {
    if (!std::isfinite(v)) Broken("a value to write is not finite");
  }
  const std::string text = bvh::Write(clip, values);
  bvh::Clip again;
  try {
    again = bvh::Parse(text, clip.source);
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    Broken("the writer's output does not parse");
  }
  if (!SameBits(again.values, values)) Broken("Parse(Write(values)) != values");
}

// "nan", "inf", "infinity" in any case as a whole word (how printf and fmt write them).
bool HasNonFiniteWord(std::string_view text) {
  const auto is_letter = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0; };
  std::size_t i = 0;
  while (i < text.size()) {
    if (!is_letter(text[i])) {
      ++i;
      continue;
    }
    std::size_t j = i;
    std::string word;
    while (j < text.size() && is_letter(text[j])) {
      word += static_cast<char>(std::tolower(static_cast<unsigned char>(text[j])));
      ++j;
    }
    if (word == "nan" || word == "inf" || word == "infinity") return true;
    i = j;
  }
  return false;
}

std::string_view Text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace

int FuzzBvh(const std::uint8_t* data, std::size_t size) {
  bvh::Clip clip;
  try {
    clip = bvh::Parse(std::string(Text(data, size)), "fuzz.bvh");
  } catch (const InputError&) {
    return 0;
  }
  if (bvh::Write(clip, clip.values) != clip.text) Broken("Write(clip, clip.values) != the file");
  // Change every other value (finite results only) and check the rewritten lines.
  std::vector<double> changed = clip.values;
  for (std::size_t i = 0; i < changed.size(); i += 2) {
    const double v = changed[i] * 0.5 + 0.25;
    if (std::isfinite(v)) changed[i] = v;
  }
  CheckRoundTrip(clip, changed);
  return 0;
}

int FuzzConstraints(const std::uint8_t* data, std::size_t size) {
  try {
    const constraints::ConstraintSet set = constraints::Parse(Text(data, size), "fuzz.json");
    for (const constraints::Constraint& c : set.constraints) {
      if (!c.target.allFinite()) Broken("a constraint target is not finite");
      if (c.orientation && std::abs(c.orientation->norm() - 1.0) > 1e-9) {
        Broken("an orientation is not a unit quaternion");
      }
      if (c.k < 0 || c.frame < 0) Broken("negative k or frame");
    }
  } catch (const InputError&) {
  }
  return 0;
}

int FuzzEdit(const std::uint8_t* data, std::size_t size) {
  struct Walk {
    bvh::Clip clip = bvh::ReadFile(std::string(MWARP_SOURCE_DIR) + "/data/walk.bvh");
    skeleton::Skeleton skeleton{clip, skeleton::DetectPositionPolicy(clip)};
  };
  static const Walk* walk = new Walk();  // read once; never freed (no leak report: reachable)
  try {
    const constraints::ConstraintSet set = constraints::Parse(Text(data, size), "fuzz.json");
    roles::RoleMap map = roles::DetectRoles(walk->skeleton);
    roles::ApplyOverrides(walk->skeleton, set.role_overrides, set.source, "skeleton.roles", &map);
    constraints::CheckAgainstClip(set, walk->clip.num_frames, map, walk->skeleton);
    const edit::EditResult result =
        edit::Edit(walk->clip, walk->skeleton, map, set, edit::EditOptions{});
    CheckRoundTrip(walk->clip, result.values);
    const std::string json = report::ToJson(result.report);
    const std::string csv = report::ToCsv(result.report);
    if (HasNonFiniteWord(csv)) Broken("the CSV report holds a NaN or Inf");
    if (json.empty()) Broken("empty JSON report");
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace mwarp::fuzz
