// BVH reading and writing, byte-exact.
//
// Format: HIERARCHY, ROOT/JOINT/End Site blocks with OFFSET and CHANNELS (any subset and order of
// Xposition Yposition Zposition Xrotation Yrotation Zrotation on any joint), then MOTION,
// "Frames: N", "Frame Time: T" and one line of numbers per frame. Tabs, CRLF, blank lines,
// trailing spaces, exponents and leading +/- are accepted; a UTF-8 byte order mark is skipped.
// A joint's name is the rest of its ROOT/JOINT line, trimmed (it may contain spaces, as 3ds Max
// Biped names do). Several ROOTs are accepted, each with parent kNoParent. Keywords are
// case-sensitive. Blank lines in the motion section are kept by Write() but are not frames.
// Error positions: 1-based line; 1-based byte column (a tab is one column; on line 1 the column
// counts from after a byte order mark).
//
// Exactness: a Clip keeps the file's bytes. Write() copies everything but the frame lines verbatim
// (the HIERARCHY section, the MOTION header, blank lines, the missing or present final newline),
// and a frame line whose values all compare bitwise-equal to the parsed ones is copied as its
// original bytes. In a changed line each unchanged number keeps its original text and each changed
// number is written as the shortest decimal that parses back to the same double (std::to_chars),
// with the original separators and line ending kept. Parse(Write(clip)) gives the same doubles
// exactly.
//
// Frame count: `Frames:` is a claim, not a size to allocate. Frame lines are counted as they are
// read. More lines than declared: all are kept as frames and a warning is recorded (real files,
// e.g. assimp's Boxing_Toes, have one extra). Fewer lines than declared: error "truncated" at the
// end of the file: a clip with missing frames cannot be edited safely. Write() and WriteRows()
// write the count of the frame lines they write in place of a wrong declared one (the number's
// own bytes replaced by the decimal count, everything around it kept), so every output is
// consistent; a file whose count is right keeps its bytes.
//
// Decoding: Decode::kAll (the default) keeps every frame's values in Clip::values. Decode::kLazy
// checks every frame line exactly as kAll does (the same errors, at the same places) but keeps no
// values: Clip::values stays empty, Clip::decoded is false, and DecodeFrame / ChannelValues give a
// frame's or a channel's values from the text when they are needed. `mwarp edit` reads lazily and
// decodes only the frames its edit reads, so an edit's cost and memory follow what it changes.
//
// Units: OFFSET and position values in file units, rotation values in degrees; Clip stores them
// exactly as parsed (no conversion). Joints are in file (depth-first) order: parent < child.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/types.h"

namespace mwarp::bvh {

enum class Channel : std::uint8_t { kXpos, kYpos, kZpos, kXrot, kYrot, kZrot };

inline bool IsRotation(Channel c) { return c >= Channel::kXrot; }
// 0 = X, 1 = Y, 2 = Z, for position and rotation channels alike.
inline int AxisOf(Channel c) { return static_cast<int>(c) % 3; }
// "Xposition" ... "Zrotation".
std::string_view ChannelName(Channel c);

struct Joint {
  std::string name;
  int parent = kNoParent;               // index into Clip::joints; kNoParent for a ROOT
  Vec3 offset = Vec3::Zero();           // OFFSET, parent frame, file units
  std::vector<Channel> channels;        // as listed on the CHANNELS line, in order
  int first_channel = 0;                // index of channels[0] in a frame's values
  bool has_end_site = false;            // an "End Site" child block
  Vec3 end_site_offset = Vec3::Zero();  // its OFFSET, in this joint's frame, file units
  int line = 0;                         // 1-based line of the ROOT/JOINT keyword
};

// Byte range of one frame line in Clip::text, without its line ending.
struct LineSpan {
  std::uint64_t begin = 0;
  std::uint64_t end = 0;
};

struct Clip {
  std::string source;  // path as given by the user, "-" for standard input; used in messages
  std::string text;    // the file's bytes, unchanged

  std::vector<Joint> joints;  // file order; joints[0] is the (first) ROOT
  int num_channels = 0;       // sum of the joints' channel counts
  int declared_frames = 0;    // the number after "Frames:"
  LineSpan frames_count;      // that number's bytes in `text` (Write() corrects it there)
  double frame_time = 0.0;    // seconds, > 0
  int num_frames = 0;         // frame lines actually present (>= declared_frames)

  // values[f * num_channels + c]: channel c of frame f, as parsed (degrees / file units). Empty
  // when read with Decode::kLazy (decoded == false).
  std::vector<double> values;
  bool decoded = true;
  std::vector<LineSpan> frame_lines;  // one per frame
  std::string eol = "\n";             // the file's line ending: "\n" or "\r\n" (of its first line)

  // Messages about accepted oddities (frame-count mismatch, ...), without file prefix.
  std::vector<std::string> warnings;

  // Frame f's values; only for a decoded clip (else DecodeFrame).
  std::span<const double> Frame(int f) const {
    MWARP_ASSERT(decoded, "bvh::Clip::Frame on a clip read with Decode::kLazy");
    return {values.data() + static_cast<std::size_t>(f) * static_cast<std::size_t>(num_channels),
            static_cast<std::size_t>(num_channels)};
  }
  int FindJoint(std::string_view name) const;  // index or -1
};

// Limits that keep a hostile file from costing a crash or unbounded memory.
inline constexpr int kMaxDepth = 1000;  // nesting of ROOT/JOINT/End Site blocks (each a level)
// Longest joint name, bytes (real rigs' names are under 100; every command copies names into its
// messages, reports and role matching, so a 100 MB name cost `info` a minute and gigabytes).
inline constexpr std::size_t kMaxNameBytes = 4096;

enum class Decode : std::uint8_t { kAll, kLazy };

// Parses `text` (the whole file). `source` names the file in error messages. Throws InputError with
// 1-based line and column for every malformed input: truncated file, unknown keyword, a CHANNELS
// count that does not match the names, a motion line with too few or too many numbers, a token
// that is not a number, NaN or Inf, frame time <= 0, duplicate joint names, a joint name longer
// than kMaxNameBytes, nesting deeper than kMaxDepth, fewer frame lines than declared.
Clip Parse(std::string text, std::string source, Decode decode = Decode::kAll);

// A joint's channel names, space-separated ("Zrotation Xrotation Yrotation").
std::string ChannelList(const Joint& j);
// Differences of structure between two clips (joints, parents, channels, frame count and time),
// in words ("joint 3: 'LeftArm' against 'LeftShoulder'"); empty when the two can be compared
// frame by frame.
std::vector<std::string> StructureDifferences(const Clip& a, const Clip& b);

// Frame f's values (num_channels of them), decoded from its line: the same doubles Frame(f)
// holds in a decoded clip. Either mode; f in [0, num_frames).
void DecodeFrame(const Clip& clip, int f, std::span<double> out);
// Channel `channel` of every frame, in frame order. For a lazy clip the line's numbers before it
// are skipped, not converted (the root's position channels, first on every line, cost little).
std::vector<double> ChannelValues(const Clip& clip, int channel);

// The file's bytes with the frames replaced by `values` (same layout as Clip::values, so the clip
// must be decoded). Values must be finite (MWARP_ASSERT: the solvers never hand NaN or Inf to the
// writer).
std::string Write(const Clip& clip, std::span<const double> values);

// How a changed number is written. Shortest: the shortest decimal that reads back as the value
// (std::to_chars; up to 17 significant digits). Decimals d >= 0: fixed notation with d digits after
// the point ("%.{d}f"), for values already rounded to d decimals (RoundToDecimals), so the text
// reads back as the very value. Unchanged numbers keep their own text either way.
inline constexpr int kShortest = -1;

// The style of frame f's line: the most digits after a decimal point of any number on it written
// without an exponent ("12.345678 0.5 1e-07" -> 6), or kShortest when none has a decimal point
// (a line of integers says nothing of its precision). What `mwarp edit` writes changed numbers
// of that line with by default (edit.h, NumberFormat::kInput).
// At most 17.
int LineDecimals(const Clip& clip, int f);

// `v` rounded to d in [0, 17] decimals: the double the fixed text of `v` with d decimals reads
// back as. Idempotent, and writing the result with d decimals gives that text again. Values of
// magnitude 1e15 and more (no digits after the point to round) are returned, and written, as
// they are (shortest).
double RoundToDecimals(double v, int d);

// Some frames' new values: frames[i] (ascending, distinct) gets
// rows[i * num_channels, (i + 1) * num_channels). Frames not listed keep their values.
struct FrameRows {
  std::vector<int> frames;
  std::vector<double> rows;
  // Optional: the same frames' original values (the writer compares each number with its own
  // value to keep unchanged text); empty = decoded from the clip.
  std::vector<double> original;
  // Optional: how frames[i]'s changed numbers are written (decimals, or kShortest); empty = all
  // shortest.
  std::vector<int> decimals;
};

// An edited file as pieces in order: the clip's own bytes wherever they are unchanged, the
// rewritten frame lines (with the separators between consecutive ones) from a buffer of its own.
// Refers to the clip it was written from, which must outlive it and stay where it is.
class Output {
 public:
  std::size_t size() const { return size_; }
  // The pieces as views (valid while this object and the clip live).
  std::vector<std::string_view> Views() const;
  std::string str() const;  // the bytes in one string

 private:
  friend Output WriteRows(const Clip& clip, const FrameRows& changes);
  struct Piece {
    bool own;  // in lines_ (else in the clip's text)
    std::uint64_t begin, end;
  };
  const std::string* text_ = nullptr;
  std::string lines_;
  std::vector<Piece> pieces_;
  std::size_t size_ = 0;
};

// The same bytes as Write() with `changes` applied (a listed frame whose values are bitwise its
// own is copied as it is), for a decoded or a lazy clip, without copying the unchanged bytes.
Output WriteRows(const Clip& clip, const FrameRows& changes);

}  // namespace mwarp::bvh
