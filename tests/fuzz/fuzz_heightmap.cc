// libFuzzer harness for mwarp::fuzz::FuzzHeightMap (tests/fuzz/targets.h). Run with
// scripts/fuzz.sh.
#include <cstddef>
#include <cstdint>

#include "fuzz/targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return mwarp::fuzz::FuzzHeightMap(data, size);
}
