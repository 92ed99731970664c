// The output's text (plan.h NumberStyle, WriteText): the target file's header and number style.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "core/error.h"
#include "retarget/plan.h"

namespace mwarp::retarget::detail {

namespace {

bool Space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// The tokens of [begin, end) separated by white space, as (first, last) offsets.
std::vector<std::pair<std::size_t, std::size_t>> Tokens(std::string_view line) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && Space(line[i])) ++i;
    if (i == line.size()) break;
    const std::size_t first = i;
    while (i < line.size() && !Space(line[i])) ++i;
    out.emplace_back(first, i);
  }
  return out;
}

std::string_view Line(const bvh::Clip& clip, int f) {
  const bvh::LineSpan span = clip.frame_lines[U(f)];
  return std::string_view(clip.text).substr(span.begin, span.end - span.begin);
}

// Where the header ends: the first frame line, else the end of the text.
std::size_t HeaderEnd(const bvh::Clip& clip) {
  return clip.frame_lines.empty() ? clip.text.size() : clip.frame_lines.front().begin;
}

// The number token after `label` and its ':' within [from, to) of `text`: (first, last), or
// (npos, npos).
std::pair<std::size_t, std::size_t> NumberAfter(const std::string& text, std::string_view label,
                                                std::size_t from, std::size_t to) {
  const std::size_t at = text.find(label, from);
  if (at == std::string::npos || at >= to) return {std::string::npos, std::string::npos};
  std::size_t i = text.find(':', at + label.size());
  if (i == std::string::npos || i >= to) return {std::string::npos, std::string::npos};
  ++i;
  while (i < to && Space(text[i])) ++i;
  std::size_t j = i;
  while (j < to && !Space(text[j]) && text[j] != '\n') ++j;
  return {i, j};
}

// The MOTION keyword of the header (the last one before the frames: joint names come before it).
std::size_t MotionAt(const bvh::Clip& clip) {
  const std::size_t at = clip.text.rfind("MOTION", HeaderEnd(clip));
  MWARP_ASSERT(at != std::string::npos, "a parsed clip has a MOTION keyword");
  return at;
}

// The line ending written after frame `f` of `frames`: that of the same frame of `same_lines`
// where it has one (the text between its line and the next, or the rest of the file after its last
// line), as edit keeps each line's own ending (a file may mix LF and CRLF); else the style's.
std::string_view Ending(int f, int frames, const NumberStyle& style, const bvh::Clip* same_lines) {
  if (same_lines && f < same_lines->num_frames) {
    const std::string_view text(same_lines->text);
    const std::size_t from = same_lines->frame_lines[U(f)].end;
    if (f + 1 < frames && f + 1 < same_lines->num_frames) {
      return text.substr(from, same_lines->frame_lines[U(f + 1)].begin - from);
    }
    if (f + 1 == frames && f + 1 == same_lines->num_frames) return text.substr(from);
  }
  return f + 1 < frames || style.final_eol ? std::string_view(style.eol) : std::string_view();
}

}  // namespace

NumberStyle StyleOf(const bvh::Clip& clip) {
  NumberStyle style;
  style.eol = clip.eol;
  style.final_eol = !clip.text.empty() && clip.text.back() == '\n';
  if (clip.frame_lines.empty()) return style;
  const std::string_view first = Line(clip, 0);
  const auto tokens = Tokens(first);
  if (!tokens.empty()) {
    style.lead = std::string(first.substr(0, tokens.front().first));
    style.trail = std::string(first.substr(tokens.back().second));
    if (tokens.size() > 1) {
      style.separator =
          std::string(first.substr(tokens[0].second, tokens[1].first - tokens[0].second));
    }
  }
  bool exponent = false;
  int most_decimals = -1, least_decimals = 1 << 20, most_significant = 0;
  const int lines = std::min(clip.num_frames, 20);
  for (int f = 0; f < lines; ++f) {
    const std::string_view line = Line(clip, f);
    for (const auto& [a, b] : Tokens(line)) {
      const std::string_view t = line.substr(a, b - a);
      const std::size_t e = t.find_first_of("eE");
      const std::string_view mantissa = t.substr(0, e);
      if (e != std::string_view::npos) exponent = true;
      int significant = 0;
      bool leading = true;
      for (char c : mantissa) {
        if (c < '0' || c > '9') continue;
        if (leading && c == '0') continue;
        leading = false;
        ++significant;
      }
      most_significant = std::max(most_significant, significant);
      const std::size_t dot = mantissa.find('.');
      if (dot != std::string_view::npos && e == std::string_view::npos) {
        const int d = static_cast<int>(mantissa.size() - dot - 1);
        most_decimals = std::max(most_decimals, d);
        least_decimals = std::min(least_decimals, d);
      }
    }
  }
  if (exponent || (most_decimals >= 0 && least_decimals != most_decimals)) {
    style.notation = NumberStyle::Notation::kGeneral;
    style.digits = std::clamp(most_significant, 1, 17);
  } else if (most_decimals >= 0) {
    style.notation = NumberStyle::Notation::kFixed;
    style.digits = std::min(most_decimals, 17);
  }
  return style;
}

std::string FormatNumber(const NumberStyle& style, double v) {
  MWARP_ASSERT(std::isfinite(v), "retarget writes finite values only");
  char buffer[64];
  std::to_chars_result r{};
  if (style.notation == NumberStyle::Notation::kFixed && std::abs(v) < 1e15) {
    r = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::fixed, style.digits);
  } else if (style.notation == NumberStyle::Notation::kGeneral) {
    r = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::general, style.digits);
  } else {
    r = std::to_chars(buffer, buffer + sizeof buffer, v);
  }
  MWARP_ASSERT(r.ec == std::errc(), "std::to_chars failed");
  return std::string(buffer, r.ptr);
}

double ReadBack(const NumberStyle& style, double v) {
  if (style.notation == NumberStyle::Notation::kShortest) return v;
  const std::string text = FormatNumber(style, v);
  double out = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), out);
  MWARP_ASSERT(r.ec == std::errc(), "std::from_chars of a written number failed");
  return out;
}

std::string FrameTimeText(const bvh::Clip& clip) {
  const auto [a, b] = NumberAfter(clip.text, "Time", MotionAt(clip), HeaderEnd(clip));
  MWARP_ASSERT(a != std::string::npos, "a parsed clip has a Frame Time");
  return clip.text.substr(a, b - a);
}

NumberStyle WithDigits(const NumberStyle& style, int digits) {
  NumberStyle s = style;
  if (digits == kShortestDigits) {
    s.notation = NumberStyle::Notation::kShortest;
  } else if (digits >= 0) {
    s.digits = digits;
  }
  return s;
}

std::string WriteText(const bvh::Clip& layout, int frames, std::string_view frame_time,
                      std::span<const double> values, const NumberStyle& style,
                      const bvh::Clip* same_lines, std::span<const int> digits) {
  const std::size_t header_end = HeaderEnd(layout);
  const std::size_t motion = MotionAt(layout);
  const auto count = NumberAfter(layout.text, "Frames", motion, header_end);
  const auto time = NumberAfter(layout.text, "Time", count.second, header_end);
  MWARP_ASSERT(count.first != std::string::npos && time.first != std::string::npos,
               "a parsed clip has Frames and Frame Time");
  std::string out;
  const std::size_t nc = U(layout.num_channels);
  out.reserve(header_end + U(frames) * nc * 10);
  out.append(layout.text, 0, count.first);
  out += std::to_string(frames);
  out.append(layout.text, count.second, time.first - count.second);
  out += frame_time;
  out.append(layout.text, time.second, header_end - time.second);
  if (layout.frame_lines.empty() && (out.empty() || out.back() != '\n')) out += style.eol;
  std::vector<double> same(nc);
  for (int f = 0; f < frames; ++f) {
    const std::span<const double> row = values.subspan(U(f) * nc, nc);
    bool copied = false;
    if (same_lines && f < same_lines->num_frames) {
      bvh::DecodeFrame(*same_lines, f, same);
      if (std::memcmp(same.data(), row.data(), nc * sizeof(double)) == 0) {
        const std::string_view line = Line(*same_lines, f);
        out.append(line.data(), line.size());
        copied = true;
      }
    }
    if (!copied) {
      const NumberStyle s = digits.empty() ? style : WithDigits(style, digits[U(f)]);
      out += s.lead;
      for (std::size_t c = 0; c < nc; ++c) {
        if (c > 0) out += s.separator;
        out += FormatNumber(s, row[c]);
      }
      out += s.trail;
    }
    out += Ending(f, frames, style, same_lines);
  }
  return out;
}

}  // namespace mwarp::retarget::detail
