// The fuzz targets, shared by the libFuzzer harnesses (fuzz_*.cc, built with MWARP_FUZZ) and the
// regression replay test in the normal suite (replay/replay_test.cc). Each takes any bytes and
// returns 0; a bug (crash, sanitizer report, broken property) aborts. Bad input is expected: it
// must end as an InputError and nothing else.
#pragma once

#include <cstddef>
#include <cstdint>

namespace mwarp::fuzz {

// bvh::Parse; for a parsed clip: Write(clip, clip.values) is the file's bytes exactly, and
// Parse(Write(clip, changed values)) gives back the changed values bit for bit.
int FuzzBvh(const std::uint8_t* data, std::size_t size);

// constraints::Parse.
int FuzzConstraints(const std::uint8_t* data, std::size_t size);

// The whole edit path: the bytes as a constraint file against data/walk.bvh (read once),
// CheckAgainstClip, edit::Edit, then every edited value finite, bvh::Write, the report's JSON and
// CSV, and Parse(Write) == the edited values.
int FuzzEdit(const std::uint8_t* data, std::size_t size);

}  // namespace mwarp::fuzz
