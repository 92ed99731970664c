// libFuzzer harness for mwarp::fuzz::FuzzManifest (tests/fuzz/targets.h). Run with scripts/fuzz.sh.
#include <cstddef>
#include <cstdint>

#include "fuzz/targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return mwarp::fuzz::FuzzManifest(data, size);
}
