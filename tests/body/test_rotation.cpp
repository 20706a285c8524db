#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"

namespace priortrack {
namespace {

const char* kOrders[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ"};

TEST(Rotation, EulerRoundTripEveryOrder) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (const char* name : kOrders) {
    const AxisOrder order = parse_axis_order(name);
    for (int trial = 0; trial < 200; ++trial) {
      const Eigen::Vector3d a(u(rng), u(rng), u(rng));
      const Eigen::Matrix3d r = euler_to_matrix(order, a);
      const Eigen::Vector3d b = matrix_to_euler(r, order);
      EXPECT_LT((euler_to_matrix(order, b) - r).norm(), 1e-10) << name << " trial " << trial;
      // With the original angles as reference we must get them back (up to 2 pi).
      const Eigen::Vector3d c = matrix_to_euler(r, order, &a);
      EXPECT_LT((c - a).norm(), 1e-8) << name << " trial " << trial << " got " << c.transpose() << " want " << a.transpose();
    }
  }
}

TEST(Rotation, GimbalLockKeepsReferenceThirdAngle) {
  const AxisOrder order = parse_axis_order("ZXY");
  const Eigen::Vector3d a(0.3, std::numbers::pi / 2, -0.4);
  const Eigen::Matrix3d r = euler_to_matrix(order, a);
  const Eigen::Vector3d b = matrix_to_euler(r, order, &a);
  EXPECT_LT((euler_to_matrix(order, b) - r).norm(), 1e-8);
  EXPECT_NEAR(b[2], a[2], 1e-9);
  const Eigen::Vector3d c = matrix_to_euler(r, order);
  EXPECT_LT((euler_to_matrix(order, c) - r).norm(), 1e-8);
}

TEST(Rotation, WrapAndUnwrap) {
  EXPECT_NEAR(wrap_angle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(-std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(unwrap_near(-3.1, 3.1), -3.1 + 2 * std::numbers::pi, 1e-12);
}

TEST(Rotation, FitFewerAxesIsExactInFamily) {
  const int axes2[] = {0, 2};
  double angles[2], residual = 1;
  const Eigen::Matrix3d r = axis_rotation(0, 0.7) * axis_rotation(2, -1.1);
  fit_axis_angles(r, axes2, angles, {}, &residual);
  EXPECT_NEAR(angles[0], 0.7, 1e-12);
  EXPECT_NEAR(angles[1], -1.1, 1e-12);
  EXPECT_LT(residual, 1e-12);
  const int axes1[] = {1};
  double a1[1];
  fit_axis_angles(axis_rotation(1, 2.5) * axis_rotation(0, 0.1), axes1, a1, {}, &residual);
  EXPECT_NEAR(a1[0], 2.5, 1e-9);
  EXPECT_NEAR(residual, 0.1, 1e-9);
}

TEST(Rotation, RejectsBadOrders) {
  EXPECT_THROW(parse_axis_order("XXY"), InvalidArgument);
  EXPECT_THROW(parse_axis_order("AB"), InvalidArgument);
}

}  // namespace
}  // namespace priortrack

namespace priortrack {
namespace {

TEST(Rotation, FitTwoAxesBeyondHalfPi) {
  // R_x(a) R_z(b) with |b| > pi/2: the canonical Tait-Bryan solution has |middle| <= pi/2, so
  // the fit must switch to the equivalent solution whose dropped third angle is 0, not pi.
  const int axes[] = {0, 2};
  for (double a : {-2.5, -0.3, 0.4, 2.9})
    for (double b : {-2.8, -1.9, 1.7, 3.0}) {
      const Eigen::Matrix3d r = axis_rotation(0, a) * axis_rotation(2, b);
      double angles[2], residual = 1;
      fit_axis_angles(r, axes, angles, {}, &residual);
      EXPECT_LT(residual, 1e-9) << "a=" << a << " b=" << b;
      EXPECT_LT((axis_rotation(0, angles[0]) * axis_rotation(2, angles[1]) - r).norm(), 1e-9) << "a=" << a << " b=" << b;
      const double far_ref[] = {a + 6.0, b - 6.0};
      fit_axis_angles(r, axes, angles, far_ref, &residual);
      EXPECT_LT(residual, 1e-9) << "far reference, a=" << a << " b=" << b;
    }
}

}  // namespace
}  // namespace priortrack
