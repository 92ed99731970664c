// Tests of core/euler.h against an independent construction (Eigen::AngleAxisd products) and
// against round-trip properties, for all six orders, including gimbal-lock neighbourhoods.
#include "core/euler.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace mwarp {
namespace {

// Tolerances.
// Products of three rotation matrices built from std::sin/std::cos: each entry carries a few ulps
// of rounding, so 1e-14 is generous and still catches any wrong sign or axis (errors ~1e-1).
constexpr double kMatrixTol = 1e-14;
// "Exact" reconstruction demanded by the brief: the decomposition must reproduce the matrix to
// 1e-12 (Frobenius norm), far below any visible effect and far above double rounding (~1e-15).
constexpr double kReconstructTol = 1e-12;
// Angles recovered from a well-conditioned matrix (|cos a1| not small): atan2 of entries known to
// ~1e-16 gives angles to ~1e-15; 1e-12 rad leaves room for the chain of products.
constexpr double kAngleTol = 1e-12;

const std::array<std::string, 6> kOrderNames = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};

std::vector<EulerOrder> AllOrders() {
  std::vector<EulerOrder> orders;
  for (const auto& name : kOrderNames) orders.push_back(*EulerOrder::FromString(name));
  return orders;
}

// Independent construction: Eigen's AngleAxis about the unit axis vectors, composed in listed
// order.
Mat3 Reference(const EulerOrder& order, const Vec3& angles) {
  Mat3 r = Mat3::Identity();
  for (int n = 0; n < 3; ++n) {
    r = r * Eigen::AngleAxisd(angles[n], Vec3::Unit(order.axes[static_cast<size_t>(n)]))
                .toRotationMatrix();
  }
  return r;
}

std::string Describe(const EulerOrder& order, const Vec3& v) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s (%.17g, %.17g, %.17g) rad", order.ToString().c_str(), v[0],
                v[1], v[2]);
  return buf;
}

TEST(EulerOrder, FromStringAcceptsTheSixOrdersAndRejectsOthers) {
  for (const auto& name : kOrderNames) {
    const auto order = EulerOrder::FromString(name);
    ASSERT_TRUE(order.has_value()) << name;
    EXPECT_EQ(order->ToString(), name);
    EXPECT_EQ(order->axes[0], name[0] - 'X');
  }
  EXPECT_FALSE(EulerOrder::FromString("XXY"));
  EXPECT_FALSE(EulerOrder::FromString("XY"));
  EXPECT_FALSE(EulerOrder::FromString("xyz"));
  EXPECT_FALSE(EulerOrder::FromString("XYZW"));
  EXPECT_FALSE(EulerOrder::FromString("XYA"));
  EXPECT_EQ(EulerOrder{}.ToString(), "ZXY");  // the documented default
}

TEST(AxisRotation, IsRightHanded) {
  // Quarter turns, worked by hand: Rx(90) y = z, Ry(90) z = x, Rz(90) x = y.
  const double q = kPi / 2;
  EXPECT_LT((AxisRotation(0, q) * Vec3::UnitY() - Vec3::UnitZ()).norm(), kMatrixTol);
  EXPECT_LT((AxisRotation(1, q) * Vec3::UnitZ() - Vec3::UnitX()).norm(), kMatrixTol);
  EXPECT_LT((AxisRotation(2, q) * Vec3::UnitX() - Vec3::UnitY()).norm(), kMatrixTol);
}

TEST(EulerToMatrix, MatchesAngleAxisProductsForAllOrders) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> angle(-2 * kPi, 2 * kPi);
  for (const EulerOrder& order : AllOrders()) {
    for (int trial = 0; trial < 200; ++trial) {
      const Vec3 a(angle(rng), angle(rng), angle(rng));
      const Mat3 got = EulerToMatrix(order, a);
      const Mat3 want = Reference(order, a);
      ASSERT_LT((got - want).norm(), kMatrixTol) << Describe(order, a) << "\n"
                                                 << got << "\n"
                                                 << want;
    }
  }
}

TEST(EulerToMatrix, HandWorkedZXY) {
  // ZXY with (90, 90, 0) deg: Rz(90) * Rx(90). x -> Rx: x -> Rz: y. y -> Rx: z -> Rz: z.
  const auto order = *EulerOrder::FromString("ZXY");
  const Mat3 r = EulerToMatrix(order, Vec3(kPi / 2, kPi / 2, 0));
  EXPECT_LT((r * Vec3::UnitX() - Vec3::UnitY()).norm(), kMatrixTol);
  EXPECT_LT((r * Vec3::UnitY() - Vec3::UnitZ()).norm(), kMatrixTol);
}

TEST(MatrixToEuler, RoundTripsRandomAnglesInPrincipalRange) {
  std::mt19937_64 rng(777);
  // Keep the middle angle away from +-90 deg (tested separately) so angles are well conditioned.
  std::uniform_real_distribution<double> outer(-kPi + 1e-3, kPi - 1e-3);
  std::uniform_real_distribution<double> middle(-kPi / 2 + 1e-2, kPi / 2 - 1e-2);
  for (const EulerOrder& order : AllOrders()) {
    for (int trial = 0; trial < 500; ++trial) {
      const Vec3 a(outer(rng), middle(rng), outer(rng));
      const Mat3 r = EulerToMatrix(order, a);
      const Vec3 got = MatrixToEuler(order, r);
      ASSERT_LT((got - a).cwiseAbs().maxCoeff(), kAngleTol)
          << Describe(order, a) << " -> " << Describe(order, got);
      ASSERT_LE(std::abs(got[1]), kPi / 2);
    }
  }
}

TEST(MatrixToEuler, ReconstructsAnyMatrixWithinDocumentedRanges) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> angle(-10.0, 10.0);
  for (const EulerOrder& order : AllOrders()) {
    for (int trial = 0; trial < 500; ++trial) {
      const Vec3 a(angle(rng), angle(rng), angle(rng));
      const Mat3 r = Reference(order, a);
      const Vec3 got = MatrixToEuler(order, r);
      ASSERT_LT((EulerToMatrix(order, got) - r).norm(), kReconstructTol) << Describe(order, a);
      EXPECT_LE(std::abs(got[0]), kPi);
      EXPECT_LE(std::abs(got[1]), kPi / 2);
      EXPECT_LE(std::abs(got[2]), kPi);
    }
  }
}

TEST(WrapNearest, PicksTheNearestTwoPiMultiple) {
  EXPECT_DOUBLE_EQ(WrapNearest(0.1, 2 * kPi), 0.1 + 2 * kPi);
  EXPECT_DOUBLE_EQ(WrapNearest(0.1, -4 * kPi + 0.2), 0.1 - 4 * kPi);
  EXPECT_DOUBLE_EQ(WrapNearest(3.0, -3.0), 3.0 - 2 * kPi);
  EXPECT_DOUBLE_EQ(WrapNearest(-1.0, -1.0), -1.0);
}

// The reference triples the Nearest tests use, built from one base triple: the base itself, 360-
// degree wraps of each angle, the alternative branch (a0 + pi, pi - a1, a2 + pi) and angles well
// beyond +-180 degrees.
std::vector<Vec3> ReferencesFrom(const Vec3& base) {
  const double t = 2 * kPi;
  const Vec3 alt(base[0] + kPi, kPi - base[1], base[2] - kPi);
  return {base,
          base + Vec3(t, 0, 0),
          base + Vec3(0, -t, 0),
          base + Vec3(0, 0, t),
          base + Vec3(-t, t, -t),
          base + Vec3(2 * t, -3 * t, 5 * t),
          alt,
          alt + Vec3(-t, 0, t),
          alt + Vec3(0, 2 * t, 0)};
}

TEST(MatrixToEulerNearest, ReturnsTheReferenceWhenTheMatrixCameFromIt) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> outer(-kPi, kPi);
  std::uniform_real_distribution<double> middle(-kPi / 2 + 0.05, kPi / 2 - 0.05);
  for (const EulerOrder& order : AllOrders()) {
    for (int trial = 0; trial < 100; ++trial) {
      const Vec3 base(outer(rng), middle(rng), outer(rng));
      for (const Vec3& ref : ReferencesFrom(base)) {
        const Mat3 r = EulerToMatrix(order, ref);
        const Vec3 got = MatrixToEulerNearest(order, r, ref);
        // The reference angles reach 36 rad; their own rounding is ~1e-14, inside 1e-12.
        ASSERT_LT((got - ref).cwiseAbs().maxCoeff(), kAngleTol)
            << Describe(order, ref) << " -> " << Describe(order, got);
        ASSERT_LT((EulerToMatrix(order, got) - r).norm(), kReconstructTol);
      }
    }
  }
}

TEST(MatrixToEulerNearest, HandWorkedReferencesBeyond180Degrees) {
  const auto order = *EulerOrder::FromString("ZYX");
  const double d = kDegToRad;
  // Matrix of (350, 20, -190) deg; reference near the 360-wrapped and alternative values.
  const Mat3 r = EulerToMatrix(order, Vec3(350 * d, 20 * d, -190 * d));
  // Principal: (-10, 20, 170). Near a reference of (355, 25, -185) the answer is (350, 20, -190).
  Vec3 got = MatrixToEulerNearest(order, r, Vec3(355 * d, 25 * d, -185 * d));
  EXPECT_LT((got - Vec3(350 * d, 20 * d, -190 * d)).norm(), kAngleTol) << got / d;
  // The alternative branch is (-10 + 180, 180 - 20, 170 + 180) = (170, 160, 350).
  got = MatrixToEulerNearest(order, r, Vec3(160 * d, 150 * d, 340 * d));
  EXPECT_LT((got - Vec3(170 * d, 160 * d, 350 * d)).norm(), kAngleTol) << got / d;
  // Principal near a small reference.
  got = MatrixToEulerNearest(order, r, Vec3(0, 0, 0));
  EXPECT_LT((got - Vec3(-10 * d, 20 * d, 170 * d)).norm(), kAngleTol) << got / d;
}

TEST(MatrixToEulerNearest, PerturbedMatrixStaysOnTheReferenceBranch) {
  // A small change of the rotation must give a small change of the angles (no branch flip, no
  // 360-degree jump), for references on either branch and with wraps.
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> outer(-kPi, kPi);
  std::uniform_real_distribution<double> middle(-kPi / 2 + 0.2, kPi / 2 - 0.2);
  std::uniform_real_distribution<double> small(-1e-3, 1e-3);
  for (const EulerOrder& order : AllOrders()) {
    for (int trial = 0; trial < 50; ++trial) {
      const Vec3 base(outer(rng), middle(rng), outer(rng));
      for (const Vec3& ref : ReferencesFrom(base)) {
        const Mat3 delta = EulerToMatrix(order, Vec3(small(rng), small(rng), small(rng)));
        const Mat3 r = EulerToMatrix(order, ref) * delta;
        const Vec3 got = MatrixToEulerNearest(order, r, ref);
        ASSERT_LT((EulerToMatrix(order, got) - r).norm(), kReconstructTol);
        // |cos a1| >= sin(0.2) here, so a rotation change of ~2e-3 rad moves angles by < 0.05.
        ASSERT_LT((got - ref).cwiseAbs().maxCoeff(), 0.05)
            << Describe(order, ref) << " -> " << Describe(order, got);
      }
    }
  }
}

// Gimbal lock: middle angle at +-90 deg exactly, and +-90 deg +- 1e-9 and +- 1e-5.
TEST(MatrixToEulerNearest, GimbalLockNeighbourhoods) {
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> outer(-kPi, kPi);
  const double offsets[] = {0.0, 1e-9, -1e-9, 1e-5, -1e-5};
  for (const EulerOrder& order : AllOrders()) {
    for (double sign : {1.0, -1.0}) {
      for (double offset : offsets) {
        for (int trial = 0; trial < 40; ++trial) {
          const Vec3 base(outer(rng), sign * kPi / 2 + offset, outer(rng));
          for (const Vec3& ref : ReferencesFrom(base)) {
            const Mat3 r = EulerToMatrix(order, ref);
            const Vec3 got = MatrixToEulerNearest(order, r, ref);
            ASSERT_LT((EulerToMatrix(order, got) - r).norm(), kReconstructTol)
                << Describe(order, ref) << " -> " << Describe(order, got);
            // The matrix determines a0 only to ~eps / |cos a1| (1e-7 at 1e-9 from the lock), but
            // the reference itself is an exact answer and the nearest one, so it must come back.
            ASSERT_LT((got - ref).cwiseAbs().maxCoeff(), kAngleTol)
                << Describe(order, ref) << " -> " << Describe(order, got);
          }
        }
      }
    }
  }
}

TEST(MatrixToEulerNearest, GimbalLockSplitsTheFreeAngleNearestToTheReference) {
  // At a1 = +90 deg exactly, XYZ: Ry(90) carries z to x, so Ry(90) Rz(t) = Rx(t) Ry(90) and
  // Rx(a0) Ry(90) Rz(a2) = Rx(a0 + a2) Ry(90) depends on a0 + a2 only.
  const auto order = *EulerOrder::FromString("XYZ");
  const double sum = 0.7;
  const Mat3 r = EulerToMatrix(order, Vec3(sum, kPi / 2, 0));
  // A reference whose a0 + a2 differs from 0.7 by 0.3: least squares moves each by 0.15.
  const Vec3 ref(0.2, kPi / 2, 0.2);
  const Vec3 got = MatrixToEulerNearest(order, r, ref);
  EXPECT_LT((EulerToMatrix(order, got) - r).norm(), kReconstructTol);
  EXPECT_NEAR(got[0] + got[2], sum, 1e-12);
  EXPECT_NEAR(got[0], 0.35, 1e-9);  // 1e-9: the split is solved from entries near cos(pi/2)
  EXPECT_NEAR(got[2], 0.35, 1e-9);
  EXPECT_NEAR(got[1], kPi / 2, 1e-9);

  // Every order at +-90 deg, where a0 + a2 or a0 - a2 is what the matrix fixes: the result must be
  // exact and no farther from the reference than the principal decomposition.
  for (const EulerOrder& o : AllOrders()) {
    for (double mid : {kPi / 2, -kPi / 2}) {
      const Mat3 m = EulerToMatrix(o, Vec3(1.1, mid, -0.4));
      const Vec3 reference(0.3, mid, 0.9);
      const Vec3 nearest = MatrixToEulerNearest(o, m, reference);
      EXPECT_LT((EulerToMatrix(o, nearest) - m).norm(), kReconstructTol) << o.ToString();
      const Vec3 principal = MatrixToEuler(o, m);
      Vec3 wrapped;
      for (int n = 0; n < 3; ++n) wrapped[n] = WrapNearest(principal[n], reference[n]);
      EXPECT_LE((nearest - reference).norm(), (wrapped - reference).norm() + 1e-12) << o.ToString();
    }
  }
}

TEST(MatrixToEulerNearest, SlightlyNonOrthonormalInputKeepsTheBranch) {
  // Matrices assembled by long chains of products drift from SO(3) by ~1e-12..1e-10; the branch
  // choice must still follow the reference rather than whichever candidate has the lowest error.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> outer(-kPi, kPi);
  std::uniform_real_distribution<double> middle(-1.3, 1.3);
  std::uniform_real_distribution<double> noise(-1e-10, 1e-10);
  for (const EulerOrder& order : AllOrders()) {
    for (int trial = 0; trial < 100; ++trial) {
      const Vec3 base(outer(rng), middle(rng), outer(rng));
      for (const Vec3& ref : ReferencesFrom(base)) {
        Mat3 r = EulerToMatrix(order, ref);
        for (int i = 0; i < 9; ++i) r.data()[i] += noise(rng);
        const Vec3 got = MatrixToEulerNearest(order, r, ref);
        // 9 entries perturbed by <= 1e-10 move the angles by ~1e-9 at |cos a1| >= cos(1.3).
        ASSERT_LT((got - ref).cwiseAbs().maxCoeff(), 1e-8)
            << Describe(order, ref) << " -> " << Describe(order, got);
      }
    }
  }
}

}  // namespace
}  // namespace mwarp
