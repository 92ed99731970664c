#include "fuzz/targets.h"

#include <stdlib.h>  // mkdtemp

#include <bit>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "batch/batch.h"
#include "bvh/bvh.h"
#include "constraints/constraints.h"
#include "core/error.h"
#include "edit/edit.h"
#include "figure/roles.h"
#include "ground/ground.h"
#include "ik/ik.h"
#include "json/json.h"
#include "load/load.h"
#include "report/report.h"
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

// The checks of FuzzJson on `text`; `compare_values`: also compare the values read with
// nlohmann's.
void CheckJson(std::string_view text, bool compare_values) {
  const bool nlohmann_accepts = nlohmann::json::accept(text.begin(), text.end());
  try {
    const json_text::Document doc = json_text::ParseJsonText(text, "fuzz.json");
    if (!nlohmann_accepts) Broken("accepted a text nlohmann rejects");
    // dump(): number kinds too (1 and 1.0 compare equal).
    if (compare_values &&
        json_text::Value(doc).ToNlohmann().dump() != nlohmann::json::parse(text).dump()) {
      Broken("read a value other than nlohmann's");
    }
  } catch (const InputError& e) {
    const bool known = text.find('\0') != std::string_view::npos ||
                       e.message().find("duplicate key") != std::string::npos ||
                       e.message().find("nesting too deep") != std::string::npos;
    if (nlohmann_accepts && !known) {
      std::fprintf(stderr, "%s\n", e.what());
      Broken("rejected a text nlohmann accepts");
    }
  }
  // The three readers: any outcome but an InputError is a bug (libFuzzer reports it).
  try {
    constraints::Parse(text, "fuzz.json");
  } catch (const InputError&) {
  }
  try {
    figure::ParseJointLimits(text, "fuzz.json");
  } catch (const InputError&) {
  }
  try {
    figure::ParseRolesFile(text, "fuzz.json");
  } catch (const InputError&) {
  }
}

}  // namespace

std::string ExpandLarge(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return {};
  const std::uint8_t control = data[0];
  const std::string_view rest = Text(data + 1, size - 1);
  const std::size_t first = rest.find('\0');
  const std::string_view a = rest.substr(0, first);
  std::string_view b, c;
  if (first != std::string_view::npos) {
    const std::size_t second = rest.find('\0', first + 1);
    b = rest.substr(first + 1,
                    second == std::string_view::npos ? std::string_view::npos : second - first - 1);
    if (second != std::string_view::npos) c = rest.substr(second + 1);
  }
  const std::size_t target =
      std::min<std::size_t>(std::size_t{32768} << ((control >> 2) & 7), std::size_t{4} << 20);
  std::string out;
  out.reserve(target + rest.size() + 64);
  switch (control & 3) {
    case 0:
      out += a;
      if (!b.empty()) {
        for (std::size_t i = 0; i < target / b.size(); ++i) out += b;
      }
      out += c;
      break;
    case 1: {
      const std::size_t n = target / std::max<std::size_t>(1, a.size() + c.size());
      for (std::size_t i = 0; i < n; ++i) out += a;
      out += b;
      for (std::size_t i = 0; i < n; ++i) out += c;
      break;
    }
    case 2: {
      out += a;
      const std::size_t n = target / (b.size() + 1);
      for (std::size_t i = 0; i < n && out.size() < target; ++i) {
        if (i > 0) out += ',';
        const std::string index = std::to_string(i);
        for (char ch : b) {
          if (ch == '#') {
            out += index;
          } else {
            out += ch;
          }
        }
      }
      out += c;
      break;
    }
    default: {
      out += a;
      const std::size_t n = target / std::max<std::size_t>(1, b.size() + c.size());
      if (!b.empty() || !c.empty()) {
        for (std::size_t i = 0; i < n; ++i) {
          out += b;
          out += c;
        }
      }
      break;
    }
  }
  return out;
}

int FuzzJson(const std::uint8_t* data, std::size_t size) {
  CheckJson(Text(data, size), /*compare_values=*/true);
  return 0;
}

int FuzzJsonLarge(const std::uint8_t* data, std::size_t size) {
  CheckJson(ExpandLarge(data, size), /*compare_values=*/false);
  return 0;
}

int FuzzBvh(const std::uint8_t* data, std::size_t size) {
  // The lazy reader (bvh::Decode::kLazy) must reach the eager reader's verdict, message included,
  // and decode the eager reader's doubles.
  std::string lazy_error;
  bvh::Clip lazy;
  try {
    lazy = bvh::Parse(std::string(Text(data, size)), "fuzz.bvh", bvh::Decode::kLazy);
  } catch (const InputError& e) {
    lazy_error = e.what();
  }
  bvh::Clip clip;
  try {
    clip = bvh::Parse(std::string(Text(data, size)), "fuzz.bvh");
  } catch (const InputError& e) {
    if (lazy_error != e.what()) Broken("the lazy reader's verdict differs from the eager one's");
    return 0;
  }
  if (!lazy_error.empty()) Broken("the lazy reader rejects what the eager one accepts");
  std::vector<double> row(static_cast<std::size_t>(clip.num_channels));
  for (int f = 0; f < clip.num_frames; ++f) {
    bvh::DecodeFrame(lazy, f, row);
    const std::span<const double> want = clip.Frame(f);
    if (!SameBits(row, std::vector<double>(want.begin(), want.end()))) {
      Broken("DecodeFrame of a lazy clip differs from the eager clip's frame");
    }
  }
  // The file's bytes, but a wrong "Frames:" count is written as the count of the frame lines.
  std::string want = clip.text;
  if (clip.declared_frames != clip.num_frames) {
    want.replace(clip.frames_count.begin, clip.frames_count.end - clip.frames_count.begin,
                 std::to_string(clip.num_frames));
  }
  if (bvh::Write(clip, clip.values) != want) Broken("Write(clip, clip.values) != the file");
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
    bvh::Clip clip = load::ReadClip(std::string(MWARP_SOURCE_DIR) + "/data/walk.bvh");
    skeleton::Skeleton skeleton{clip, skeleton::DetectPositionPolicy(clip)};
  };
  static const Walk* walk = new Walk();  // read once; never freed (no leak report: reachable)
  try {
    constraints::ConstraintSet set = constraints::Parse(Text(data, size), "fuzz.json");
    figure::Spec spec;
    spec.roles.push_back({set.role_overrides, set.source, "skeleton.roles"});
    const figure::Figure fig(walk->clip, spec);
    constraints::ResolveOnClip(edit::ScaleOf(fig), &set);
    constraints::CheckAgainstClip(set, walk->clip.num_frames, fig.roles(), fig.skeleton());
    const edit::EditResult result = edit::Edit(fig, set, edit::EditOptions{});
    CheckRoundTrip(walk->clip, result.values);
    const std::string json = report::ToJson(result.report);
    const std::string csv = report::ToCsv(result.report);
    if (HasNonFiniteWord(csv)) Broken("the CSV report holds a NaN or Inf");
    if (json.empty()) Broken("empty JSON report");
  } catch (const InputError&) {
  }
  return 0;
}

namespace {

void CheckMap(const ground::HeightMap& m) {
  if (m.width < 1 || m.height < 1) Broken("a decoded map without samples");
  const auto n = static_cast<std::int64_t>(m.width) * m.height;
  if (n > ground::kMaxSamples) Broken("a decoded map beyond kMaxSamples");
  if (static_cast<std::int64_t>(m.values.size()) != n) Broken("width x height != samples");
  for (const double v : m.values) {
    if (!(v >= 0 && v <= m.max_value)) Broken("a sample outside [0, max_value]");
  }
}

}  // namespace

int FuzzHeightMap(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(Text(data, size));
  using Decoder = ground::HeightMap (*)(std::string_view, const std::string&);
  for (const Decoder decode : {&ground::DecodeImage, &ground::DecodePgm, &ground::DecodePng}) {
    try {
      CheckMap(decode(bytes, "fuzz.img"));
    } catch (const InputError&) {
    }
  }
  return 0;
}

int FuzzManifest(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  // A private folder, made once: the manifest's base and --contain, so the paths of the jobs
  // resolve in a folder that holds nothing (the identities stat() only names under it).
  static const std::string* folder = [] {
    std::string tmpl =
        (std::filesystem::temp_directory_path() / "mwarp-fuzz-manifest-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) Broken("cannot create the fuzzer's folder");
    return new std::string(tmpl);
  }();
  const bool csv = (data[0] & 1) != 0;
  const std::string_view text = Text(data + 1, size - 1);
  const std::string source = *folder + (csv ? "/fuzz.csv" : "/fuzz.jsonl");
  try {
    const std::vector<batch::Job> jobs = batch::ParseManifest(text, source, *folder, {}, "");
    std::set<std::string> keys;
    for (const batch::Job& j : jobs) {
      if (!keys.insert(j.key).second) Broken("two jobs with one key");
      for (const std::string* p : {&j.edit.clip, &j.edit.constraints, &j.edit.output,
                                   &j.edit.report, &j.edit.roles, &j.edit.limits}) {
        for (const char c : *p) {
          if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) {
            Broken("a control character in a job's path");
          }
        }
      }
      if (j.edit.output.empty()) Broken("a job without an output");
      if (j.contain.empty()) Broken("a manifest job without --contain");
    }
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace mwarp::fuzz
