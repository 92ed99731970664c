// Numerical reference for the analytic arm solver (tests and benchmarks only): Levenberg-
// Marquardt on the same 12 DOF (chest 3, collar 2, shoulder 3, elbow 1, wrist 3), starting from
// the captured pose, forward-difference Jacobian, no joint limits.
//
// Parametrisation (each joint's increment is post-multiplied in its own frame, on top of the
// captured local rotation): chest, shoulder, wrist: rotation vectors (3); collar: rotation
// vector in the plane perpendicular to the clavicle (2, no roll); elbow: angle about the captured
// hinge (normal of the upper/lower arm plane; any perpendicular if straight).
// Residual: [(p_wrist - goal) / L; log(R_wrist^T R_goal)] (1 radian weighs like one arm length).
#pragma once

#include <Eigen/Dense>
#include <cmath>

#include "ik/ik.h"

namespace mwarp::ik::test {

struct NumericalResult {
  bool converged = false;  // position error <= 1e-6 L and orientation error <= 1e-4 deg
  double position_error = 0.0;
  double orientation_error_deg = 0.0;
  int iterations = 0;
};

class NumericalArm {
 public:
  using Vec12 = Eigen::Matrix<double, 12, 1>;
  using Vec6 = Eigen::Matrix<double, 6, 1>;

  explicit NumericalArm(const ArmFrame& f) : f_(f) {
    length_ = f.prev_p_joint[3].norm() + f.prev_p_joint[4].norm();
    Mat3 w[5];
    Vec3 p[5];
    Fk(Vec12::Zero(), w, p);
    // Collar axes perpendicular to the clavicle, collar frame.
    const Vec3 clav = w[1].transpose() * (p[2] - p[1]);
    const Vec3 cu = clav.norm() > 0 ? Vec3(clav.normalized()) : Vec3::UnitX();
    collar_a_ = Perp(cu);
    collar_b_ = cu.cross(collar_a_);
    // Elbow hinge, elbow frame.
    const Vec3 upper = w[3].transpose() * (p[3] - p[2]);
    const Vec3 lower = f.prev_p_joint[4];
    const Vec3 n = upper.cross(lower);
    hinge_ = n.norm() > 1e-9 * upper.norm() * lower.norm() ? Vec3(n.normalized())
                                                           : Perp(upper.normalized());
  }

  NumericalResult Solve(const Vec3& goal_p, const Mat3& goal_r, int max_iterations = 100) const {
    Vec12 x = Vec12::Zero();
    Vec6 r = Residual(x, goal_p, goal_r);
    double lambda = 1e-3;
    NumericalResult out;
    for (out.iterations = 0; out.iterations < max_iterations; ++out.iterations) {
      if (Met(r)) break;
      Eigen::Matrix<double, 6, 12> jac;
      const double h = 1e-7;
      for (int i = 0; i < 12; ++i) {
        Vec12 xh = x;
        xh[i] += h;
        jac.col(i) = (Residual(xh, goal_p, goal_r) - r) / h;
      }
      const Eigen::Matrix<double, 12, 12> jtj = jac.transpose() * jac;
      const Vec12 g = jac.transpose() * r;
      bool improved = false;
      for (int tries = 0; tries < 10 && !improved; ++tries) {
        Eigen::Matrix<double, 12, 12> a = jtj;
        a.diagonal().array() += lambda * (1.0 + jtj.diagonal().array());
        const Vec12 step = a.ldlt().solve(-g);
        const Vec6 r_new = Residual(x + step, goal_p, goal_r);
        if (r_new.squaredNorm() < r.squaredNorm()) {
          x += step;
          r = r_new;
          lambda = std::max(lambda / 10.0, 1e-12);
          improved = true;
        } else {
          lambda *= 10.0;
        }
      }
      if (!improved) break;
    }
    out.position_error = r.head<3>().norm() * length_;
    out.orientation_error_deg = r.tail<3>().norm() * kRadToDeg;
    out.converged = Met(r);
    return out;
  }

 private:
  static Vec3 Perp(const Vec3& u) {
    const Vec3 t = std::abs(u.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    return u.cross(t).normalized();
  }
  static Mat3 Exp(const Vec3& w) {
    const double a = w.norm();
    return a > 0 ? Mat3(Eigen::AngleAxisd(a, w / a)) : Mat3::Identity();
  }
  bool Met(const Vec6& r) const {
    return r.head<3>().norm() <= 1e-6 && r.tail<3>().norm() * kRadToDeg <= 1e-4;
  }
  void Fk(const Vec12& x, Mat3 (&w)[5], Vec3 (&p)[5]) const {
    Mat3 local[5];
    local[0] = f_.parent_R_joint[0] * Exp(x.segment<3>(0));
    local[1] = f_.parent_R_joint[1] * Exp(x[3] * collar_a_ + x[4] * collar_b_);
    local[2] = f_.parent_R_joint[2] * Exp(x.segment<3>(5));
    local[3] = f_.parent_R_joint[3] * Exp(x[8] * hinge_);
    local[4] = f_.parent_R_joint[4] * Exp(x.segment<3>(9));
    p[0] = f_.p_world_joint[0];
    w[0] = f_.world_R_chest_parent * local[0];
    for (int k = 1; k < 5; ++k) {
      p[k] = p[k - 1] + w[k - 1] * f_.prev_p_joint[k];
      w[k] = w[k - 1] * f_.prev_R_parent[k] * local[k];
    }
  }
  Vec6 Residual(const Vec12& x, const Vec3& goal_p, const Mat3& goal_r) const {
    Mat3 w[5];
    Vec3 p[5];
    Fk(x, w, p);
    Vec6 r;
    r.head<3>() = (p[4] - goal_p) / length_;
    const Eigen::AngleAxisd aa(Mat3(w[4].transpose() * goal_r));
    r.tail<3>() = aa.angle() * aa.axis();
    return r;
  }

  const ArmFrame& f_;
  double length_ = 1.0;
  Vec3 collar_a_, collar_b_, hinge_;
};

// Limits that admit everything, so the analytic solver is compared on the same free 12 DOF.
inline figure::JointLimits OpenLimits() {
  figure::JointLimits l;
  l.spine_flexion_max = kPi;
  l.spine_extension_max = kPi;
  l.spine_lateral_max = kPi;
  l.spine_twist_max = kPi;
  l.humeral_twist_min = -kPi;
  l.humeral_twist_max = kPi;
  l.forearm_twist_min = -kPi;
  l.forearm_twist_max = kPi;
  l.collar.swing_max = kPi;
  l.shoulder.swing_max = kPi;
  l.elbow_interior_min = 0.0;
  l.wrist_swing_max = kPi;
  return l;
}

}  // namespace mwarp::ik::test
