// ArmResult -> JSON for `mwarp solve`.
#include <cmath>

#include "bvh/bvh.h"
#include "ik/ik.h"

namespace mwarp::ik {

namespace {

// JSON has no NaN/Inf; the solver never produces them, but a record must stay valid JSON.
double Finite(double v) { return std::isfinite(v) ? v : 0.0; }

nlohmann::json Vec(const Vec3& v) { return {Finite(v.x()), Finite(v.y()), Finite(v.z())}; }

}  // namespace

nlohmann::json ToJson(const ArmResult& result, const ArmSolver& solver,
                      const skeleton::Skeleton& skeleton) {
  nlohmann::json j;
  j["status"] = std::string(StatusName(result.status));
  j["effector"] = solver.side() == Side::kRight ? "right_hand" : "left_hand";
  j["position"] = Vec(result.p_world_wrist);
  j["position_error"] = Finite(result.position_error);
  j["orientation_error_deg"] = Finite(result.orientation_error_deg);
  nlohmann::json clamped = nlohmann::json::array();
  for (roles::Role r : result.clamped) clamped.push_back(std::string(roles::RoleKey(r)));
  j["clamped"] = clamped;
  j["phi_deg"] = Finite(result.phi_deg);
  j["beta_deg"] = Finite(result.beta_deg);
  j["elbow_from_goal"] = result.elbow_from_goal;
  j["collar_moved"] = result.collar_moved;
  j["chest_moved"] = result.chest_moved;
  j["arm_length"] = Finite(result.arm_length);
  static constexpr std::string_view kRoleNames[5] = {"chest", "collar", "shoulder", "elbow",
                                                     "wrist"};
  nlohmann::json joints = nlohmann::json::object();
  for (std::size_t k = 0; k < 5; ++k) {
    const int ji = solver.chain()[k];
    const skeleton::Joint& jt = skeleton.joint(ji);
    nlohmann::json channels = nlohmann::json::object();
    for (const auto& rc : jt.rotation_channels) {
      const auto axis = static_cast<std::size_t>(rc[0]);
      static constexpr std::string_view kNames[3] = {"Xrotation", "Yrotation", "Zrotation"};
      const auto index = static_cast<std::size_t>(rc[1]);
      channels[std::string(kNames[axis])] =
          index < result.frame.size() ? Finite(result.frame[index]) : 0.0;
    }
    std::string role =
        k == 0 ? "chest" : std::string(SideName(solver.side())) + "_" + std::string(kRoleNames[k]);
    j["joints"][jt.name] = {{"role", role}, {"channels", channels}};
  }
  if (joints.empty() && !j.contains("joints")) j["joints"] = joints;
  nlohmann::json frame = nlohmann::json::array();
  for (double v : result.frame) frame.push_back(Finite(v));
  j["frame"] = frame;
  return j;
}

}  // namespace mwarp::ik
