// BVH: channel names, joint lookup and file reading. Parsing is in parse.cc, writing in write.cc.
#include "bvh/bvh.h"

#include <string>

#include "io/io.h"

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

Clip ReadFile(const std::string& path, Decode decode) {
  return Parse(io::ReadWholeFile(path), path, decode);
}

}  // namespace mwarp::bvh
