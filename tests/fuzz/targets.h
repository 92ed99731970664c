// The fuzz targets, shared by the libFuzzer harnesses (fuzz_*.cc, built with MWARP_FUZZ) and the
// regression replay test in the normal suite (replay/replay_test.cc). Each takes any bytes and
// returns 0; a bug (crash, sanitizer report, broken property) aborts. Bad input is expected: it
// must end as an InputError and nothing else.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace mwarp::fuzz {

// bvh::Parse, eager and lazy (the same verdict and message; DecodeFrame gives the eager frames);
// for a parsed clip: Write(clip, clip.values) is the file's bytes exactly, and
// Parse(Write(clip, changed values)) gives back the changed values bit for bit.
int FuzzBvh(const std::uint8_t* data, std::size_t size);

// constraints::Parse.
int FuzzConstraints(const std::uint8_t* data, std::size_t size);

// The JSON reader against nlohmann (an independent parser): a text nlohmann rejects is rejected,
// a text accepted reads as nlohmann reads it (known differences, both rejections: a NUL byte after
// the value, duplicate keys, nesting beyond json_text::kMaxDepth); then the constraint, limits and
// roles readers on the same text. Any error must be an InputError.
int FuzzJson(const std::uint8_t* data, std::size_t size);

// Large-input mode, for the readers' cost (run with a tight per-input timeout, scripts/fuzz.sh):
// ExpandLarge turns the small input into a text of up to 4 MiB by repetition or nesting, then the
// checks of FuzzJson run on it (values compared by acceptance only). A reader whose time is
// quadratic in the number of values (the old one took 13 s for 1 MB of "{}," objects) times out.
int FuzzJsonLarge(const std::uint8_t* data, std::size_t size);

// The expansion of FuzzJsonLarge. Input: a control byte, then pieces A, B, C separated by the
// first two NUL bytes (missing pieces are empty). Control bits 2-4 give the target size, 32 KiB
// << k (up to 4 MiB); bits 0-1 the shape, with n chosen to reach the target size:
//   0: A B^n C                  (repetition: "[" "{}," "{}]")
//   1: A^n B C^n                (nesting: "[" "1" "]")
//   2: A B0 , B1 , ... , Bn-1 C  each copy of B with every '#' replaced by its index (distinct
//                                keys, frames)
//   3: A (B C)^n                (alternation)
std::string ExpandLarge(const std::uint8_t* data, std::size_t size);

// The whole edit path: the bytes as a constraint file against data/walk.bvh (read once),
// CheckAgainstClip, edit::Edit, then every edited value finite, bvh::Write, the report's JSON and
// CSV, and Parse(Write) == the edited values.
int FuzzEdit(const std::uint8_t* data, std::size_t size);

// Height maps (ground::DecodeImage, DecodePgm, DecodePng): any bytes end as a map or an
// InputError, never a crash, a hang or an allocation the header alone asked for (the harness runs
// with -rss_limit_mb); a map has width x height samples, each in [0, max_value], at most
// ground::kMaxSamples of them.
int FuzzHeightMap(const std::uint8_t* data, std::size_t size);

// Manifests (batch::ParseManifest): the first byte chooses the format (even: JSON Lines, odd:
// CSV), the rest is the text. Any text ends as jobs or an InputError; every job's paths hold no
// control character, its key is unique, and its output lies inside --contain (the fuzzer's
// folder, a private temporary one, so paths resolve against nothing it did not create).
int FuzzManifest(const std::uint8_t* data, std::size_t size);

}  // namespace mwarp::fuzz
