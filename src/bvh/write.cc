// BVH writer: the clip's bytes, with only the changed numbers of changed frame lines rewritten.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "bvh/scan.h"
#include "core/error.h"

namespace mwarp::bvh {
namespace {

using internal::IsSpace;

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Fixed notation is used below kFixedLimit in magnitude (beyond it a double has no digits after
// the point to keep, and "%f" of 1e300 would be 300 digits long); larger values are written
// shortest. Room for any number the writer writes: the shortest round-trip double is at most 24
// characters, fixed notation below 1e15 with at most kMaxDecimals decimals 1 + 15 + 1 + 17.
constexpr int kMaxDecimals = 17;
constexpr double kFixedLimit = 1e15;
constexpr std::size_t kFixedBuffer = 64;

bool Fixed(double v, int decimals) { return decimals != kShortest && std::abs(v) < kFixedLimit; }

// Appends the line [begin, end) of `text` with the numbers whose values changed rewritten as the
// shortest round-trip decimal (std::to_chars), or with `decimals` decimals (FrameRows::decimals);
// separators and unchanged numbers are kept.
// out.append(first, last) with pointers goes through the iterator overload (a replace()); the
// (pointer, length) overload is a plain append and several times faster on short pieces.
void Append(std::string& out, const char* first, const char* last) {
  out.append(first, static_cast<std::size_t>(last - first));
}

void RewriteLine(const char* begin, const char* end, std::span<const double> original,
                 std::span<const double> values, int decimals, std::string& out) {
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
      char buffer[kFixedBuffer];
      const auto r = Fixed(values[i], decimals)
                         ? std::to_chars(buffer, buffer + sizeof buffer, values[i],
                                         std::chars_format::fixed, decimals)
                         : std::to_chars(buffer, buffer + sizeof buffer, values[i]);
      MWARP_ASSERT(r.ec == std::errc(), "std::to_chars failed");
      Append(out, buffer, r.ptr);
    }
    p = token_end;
  }
  Append(out, p, end);  // trailing whitespace, if any
}

// Separators shorter than this between two rewritten lines go into the rewritten buffer, so a run
// of changed lines is one piece.
constexpr std::uint64_t kJoinGap = 64;

}  // namespace

int LineDecimals(const Clip& clip, int f) {
  // One pass, one table lookup per character: digits and signs (the bulk) fall through.
  enum : std::uint8_t { kOther, kSeparator, kPoint, kExponent };
  static constexpr auto kClass = [] {
    std::array<std::uint8_t, 256> c{};
    for (const char s : {' ', '\t', '\r', '\v', '\f'})
      c[static_cast<unsigned char>(s)] = kSeparator;
    c['.'] = kPoint;
    c['e'] = c['E'] = kExponent;
    return c;
  }();
  const LineSpan line = clip.frame_lines[static_cast<std::size_t>(f)];
  const char* const begin = clip.text.data() + line.begin;
  const char* const end = clip.text.data() + line.end;
  int most = kShortest;
  const char* dot = nullptr;  // the current token's point
  bool exponent = false;
  auto token_ends = [&](const char* at) {
    if (dot && !exponent) most = std::max(most, static_cast<int>(at - dot - 1));
    dot = nullptr;
    exponent = false;
  };
  for (const char* p = begin; p < end; ++p) {
    switch (kClass[static_cast<unsigned char>(*p)]) {
      case kOther:
        break;
      case kSeparator:
        token_ends(p);
        break;
      case kPoint:
        dot = p;
        break;
      case kExponent:
        exponent = true;
        break;
    }
  }
  token_ends(end);
  return std::min(most, kMaxDecimals);
}

double RoundToDecimals(double v, int d) {
  MWARP_ASSERT(d >= 0 && d <= kMaxDecimals && std::isfinite(v),
               "RoundToDecimals: 0 to 17 decimals of a finite value");
  if (!Fixed(v, d)) return v;
  // Fast path: n = round(v x 10^d) and n / 10^d, when n is exact (below 2^53) and v x 10^d is not
  // so near a half that its own rounding (at most |t| x 2^-53) could change which integer is
  // nearest; n / 10^d is then the double nearest the decimal, which is what from_chars gives.
  static constexpr double kPow10[] = {1e0, 1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,
                                      1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17};
  const double scale = kPow10[d];
  const double t = v * scale;
  if (std::abs(t) < 0x1p52) {
    const double n = std::round(t);
    if (std::abs(std::abs(t - n) - 0.5) > std::abs(t) * 0x1p-50 + 0x1p-60) return n / scale;
  }
  char buffer[kFixedBuffer];
  const auto w = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::fixed, d);
  MWARP_ASSERT(w.ec == std::errc(), "std::to_chars failed");
  double out = 0;
  const auto r = std::from_chars(buffer, w.ptr, out);
  MWARP_ASSERT(r.ec == std::errc(), "std::from_chars failed");
  return out;
}

std::vector<std::string_view> Output::Views() const {
  std::vector<std::string_view> out;
  out.reserve(pieces_.size());
  for (const Piece& p : pieces_) {
    const std::string& from = p.own ? lines_ : *text_;
    out.emplace_back(from.data() + p.begin, p.end - p.begin);
  }
  return out;
}

std::string Output::str() const {
  std::string out;
  out.reserve(size_);
  for (const std::string_view v : Views()) out.append(v.data(), v.size());
  return out;
}

Output WriteRows(const Clip& clip, const FrameRows& changes) {
  const std::size_t nc = static_cast<std::size_t>(clip.num_channels);
  MWARP_ASSERT(changes.rows.size() == changes.frames.size() * nc &&
                   (changes.original.empty() || changes.original.size() == changes.rows.size()) &&
                   (changes.decimals.empty() || changes.decimals.size() == changes.frames.size()),
               "bvh::WriteRows: rows (and original) must have num_channels entries per frame, "
               "decimals one per frame");
  Output out;
  out.text_ = &clip.text;
  auto from_text = [&](std::uint64_t begin, std::uint64_t end) {
    if (begin == end) return;
    if (!out.pieces_.empty() && !out.pieces_.back().own && out.pieces_.back().end == begin) {
      out.pieces_.back().end = end;
    } else {
      out.pieces_.push_back({false, begin, end});
    }
  };
  auto open_own = [&] {
    if (out.pieces_.empty() || !out.pieces_.back().own) {
      out.pieces_.push_back({true, out.lines_.size(), out.lines_.size()});
    }
  };
  std::vector<double> original(nc);
  std::uint64_t copied = 0;                       // clip.text[0, copied) is in pieces_
  if (clip.declared_frames != clip.num_frames) {  // the count of the lines written (bvh.h)
    from_text(0, clip.frames_count.begin);
    open_own();
    out.lines_ += std::to_string(clip.num_frames);
    out.pieces_.back().end = out.lines_.size();
    copied = clip.frames_count.end;
  }
  int last = -1;
  for (std::size_t i = 0; i < changes.frames.size(); ++i) {
    const int f = changes.frames[i];
    MWARP_ASSERT(f > last && f < clip.num_frames, "bvh::WriteRows: frames must ascend in range");
    last = f;
    const std::span<const double> now(changes.rows.data() + i * nc, nc);
    if (changes.original.empty()) {
      DecodeFrame(clip, f, original);
    } else {
      std::copy_n(changes.original.begin() + static_cast<std::ptrdiff_t>(i * nc), nc,
                  original.begin());
    }
    if (nc == 0 || std::memcmp(now.data(), original.data(), nc * sizeof(double)) == 0) continue;
    const LineSpan line = clip.frame_lines[static_cast<std::size_t>(f)];
    const bool joined = !out.pieces_.empty() && out.pieces_.back().own &&
                        out.pieces_.back().end == out.lines_.size() &&
                        line.begin - copied < kJoinGap;
    if (joined) {
      Append(out.lines_, clip.text.data() + copied, clip.text.data() + line.begin);
    } else {
      from_text(copied, line.begin);
      open_own();
    }
    RewriteLine(clip.text.data() + line.begin, clip.text.data() + line.end, original, now,
                changes.decimals.empty() ? kShortest : changes.decimals[i], out.lines_);
    out.pieces_.back().end = out.lines_.size();
    copied = line.end;
  }
  from_text(copied, clip.text.size());
  for (const Output::Piece& p : out.pieces_) out.size_ += p.end - p.begin;
  return out;
}

std::string Write(const Clip& clip, std::span<const double> values) {
  MWARP_ASSERT(values.size() == clip.values.size(),
               "bvh::Write: values must have num_frames * num_channels entries");
  const std::size_t nc = static_cast<std::size_t>(clip.num_channels);
  const char* text = clip.text.data();
  std::string out;
  out.reserve(clip.text.size() + clip.text.size() / 8);
  std::size_t copied = 0;                         // clip.text[0, copied) is in `out`
  if (clip.declared_frames != clip.num_frames) {  // the count of the lines written (bvh.h)
    Append(out, text, text + clip.frames_count.begin);
    out += std::to_string(clip.num_frames);
    copied = clip.frames_count.end;
  }
  for (std::size_t f = 0; f < clip.frame_lines.size(); ++f) {
    const std::span<const double> now = values.subspan(f * nc, nc);
    const std::span<const double> was = std::span<const double>(clip.values).subspan(f * nc, nc);
    if (nc == 0 || std::memcmp(now.data(), was.data(), nc * sizeof(double)) == 0) continue;
    const LineSpan line = clip.frame_lines[f];
    Append(out, text + copied, text + line.begin);
    RewriteLine(text + line.begin, text + line.end, was, now, kShortest, out);
    copied = line.end;
  }
  Append(out, text + copied, text + clip.text.size());
  return out;
}

}  // namespace mwarp::bvh
