// mwarp_io_recover PATH...: what the next commit on these outputs does first (io::Recover):
// finishes commits a kill interrupted and removes stale temporaries, holding the outputs' locks.
// For tests/io/pair_test.sh, which checks an output pair between rounds of concurrent runs.
// Exit 0, or 5 with the error on standard error.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "io/io.h"

int main(int argc, char** argv) {
  try {
    mwarp::io::Recover(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 5;
  }
  return 0;
}
