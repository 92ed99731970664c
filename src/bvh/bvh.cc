// BVH: channel names, joint lookup and file reading. Parsing is in parse.cc, writing in write.cc.
#include "bvh/bvh.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <utility>

#include "core/error.h"

namespace mwarp::bvh {

std::string_view ChannelName(Channel c) {
  switch (c) {
    case Channel::kXpos:
      return "Xposition";
    case Channel::kYpos:
      return "Yposition";
    case Channel::kZpos:
      return "Zposition";
    case Channel::kXrot:
      return "Xrotation";
    case Channel::kYrot:
      return "Yrotation";
    case Channel::kZrot:
      return "Zrotation";
  }
  return "?";
}

int Clip::FindJoint(std::string_view name) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

std::string Describe(const std::string& path) {
  return path == "-" ? std::string("standard input") : "'" + path + "'";
}

}  // namespace

Clip ReadFile(const std::string& path) {
  std::string text;
  std::FILE* f = stdin;
  std::unique_ptr<std::FILE, FileCloser> owned;
  if (path != "-") {
    f = std::fopen(path.c_str(), "rb");
    if (f == nullptr) {
      throw IoError("cannot open " + Describe(path) + " for reading: " + std::strerror(errno));
    }
    owned.reset(f);
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (!ec) text.reserve(static_cast<std::size_t>(size));
  }
  char buffer[1 << 16];
  for (;;) {
    const std::size_t n = std::fread(buffer, 1, sizeof buffer, f);
    text.append(buffer, n);
    if (n < sizeof buffer) break;
  }
  if (std::ferror(f)) {
    const int error = errno;
    throw IoError("cannot read " + Describe(path) + ": " + std::strerror(error));
  }
  return Parse(std::move(text), path);
}

}  // namespace mwarp::bvh
