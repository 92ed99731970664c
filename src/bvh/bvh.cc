// BVH: channel names, joint lookup and structure comparison. Parsing is in parse.cc, writing in
// write.cc.
#include "bvh/bvh.h"

#include <fmt/format.h>

#include <algorithm>
#include <string>
#include <vector>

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

std::string ChannelList(const bvh::Joint& j) {
  std::string out;
  for (const bvh::Channel c : j.channels) {
    if (!out.empty()) out += ' ';
    out += bvh::ChannelName(c);
  }
  return out;
}

std::vector<std::string> StructureDifferences(const bvh::Clip& a, const bvh::Clip& b) {
  std::vector<std::string> out;
  if (a.joints.size() != b.joints.size()) {
    out.push_back(fmt::format("joints: {} against {}", a.joints.size(), b.joints.size()));
  }
  for (std::size_t i = 0; i < std::min(a.joints.size(), b.joints.size()); ++i) {
    const bvh::Joint& x = a.joints[i];
    const bvh::Joint& y = b.joints[i];
    if (x.name != y.name)
      out.push_back(fmt::format("joint {}: '{}' against '{}'", i, x.name, y.name));
    if (x.parent != y.parent) out.push_back(fmt::format("joint '{}': another parent", x.name));
    if (x.channels != y.channels) {
      out.push_back(fmt::format("joint '{}': channels {} against {}", x.name, ChannelList(x),
                                ChannelList(y)));
    }
  }
  if (a.num_frames != b.num_frames) {
    out.push_back(fmt::format("frames: {} against {}", a.num_frames, b.num_frames));
  }
  if (a.frame_time != b.frame_time) {
    out.push_back(fmt::format("frame time: {} s against {} s", a.frame_time, b.frame_time));
  }
  return out;
}

}  // namespace mwarp::bvh
