// mwarp's version: the project's CMake version (CMakeLists.txt `project(mwarp VERSION ...)`),
// printed by `mwarp --version`.
#pragma once

#include <string_view>

namespace mwarp {

inline constexpr std::string_view kVersion = MWARP_VERSION;

}  // namespace mwarp
