#include "ik/chain.h"

namespace mwarp::ik {

std::string_view StatusName(SolveStatus s) {
  switch (s) {
    case SolveStatus::kReached:
      return "reached";
    case SolveStatus::kReachedWithCollar:
      return "reached_with_collar";
    case SolveStatus::kReachedWithChest:
      return "reached_with_chest";
    case SolveStatus::kLimited:
      return "limited";
    case SolveStatus::kUnreachable:
      return "unreachable";
    case SolveStatus::kDegenerate:
      return "degenerate";
  }
  return "degenerate";
}

std::string_view WarningText(SolveWarning w) {
  switch (w) {
    case SolveWarning::kElbowGoalOnAxis:
      return "the elbow position lies on the shoulder-wrist axis and gives no swivel: ignored";
    case SolveWarning::kSoftReach:
      return "soft reach stopped the joint short of the target";
  }
  return "";
}

void ApplyRotations(const skeleton::Skeleton& s, const ChainResult& r,
                    std::span<const double> reference, std::span<double> frame) {
  for (const JointRotation& j : r.rotations) {
    s.SetLocalRotation(j.joint, j.parent_R_joint, reference, frame);
  }
}

}  // namespace mwarp::ik
