// SO(3) exponential map, logarithm and left Jacobian (body/rotation.h).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>
#include <random>

#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

using testing::kPi;

Eigen::Vector3d vee(const Eigen::Matrix3d& k) { return Eigen::Vector3d(k(2, 1) - k(1, 2), k(0, 2) - k(2, 0), k(1, 0) - k(0, 1)) / 2; }

TEST(So3, ExpMatchesAngleAxis) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double radius : {1e-9, 1e-5, 1e-4, 0.3, 2.0, kPi - 1e-7, kPi, 4.0, 2 * kPi - 1e-3, 9.0}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Eigen::Vector3d r = radius * axis;
      const Eigen::Matrix3d expected = Eigen::AngleAxisd(radius, axis).toRotationMatrix();
      EXPECT_LT((so3_exp(r) - expected).norm(), 1e-14 + 1e-15 * radius) << "radius " << radius;
    }
  }
}

TEST(So3, LogInvertsExpOnPrincipalBall) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double radius : {0.0, 1e-12, 1e-6, 1e-4 * 0.999, 1e-4 * 1.001, 0.5, 2.5, kPi - 1e-6}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::Vector3d r = radius * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Eigen::Vector3d back = so3_log(so3_exp(r));
      EXPECT_LT((back - r).norm(), 1e-13 + 1e-9 * (radius > 3 ? 1 : 0)) << "radius " << radius << " got " << back.transpose();
    }
  }
}

TEST(So3, LogAtPiAndBeyondGivesSameRotation) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double radius : {kPi, kPi + 0.2, 2 * kPi, 2 * kPi + 0.1, 5 * kPi}) {
    const Eigen::Vector3d r = radius * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Eigen::Vector3d back = so3_log(so3_exp(r));
    EXPECT_LE(back.norm(), kPi + 1e-12) << "radius " << radius;
    EXPECT_LT((so3_exp(back) - so3_exp(r)).norm(), 1e-12) << "radius " << radius;
  }
}

// w = J_l(r) dr: compare with the finite-difference angular velocity vee(dR R^T).
TEST(So3, LeftJacobianMatchesCentralDifferences) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double radius : {0.0, 1e-5, 0.7, 3.0, kPi, 5.0, 2 * kPi - 0.01, 2 * kPi + 0.01}) {
    const Eigen::Vector3d r = radius * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Eigen::Matrix3d r0t = so3_exp(r).transpose();
    // Angular velocity of exp(x) relative to exp(r), read off as a rotation vector so that the
    // central difference of it at x = r is the left Jacobian.
    const Eigen::MatrixXd numeric = testing::numeric_jacobian(
        [&](const Eigen::VectorXd& x) { return Eigen::VectorXd(so3_log(so3_exp(x) * r0t)); }, r, 1e-6);
    EXPECT_TRUE(testing::jacobians_match(so3_left_jacobian(r), numeric, 1e-8, "J_l at radius " + std::to_string(radius)));
    const Eigen::Matrix3d small = so3_exp(r + Eigen::Vector3d(1e-7, -2e-7, 3e-7)) * r0t;
    EXPECT_LT((vee(small) - so3_left_jacobian(r) * Eigen::Vector3d(1e-7, -2e-7, 3e-7)).norm(), 1e-13);
  }
}

TEST(So3, FusedExpAndLeftJacobianAgree) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double radius : {0.0, 1e-5, 0.9, 3.0, 7.0}) {
    const Eigen::Vector3d r = radius * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    Eigen::Matrix3d jl;
    EXPECT_EQ(so3_exp(r, &jl), so3_exp(r)) << "radius " << radius;
    EXPECT_LT((jl - so3_left_jacobian(r)).norm(), 1e-15) << "radius " << radius;
  }
}

TEST(So3, LeftJacobianInverse) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double radius : {0.0, 1e-5, 1.0, 3.0, 6.0, 7.0}) {
    const Eigen::Vector3d r = radius * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    EXPECT_LT((so3_left_jacobian_inverse(r) * so3_left_jacobian(r) - Eigen::Matrix3d::Identity()).norm(), 1e-10)
        << "radius " << radius;
  }
  EXPECT_THROW(so3_left_jacobian_inverse(Eigen::Vector3d(2 * kPi, 0, 0)), InvalidArgument);
}

}  // namespace
}  // namespace priortrack
