// BVH parser: one pass over one buffer, a hand-written scanner, no iostreams, no per-number
// allocation. The hierarchy is parsed iteratively (an explicit stack bounded by kMaxDepth), so a
// hostile file cannot overflow the call stack. Errors carry 1-based line and byte column (a tab
// counts as one column; on line 1 the column counts from after a UTF-8 byte order mark).
#include <algorithm>
#include <charconv>
#include <climits>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "bvh/bvh.h"
#include "bvh/scan.h"
#include "core/error.h"

namespace mwarp::bvh {
namespace {

using internal::IsDigit;
using internal::IsSpace;
using internal::NumberStatus;

constexpr std::string_view kBom = "\xEF\xBB\xBF";
constexpr std::size_t kMaxQuoted = 40;  // longest token text quoted in a message

std::optional<Channel> ChannelFromName(std::string_view name) {
  for (int i = 0; i < 6; ++i) {
    const auto c = static_cast<Channel>(i);
    if (ChannelName(c) == name) return c;
  }
  return std::nullopt;
}

std::string Quote(std::string_view token) {
  std::string s;
  s.reserve(kMaxQuoted + 5);
  s += '\'';
  s.append(token.substr(0, kMaxQuoted));
  if (token.size() > kMaxQuoted) s += "...";
  s += '\'';
  return s;
}

class Parser {
 public:
  Parser(Clip& clip, Decode decode)
      : clip_(clip),
        store_(decode == Decode::kAll),
        begin_(clip.text.data()),
        end_(clip.text.data() + clip.text.size()),
        p_(begin_),
        counted_at_(begin_) {
    if (std::string_view(begin_, clip.text.size()).starts_with(kBom)) {
      p_ += kBom.size();
      counted_at_ = p_;
      bom_ = kBom.size();
    }
  }

  void Run() {
    DetectEol();
    ParseHierarchy();
    ParseMotionHeader();
    ParseFrames();
  }

 private:
  struct Open {
    int joint;        // index into clip_.joints (for an End Site: its joint)
    bool end_site;    // an End Site block
    bool has_offset;  // OFFSET seen in this block
    bool has_channels;
    const char* at;  // its keyword, for messages
  };

  // ---- positions and errors ----

  // 1-based line of `at`. Counts newlines incrementally from the last query (queries are mostly
  // increasing), from the start otherwise.
  int LineOf(const char* at) {
    if (at < counted_at_) {
      counted_at_ = begin_ + bom_;
      counted_line_ = 1;
    }
    counted_line_ += static_cast<int>(std::count(counted_at_, at, '\n'));
    counted_at_ = at;
    return counted_line_;
  }

  int ColumnOf(const char* at) const {
    const char* line_begin = at;
    while (line_begin > begin_ + bom_ && line_begin[-1] != '\n') --line_begin;
    return static_cast<int>(at - line_begin) + 1;
  }

  [[noreturn]] void Fail(const char* at, const std::string& message) {
    throw InputError(clip_.source, LineOf(at), ColumnOf(at), message);
  }

  std::string Found(std::string_view token) const {
    return token.empty() ? std::string("end of file") : Quote(token);
  }

  // ---- hierarchy tokens (cross newlines) ----

  void SkipBlank() {
    while (p_ < end_ && (IsSpace(*p_) || *p_ == '\n')) ++p_;
  }

  // The next whitespace-delimited token; empty at end of file (its data() is then end_).
  std::string_view Next() {
    SkipBlank();
    const char* start = p_;
    while (p_ < end_ && !IsSpace(*p_) && *p_ != '\n') ++p_;
    return {start, static_cast<std::size_t>(p_ - start)};
  }

  // Like Next() but only within the current line; empty at the end of the line.
  std::string_view NextOnLine() {
    while (p_ < end_ && IsSpace(*p_)) ++p_;
    const char* start = p_;
    while (p_ < end_ && !IsSpace(*p_) && *p_ != '\n') ++p_;
    return {start, static_cast<std::size_t>(p_ - start)};
  }

  // The rest of the current line, without surrounding whitespace.
  std::string_view RestOfLine() {
    while (p_ < end_ && IsSpace(*p_)) ++p_;
    const char* start = p_;
    while (p_ < end_ && *p_ != '\n') ++p_;
    const char* stop = p_;
    while (stop > start && IsSpace(stop[-1])) --stop;
    return {start, static_cast<std::size_t>(stop - start)};
  }

  double NumberToken(std::string_view what) {
    const std::string_view token = Next();
    if (token.empty())
      Fail(token.data(), "truncated file: expected " + std::string(what) + ", found end of file");
    return ConvertToken(token, what);
  }

  double ConvertToken(std::string_view token, std::string_view what) {
    double value = 0.0;
    const auto r = internal::ParseNumber(token.data(), token.data() + token.size(), &value);
    if (r.status == NumberStatus::kOutOfRange) {
      Fail(token.data(), "number " + Quote(token) + " is out of the range of a double");
    }
    if (r.status == NumberStatus::kNotFinite) {
      Fail(token.data(),
           "expected " + std::string(what) + " (a finite number), found " + Quote(token));
    }
    if (r.status != NumberStatus::kOk || r.end != token.data() + token.size()) {
      Fail(token.data(), "expected " + std::string(what) + ", found " + Quote(token));
    }
    return value;
  }

  // A non-negative integer token that fits an int. `noun` names it ("frame count"), `context`
  // says where it stands ("after 'Frames:'").
  int IntegerToken(std::string_view noun, std::string_view context) {
    const std::string_view token = Next();
    const std::string expected = "expected a " + std::string(noun) + " " + std::string(context);
    if (token.empty()) Fail(token.data(), "truncated file: " + expected + ", found end of file");
    std::int64_t value = -1;
    const char* first = token.data();
    const char* last = token.data() + token.size();
    if (*first == '+') ++first;
    const auto [ptr, ec] = std::from_chars(first, last, value);
    const bool digits_only = ptr == last && first != last && *first != '-';
    if (digits_only && (ec == std::errc::result_out_of_range || value > INT_MAX)) {
      Fail(token.data(), std::string(noun) + " " + Quote(token) + " is too large (at most " +
                             std::to_string(INT_MAX) + ")");
    }
    if (ec != std::errc() || !digits_only) {
      Fail(token.data(), expected + " (a non-negative integer), found " + Quote(token));
    }
    return static_cast<int>(value);
  }

  // ---- sections ----

  void DetectEol() {
    const char* nl = std::find(p_, end_, '\n');
    clip_.eol = (nl != end_ && nl > p_ && nl[-1] == '\r') ? "\r\n" : "\n";
  }

  std::string JointLabel(const Open& open) const {
    const std::string& name = clip_.joints[static_cast<std::size_t>(open.joint)].name;
    return open.end_site ? "the End Site of joint '" + name + "'" : "joint '" + name + "'";
  }

  void OpenJoint(std::vector<Open>& stack, std::string_view keyword) {
    const char* at = keyword.data();
    if (stack.size() >= static_cast<std::size_t>(kMaxDepth)) {
      Fail(at, "joints nested deeper than " + std::to_string(kMaxDepth) + " levels");
    }
    const std::string_view name = RestOfLine();
    if (name.empty()) {
      Fail(p_, "expected a joint name after " + std::string(keyword) + ", found end of line");
    }
    if (name.size() > kMaxNameBytes) {
      Fail(name.data(), "expected a joint name of at most " + std::to_string(kMaxNameBytes) +
                            " bytes after " + std::string(keyword) + ", found " +
                            std::to_string(name.size()) + " bytes: " + Quote(name));
    }
    if (name.find_first_of("{}") != std::string_view::npos) {
      Fail(name.data(), "expected a joint name after " + std::string(keyword) +
                            " on its own line, found " + Quote(name));
    }
    const auto [it, inserted] = names_.emplace(name, LineOf(at));
    if (!inserted) {
      Fail(name.data(), "duplicate joint name " + Quote(name) + " (first defined on line " +
                            std::to_string(it->second) + ")");
    }
    Joint joint;
    joint.name = std::string(name);
    joint.parent = stack.empty() ? kNoParent : stack.back().joint;
    joint.first_channel = clip_.num_channels;
    joint.line = LineOf(at);
    clip_.joints.push_back(std::move(joint));
    ExpectOpenBrace(keyword, name);
    stack.push_back({static_cast<int>(clip_.joints.size()) - 1, false, false, false, at});
  }

  void ExpectOpenBrace(std::string_view keyword, std::string_view name) {
    const std::string_view brace = Next();
    if (brace != "{") {
      Fail(brace.data(), std::string(brace.empty() ? "truncated file: " : "") +
                             "expected '{' after " + std::string(keyword) + " " +
                             std::string(name) + ", found " + Found(brace));
    }
  }

  void ParseChannels(Open& open) {
    Joint& joint = clip_.joints[static_cast<std::size_t>(open.joint)];
    const char* count_at = p_;
    const int count = IntegerToken("channel count", "after CHANNELS");
    count_at = std::find_if(count_at, p_, [](char c) { return !IsSpace(c) && c != '\n'; });
    const char* line_end = std::find(p_, end_, '\n');
    const auto mismatch = [&](int found, std::string_view before) {
      Fail(count_at, "CHANNELS declares " + std::to_string(count) + " channels, but " +
                         std::to_string(found) + " channel names follow" +
                         (before.empty() ? std::string() : " (then " + Quote(before) + ")"));
    };
    for (int i = 0; i < count; ++i) {
      const std::string_view name = Next();
      const auto channel = ChannelFromName(name);
      if (!channel) {
        // On the CHANNELS line a wrong word is a bad name; after it, the count was too high.
        if (name.empty() || name.data() > line_end) mismatch(i, name);
        Fail(name.data(), "unknown channel name " + Quote(name) +
                              ": expected Xposition, Yposition, Zposition, Xrotation, Yrotation "
                              "or Zrotation");
      }
      if (std::find(joint.channels.begin(), joint.channels.end(), *channel) !=
          joint.channels.end()) {
        Fail(name.data(), "channel " + Quote(name) + " listed twice in " + JointLabel(open));
      }
      joint.channels.push_back(*channel);
    }
    // More names than the count said?
    const char* save = p_;
    const std::string_view extra = Next();
    if (ChannelFromName(extra)) {
      int found = count + 1;
      while (ChannelFromName(Next())) ++found;
      mismatch(found, {});
    }
    p_ = save;
    clip_.num_channels += count;
  }

  void ParseHierarchy() {
    const std::string_view first = Next();
    if (first != "HIERARCHY") {
      Fail(first.data(), "expected HIERARCHY, found " + Found(first));
    }
    std::vector<Open> stack;
    for (;;) {
      const std::string_view token = Next();
      if (stack.empty()) {
        if (token == "ROOT") {
          OpenJoint(stack, token);
        } else if (token == "MOTION" && !clip_.joints.empty()) {
          return;
        } else if (token.empty()) {
          Fail(token.data(), clip_.joints.empty()
                                 ? "truncated file: expected ROOT, found end of file"
                                 : "truncated file: expected MOTION, found end of file");
        } else {
          Fail(token.data(),
               std::string(clip_.joints.empty() ? "expected ROOT" : "expected ROOT or MOTION") +
                   ", found " + Quote(token));
        }
        continue;
      }
      Open& open = stack.back();
      if (token == "OFFSET") {
        if (open.has_offset) Fail(token.data(), "second OFFSET in " + JointLabel(open));
        Vec3 offset;
        for (int i = 0; i < 3; ++i) offset[i] = NumberToken("an OFFSET coordinate");
        Joint& joint = clip_.joints[static_cast<std::size_t>(open.joint)];
        (open.end_site ? joint.end_site_offset : joint.offset) = offset;
        open.has_offset = true;
      } else if (token == "CHANNELS") {
        if (open.end_site) Fail(token.data(), "an End Site has no CHANNELS");
        if (open.has_channels) Fail(token.data(), "second CHANNELS in " + JointLabel(open));
        open.has_channels = true;
        ParseChannels(open);
      } else if (token == "JOINT") {
        if (open.end_site) Fail(token.data(), "an End Site has no child JOINT");
        OpenJoint(stack, token);
      } else if (token == "End") {
        const std::string_view site = Next();
        if (site != "Site") {
          Fail(site.data(), "expected 'Site' after 'End', found " + Found(site));
        }
        if (open.end_site) Fail(token.data(), "an End Site has no End Site inside");
        Joint& joint = clip_.joints[static_cast<std::size_t>(open.joint)];
        if (joint.has_end_site) Fail(token.data(), "second End Site in " + JointLabel(open));
        if (stack.size() >= static_cast<std::size_t>(kMaxDepth)) {
          Fail(token.data(), "joints nested deeper than " + std::to_string(kMaxDepth) + " levels");
        }
        joint.has_end_site = true;
        ExpectOpenBrace("End Site of", joint.name);
        stack.push_back({open.joint, true, false, false, token.data()});
      } else if (token == "}") {
        if (!open.has_offset)
          Fail(token.data(), "expected OFFSET in " + JointLabel(open) + " before '}'");
        stack.pop_back();
      } else if (token.empty() || token == "MOTION") {
        Fail(token.data(), std::string(token.empty() ? "truncated file: " : "") +
                               "expected '}' to close " + JointLabel(open) + " (opened on line " +
                               std::to_string(LineOf(open.at)) + "), found " + Found(token));
      } else {
        Fail(token.data(), "unknown keyword " + Quote(token) + " in " + JointLabel(open) +
                               ": expected OFFSET, CHANNELS, JOINT, End Site or '}'");
      }
    }
  }

  // "Frames:" or "Frames :"; likewise "Time:".
  void ExpectLabel(std::string_view word, std::string_view shown) {
    const std::string_view token = Next();
    if (token.size() == word.size() + 1 && token.starts_with(word) && token.back() == ':') return;
    if (token == word) {
      const std::string_view colon = Next();
      if (colon == ":") return;
      Fail(colon.data(), "expected ':' after " + std::string(word) + ", found " + Found(colon));
    }
    Fail(token.data(), std::string(token.empty() ? "truncated file: " : "") + "expected " +
                           std::string(shown) + ", found " + Found(token));
  }

  void ParseMotionHeader() {
    ExpectLabel("Frames", "'Frames:'");
    const char* count_at = p_;
    clip_.declared_frames = IntegerToken("frame count", "after 'Frames:'");
    count_at = std::find_if(count_at, p_, [](char c) { return !IsSpace(c) && c != '\n'; });
    clip_.frames_count = {static_cast<std::uint64_t>(count_at - begin_),
                          static_cast<std::uint64_t>(p_ - begin_)};
    const std::string_view frame = Next();
    if (frame != "Frame") {
      Fail(frame.data(), std::string(frame.empty() ? "truncated file: " : "") +
                             "expected 'Frame Time:', found " + Found(frame));
    }
    ExpectLabel("Time", "'Frame Time:'");
    const std::string_view token = Next();
    if (token.empty()) {
      Fail(token.data(),
           "truncated file: expected a frame time after 'Frame Time:', found end of "
           "file");
    }
    const double t = ConvertToken(token, "a frame time in seconds");
    if (!(t > 0.0)) {
      Fail(token.data(), "frame time must be > 0 seconds, found " + Quote(token));
    }
    clip_.frame_time = t;
    const std::string_view rest = NextOnLine();
    if (!rest.empty()) {
      Fail(rest.data(), "expected end of line after the frame time, found " + Quote(rest));
    }
    if (p_ < end_) ++p_;  // the '\n'
  }

  void ParseFrames() {
    const std::size_t nc = static_cast<std::size_t>(clip_.num_channels);
    // Reserve for the declared frames, but never more than the bytes can hold (a line holds at
    // least one byte, and each value at least two: a digit and a separator); more lines than
    // declared grow the vectors as they come.
    const std::size_t bytes = static_cast<std::size_t>(end_ - p_);
    const std::size_t declared = static_cast<std::size_t>(std::max(clip_.declared_frames, 0));
    const std::size_t lines = std::min(declared, nc == 0 ? bytes + 1 : bytes / (2 * nc) + 1);
    if (store_) clip_.values.reserve(lines * nc);
    clip_.frame_lines.reserve(lines);

    const char* p = p_;
    while (p < end_) {
      const char* line_begin = p;
      if (!store_ && nc > 0) {  // the lazy reader's fast path for the common line
        const char* eol =
            static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end_ - p)));
        if (eol == nullptr) eol = end_;
        if (internal::IsPlainFrameLine(p, eol, nc)) {
          const char* content_end = eol;
          if (content_end > line_begin && content_end[-1] == '\r') --content_end;
          clip_.frame_lines.push_back({static_cast<std::uint64_t>(line_begin - begin_),
                                       static_cast<std::uint64_t>(content_end - begin_)});
          p = eol < end_ ? eol + 1 : eol;
          continue;
        }
      }
      std::size_t found = 0;
      for (;;) {
        while (p < end_ && IsSpace(*p)) ++p;
        if (p == end_ || *p == '\n') break;
        if (found == nc) TooManyValues(p, found);
        double value = 0.0;
        const auto r =
            store_ ? internal::ParseNumber(p, end_, &value) : internal::CheckNumber(p, end_);
        if (r.status != NumberStatus::kOk || (r.end < end_ && !IsSpace(*r.end) && *r.end != '\n')) {
          BadValue(p, r.status);
        }
        if (store_) clip_.values.push_back(value);
        ++found;
        p = r.end;
      }
      const char* line_end = p;  // at '\n' or end of file
      if (found != 0) {
        const char* content_end = line_end;
        if (content_end > line_begin && content_end[-1] == '\r') --content_end;
        if (found < nc) {
          Fail(content_end, "expected " + std::to_string(nc) + " channel values, found " +
                                std::to_string(found));
        }
        clip_.frame_lines.push_back({static_cast<std::uint64_t>(line_begin - begin_),
                                     static_cast<std::uint64_t>(content_end - begin_)});
      }
      if (p < end_) ++p;  // the '\n'
    }
    clip_.num_frames = static_cast<int>(clip_.frame_lines.size());
    if (clip_.num_frames < clip_.declared_frames) {
      Fail(end_, "truncated file: 'Frames:' declares " + std::to_string(clip_.declared_frames) +
                     " frames, found " + std::to_string(clip_.num_frames) + " frame lines");
    }
    if (clip_.num_frames > clip_.declared_frames) {
      clip_.warnings.push_back(
          "'Frames:' declares " + std::to_string(clip_.declared_frames) + " frames, but " +
          std::to_string(clip_.num_frames) + " frame lines follow; all " +
          std::to_string(clip_.num_frames) +
          " are kept (an output says 'Frames: " + std::to_string(clip_.num_frames) + "')");
    }
  }

  [[noreturn]] void TooManyValues(const char* extra, std::size_t found) {
    const char* p = extra;
    for (;;) {
      while (p < end_ && IsSpace(*p)) ++p;
      if (p == end_ || *p == '\n') break;
      ++found;
      while (p < end_ && !IsSpace(*p) && *p != '\n') ++p;
    }
    Fail(extra, "expected " + std::to_string(clip_.num_channels) + " channel values, found " +
                    std::to_string(found));
  }

  [[noreturn]] void BadValue(const char* at, NumberStatus status) {
    const char* stop = at;
    while (stop < end_ && !IsSpace(*stop) && *stop != '\n') ++stop;
    const std::string_view token(at, static_cast<std::size_t>(stop - at));
    if (status == NumberStatus::kOutOfRange) {
      Fail(at, "number " + Quote(token) + " is out of the range of a double");
    }
    if (status == NumberStatus::kNotFinite) {
      Fail(at, "expected a channel value (a finite number), found " + Quote(token));
    }
    Fail(at, "expected a channel value (a number), found " + Quote(token));
  }

  Clip& clip_;
  const bool store_;  // Decode::kAll: keep every value in clip_.values
  const char* begin_;
  const char* end_;
  const char* p_;
  std::size_t bom_ = 0;
  const char* counted_at_;
  int counted_line_ = 1;
  std::unordered_map<std::string_view, int> names_;  // joint name -> line; views into clip_.text
};

}  // namespace

Clip Parse(std::string text, std::string source, Decode decode) {
  Clip clip;
  clip.source = std::move(source);
  clip.text = std::move(text);
  clip.decoded = decode == Decode::kAll;
  Parser(clip, decode).Run();
  return clip;
}

void DecodeFrame(const Clip& clip, int f, std::span<double> out) {
  MWARP_ASSERT(
      f >= 0 && f < clip.num_frames && out.size() == static_cast<std::size_t>(clip.num_channels),
      "bvh::DecodeFrame: frame or size out of range");
  if (clip.decoded) {
    const std::span<const double> values = clip.Frame(f);
    std::copy(values.begin(), values.end(), out.begin());
    return;
  }
  const LineSpan line = clip.frame_lines[static_cast<std::size_t>(f)];
  const char* p = clip.text.data() + line.begin;
  const char* end = clip.text.data() + line.end;
  for (double& v : out) {
    while (IsSpace(*p)) ++p;
    const auto r = internal::ParseNumber(p, end, &v);
    MWARP_ASSERT(r.status == NumberStatus::kOk,
                 "bvh::DecodeFrame: a checked line no longer parses");
    p = r.end;
  }
}

std::vector<double> ChannelValues(const Clip& clip, int channel) {
  MWARP_ASSERT(channel >= 0 && channel < clip.num_channels,
               "bvh::ChannelValues: channel out of range");
  const auto c = static_cast<std::size_t>(channel);
  const auto nc = static_cast<std::size_t>(clip.num_channels);
  std::vector<double> out(static_cast<std::size_t>(clip.num_frames));
  for (std::size_t f = 0; f < out.size(); ++f) {
    if (clip.decoded) {
      out[f] = clip.values[f * nc + c];
      continue;
    }
    const LineSpan line = clip.frame_lines[f];
    const char* p = clip.text.data() + line.begin;
    const char* end = clip.text.data() + line.end;
    for (std::size_t i = 0;; ++i) {  // the numbers before `channel` are skipped, not converted
      while (IsSpace(*p)) ++p;
      if (i == c) break;
      while (p < end && !IsSpace(*p)) ++p;
    }
    const auto r = internal::ParseNumber(p, end, &out[f]);
    MWARP_ASSERT(r.status == NumberStatus::kOk,
                 "bvh::ChannelValues: a checked line no longer parses");
  }
  return out;
}

}  // namespace mwarp::bvh
