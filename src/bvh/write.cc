// BVH writer: the clip's bytes, with only the changed numbers of changed frame lines rewritten.
#include <charconv>
#include <cmath>
#include <cstring>
#include <string>

#include "bvh/bvh.h"
#include "bvh/scan.h"
#include "core/error.h"

namespace mwarp::bvh {
namespace {

using internal::IsSpace;

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Appends the line [begin, end) of `text` with the numbers whose values changed rewritten as the
// shortest round-trip decimal (std::to_chars); separators and unchanged numbers are kept.
// out.append(first, last) with pointers goes through the iterator overload (a replace()); the
// (pointer, length) overload is a plain append and several times faster on short pieces.
void Append(std::string& out, const char* first, const char* last) {
  out.append(first, static_cast<std::size_t>(last - first));
}

void RewriteLine(const char* begin, const char* end, std::span<const double> original,
                 std::span<const double> values, std::string& out) {
  const char* p = begin;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const char* token = p;
    while (token < end && IsSpace(*token)) ++token;
    Append(out, p, token);
    const char* token_end = token;
    while (token_end < end && !IsSpace(*token_end)) ++token_end;
    MWARP_ASSERT(token != token_end, "frame line has fewer numbers than channels");
    if (SameBits(values[i], original[i])) {
      Append(out, token, token_end);
    } else {
      MWARP_ASSERT(std::isfinite(values[i]), "bvh::Write was given a NaN or Inf channel value");
      char buffer[32];  // shortest round-trip double is at most 24 characters
      const auto r = std::to_chars(buffer, buffer + sizeof buffer, values[i]);
      MWARP_ASSERT(r.ec == std::errc(), "std::to_chars failed");
      Append(out, buffer, r.ptr);
    }
    p = token_end;
  }
  Append(out, p, end);  // trailing whitespace, if any
}

}  // namespace

std::string Write(const Clip& clip, std::span<const double> values) {
  MWARP_ASSERT(values.size() == clip.values.size(),
               "bvh::Write: values must have num_frames * num_channels entries");
  const std::size_t nc = static_cast<std::size_t>(clip.num_channels);
  const char* text = clip.text.data();
  std::string out;
  out.reserve(clip.text.size() + clip.text.size() / 8);
  std::size_t copied = 0;  // clip.text[0, copied) is in `out`
  for (std::size_t f = 0; f < clip.frame_lines.size(); ++f) {
    const std::span<const double> now = values.subspan(f * nc, nc);
    const std::span<const double> was = std::span<const double>(clip.values).subspan(f * nc, nc);
    if (nc == 0 || std::memcmp(now.data(), was.data(), nc * sizeof(double)) == 0) continue;
    const LineSpan line = clip.frame_lines[f];
    Append(out, text + copied, text + line.begin);
    RewriteLine(text + line.begin, text + line.end, was, now, out);
    copied = line.end;
  }
  Append(out, text + copied, text + clip.text.size());
  return out;
}

}  // namespace mwarp::bvh
