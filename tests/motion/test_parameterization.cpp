// Joint-rotation parameterisations of thesis ch. 7.1.1 (motion/parameterization.h): round
// trips, angular-velocity Jacobians against central differences, and the hard cases (angle
// wrap at +-180 deg, gimbal lock, exp-map shells at 2 pi n, quaternion sign flips, 1- and
// 2-DOF joints).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>
#include <random>

#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "priortrack/motion/parameterization.h"
#include "support/test_support.h"
#include "motion/motion_test_data.h"

namespace priortrack {
namespace {

using testing::kPi;
using testing::kAngular;
const std::vector<std::vector<int>> kAxisSets = {{0}, {1}, {2}, {0, 2}, {2, 1}, {1, 0}, {2, 1, 0}, {2, 0, 1},
                                                 {0, 1, 2}, {1, 2, 0}, {2, 0, 2}};

std::string case_name(Parameterization p, const std::vector<int>& axes) {
  std::string s(parameterization_name(p));
  s += " axes ";
  for (int a : axes) s += static_cast<char>('X' + a);
  return s;
}

Eigen::Matrix3d euler_product(const std::vector<int>& axes, std::span<const double> angles) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (size_t k = 0; k < axes.size(); ++k) r = r * axis_rotation(axes[k], angles[k]);
  return r;
}

std::vector<double> random_angles(size_t n, std::mt19937& rng, double range = kPi) {
  std::uniform_real_distribution<double> u(-range, range);
  std::vector<double> a(n);
  for (double& x : a) x = u(rng);
  return a;
}

TEST(Parameterization, NamesRoundTrip) {
  for (Parameterization p : {Parameterization::Euler, Parameterization::Quaternion, Parameterization::ExpMap,
                             Parameterization::CosSin, Parameterization::Positions})
    EXPECT_EQ(parse_parameterization(parameterization_name(p)), p);
  EXPECT_EQ(parse_parameterization("Exp-Map"), Parameterization::ExpMap);
  EXPECT_EQ(parse_parameterization("cos_sin"), Parameterization::CosSin);
  try {
    parse_parameterization("rotmat");
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("expmap"), std::string::npos) << e.what();
  }
  EXPECT_THROW(JointRotationCodec(Parameterization::Positions, {0}), InvalidArgument);
  EXPECT_THROW(JointRotationCodec(Parameterization::Euler, {}), InvalidArgument);
  EXPECT_THROW(JointRotationCodec(Parameterization::Euler, {0, 1, 2, 0}), InvalidArgument);
  EXPECT_THROW(JointRotationCodec(Parameterization::Euler, {3}), InvalidArgument);
}

TEST(Parameterization, SizesAndNames) {
  EXPECT_EQ(JointRotationCodec(Parameterization::Euler, {0, 2}).size(), 2);
  EXPECT_EQ(JointRotationCodec(Parameterization::CosSin, {0, 2}).size(), 4);
  EXPECT_EQ(JointRotationCodec(Parameterization::Quaternion, {0}).size(), 4);
  EXPECT_EQ(JointRotationCodec(Parameterization::ExpMap, {0}).size(), 3);
  EXPECT_EQ(JointRotationCodec(Parameterization::ExpMap, {0}).suffix(2), "ez");
  EXPECT_EQ(JointRotationCodec(Parameterization::Quaternion, {0}).suffix(0), "qw");
  EXPECT_EQ(JointRotationCodec(Parameterization::CosSin, {0, 2}).angle_of(3), 1);
}

// encode -> rotation reproduces R(q); decode with the true angles as reference gives them back.
TEST(Parameterization, RoundTripEveryCodecAndAxisSet) {
  std::mt19937 rng(41);
  for (Parameterization p : kAngular) {
    for (const auto& axes : kAxisSets) {
      const JointRotationCodec codec(p, axes);
      for (int trial = 0; trial < 50; ++trial) {
        std::vector<double> a = random_angles(axes.size(), rng);
        if (axes.size() == 3 && axes[0] == axes[2]) a[1] = std::abs(a[1]) * 0.9 + 0.05;  // avoid proper-Euler lock
        else if (axes.size() == 3) a[1] *= 0.45;                                           // |middle| < pi/2: avoid lock
        std::vector<double> params(static_cast<size_t>(codec.size())), back(axes.size());
        codec.encode(a, params);
        const Eigen::Matrix3d expected = euler_product(axes, a);
        EXPECT_LT((codec.rotation(params) - expected).norm(), 1e-12) << case_name(p, axes) << " trial " << trial;
        double residual = -1;
        codec.decode(params, back, a, &residual);
        EXPECT_LT(residual, 1e-7) << case_name(p, axes);
        for (size_t k = 0; k < axes.size(); ++k) EXPECT_NEAR(back[k], a[k], 1e-9) << case_name(p, axes) << " angle " << k;
        // Without a reference the result is still the same rotation.
        codec.decode(params, back);
        EXPECT_LT((euler_product(axes, back) - expected).norm(), 1e-9) << case_name(p, axes);
      }
    }
  }
}

// omega_k = d R / d p_k * R^T (as a vector), against central differences of the rotation
// vector of R(p + h e_k) R(p)^T.
TEST(Parameterization, AngularVelocityJacobiansMatchCentralDifferences) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Parameterization p : kAngular) {
    for (const auto& axes : kAxisSets) {
      const JointRotationCodec codec(p, axes);
      for (int trial = 0; trial < 12; ++trial) {
        Eigen::VectorXd params(codec.size());
        if (p == Parameterization::ExpMap) {
          // Radii spanning the ball and the shells beyond it (2 pi n excluded: singular there).
          const double radius = std::array<double, 6>{0.0, 1e-6, 1.0, kPi, 4.5, 8.0}[static_cast<size_t>(trial % 6)];
          params = radius * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
        } else {
          for (Eigen::Index i = 0; i < params.size(); ++i) params[i] = (p == Parameterization::Euler ? 3.0 : 1.5) * u(rng);
        }
        const std::span<const double> ps(params.data(), static_cast<size_t>(params.size()));
        JointAngularJacobian J;
        const Eigen::Matrix3d r0 = codec.rotation(ps, &J);
        ASSERT_EQ(J.cols(), codec.size());
        auto f = [&](const Eigen::VectorXd& x) {
          return Eigen::VectorXd(so3_log(codec.rotation(std::span<const double>(x.data(), static_cast<size_t>(x.size()))) *
                                         r0.transpose()));
        };
        const Eigen::MatrixXd N = testing::numeric_jacobian(f, params, 1e-6);
        EXPECT_TRUE(testing::jacobians_match(J, N, 1e-7, case_name(p, axes) + " trial " + std::to_string(trial)));
      }
    }
  }
}

TEST(Parameterization, EulerUnwrapsAcrossPlusMinus180) {
  const JointRotationCodec codec(Parameterization::Euler, {2, 0, 1});
  // A heading that turns through 180 deg; the file stores it wrapped to (-180, 180].
  std::vector<double> prev;
  double last = 0;
  for (int t = 0; t <= 40; ++t) {
    const double true_angle = 2.9 + 0.02 * t;  // 166 deg .. 212 deg
    const std::vector<double> native = {wrap_angle(true_angle), 0.1, -0.2};
    std::vector<double> params(3);
    codec.encode(native, params, prev);
    if (t == 0) EXPECT_NEAR(params[0], native[0], 0) << "first frame keeps the native value";
    else EXPECT_NEAR(params[0] - last, 0.02, 1e-12) << "frame " << t;
    EXPECT_NEAR(params[0], true_angle, 1e-12) << "frame " << t;
    last = params[0];
    prev = params;
  }
}

TEST(Parameterization, CosSinDecodeUnwrapsNearReference) {
  const JointRotationCodec codec(Parameterization::CosSin, {0});
  std::vector<double> params(2), back(1);
  const std::vector<double> a = {kPi - 0.05};
  codec.encode(a, params);
  const std::vector<double> ref = {-kPi + 0.02};  // just across -180 deg
  codec.decode(params, back, ref);
  EXPECT_NEAR(back[0], a[0] - 2 * kPi, 1e-12);
  // Non-unit (cos, sin) pairs still decode to their direction.
  const std::vector<double> scaled = {3 * params[0], 3 * params[1]};
  codec.decode(scaled, back);
  EXPECT_NEAR(back[0], a[0], 1e-12);
  // The undefined (0, 0) point: angle 0, zero derivative.
  JointAngularJacobian J;
  const std::vector<double> zero = {0.0, 0.0};
  EXPECT_LT((codec.rotation(zero, &J) - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_EQ(J.norm(), 0.0);
}

TEST(Parameterization, GimbalLockKeepsReferenceThirdAngle) {
  for (Parameterization p : {Parameterization::Quaternion, Parameterization::ExpMap}) {
    const std::vector<int> axes = {2, 0, 1};  // ZXY, locked at X = +-90 deg
    const JointRotationCodec codec(p, axes);
    for (double mid : {kPi / 2, -kPi / 2}) {
      const std::vector<double> a = {0.4, mid, -0.7};
      std::vector<double> params(static_cast<size_t>(codec.size())), back(3);
      codec.encode(a, params);
      codec.decode(params, back, a);
      EXPECT_LT((euler_product(axes, back) - euler_product(axes, a)).norm(), 1e-7) << parameterization_name(p);
      EXPECT_NEAR(back[2], a[2], 1e-9) << parameterization_name(p) << " third angle";
      EXPECT_NEAR(back[0], a[0], 1e-6) << parameterization_name(p) << " first angle";
    }
    // Near (not at) the lock the Jacobian stays exact (the singularity is Euler's, not the codec's).
    const std::vector<double> near = {0.4, kPi / 2 - 1e-4, -0.7};
    std::vector<double> params(static_cast<size_t>(codec.size()));
    codec.encode(near, params);
    Eigen::VectorXd x = Eigen::Map<Eigen::VectorXd>(params.data(), codec.size());
    JointAngularJacobian J;
    const Eigen::Matrix3d r0 = codec.rotation(params, &J);
    const Eigen::MatrixXd N = testing::numeric_jacobian(
        [&](const Eigen::VectorXd& y) {
          return Eigen::VectorXd(so3_log(codec.rotation(std::span<const double>(y.data(), static_cast<size_t>(y.size()))) * r0.transpose()));
        },
        x);
    EXPECT_TRUE(testing::jacobians_match(J, N, 1e-7, std::string(parameterization_name(p)) + " near gimbal lock"));
  }
  // Euler at the lock: omega of the first and third channels coincide (rank 2), exactly.
  const JointRotationCodec euler(Parameterization::Euler, {2, 0, 1});
  JointAngularJacobian J;
  const std::vector<double> locked = {0.4, kPi / 2, -0.7};
  euler.rotation(locked, &J);
  EXPECT_LT(J.col(0).cross(J.col(2)).norm(), 1e-15);
}

TEST(Parameterization, ExpMapStaysContinuousThroughPiAndTwoPiN) {
  // One-DOF joint turning steadily through 4.5 turns: r_x must follow the unwrapped angle.
  {
    const JointRotationCodec codec(Parameterization::ExpMap, {0});
    std::vector<double> prev;
    for (int t = 0; t <= 300; ++t) {
      const double angle = -1.0 + 0.1 * t;  // -57 deg .. 1662 deg
      std::vector<double> params(3);
      const std::vector<double> native = {wrap_angle(angle)};
      codec.encode(native, params, prev);
      EXPECT_NEAR(params[0], angle, 1e-9) << "frame " << t;
      EXPECT_EQ(params[1], 0.0) << "1-DOF joint: exactly zero off-axis components";
      EXPECT_EQ(params[2], 0.0);
      prev = params;
    }
  }
  // Three-DOF joint rotating about a fixed oblique axis through |r| = pi, 2 pi, 3 pi, 4 pi.
  {
    const std::vector<int> axes = {2, 1, 0};
    const JointRotationCodec codec(Parameterization::ExpMap, axes);
    const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
    std::vector<double> prev;
    Eigen::Vector3d last = Eigen::Vector3d::Zero();
    for (int t = 0; t <= 260; ++t) {
      const double theta = 0.05 * t;  // up to 13 rad > 4 pi
      const Eigen::Matrix3d r = so3_exp(theta * axis);
      std::vector<double> a(3), params(3);
      fit_axis_angles(r, axes, a);
      codec.encode(a, params, prev);
      const Eigen::Vector3d v(params[0], params[1], params[2]);
      EXPECT_LT((v - theta * axis).norm(), 1e-8) << "frame " << t << " theta " << theta;
      if (t > 0) EXPECT_LT((v - last).norm(), 0.05 + 1e-8) << "jump at frame " << t;
      last = v;
      prev = params;
    }
  }
  // The helper directly: a shell choice towards a previous vector beyond 2 pi, and r = 0.
  const Eigen::Vector3d prev(2 * kPi + 0.1, 0, 0);
  EXPECT_LT((expmap_near(Eigen::Vector3d(0.12, 0, 0), prev) - Eigen::Vector3d(2 * kPi + 0.12, 0, 0)).norm(), 1e-12);
  EXPECT_LT((expmap_near(Eigen::Vector3d::Zero(), prev) - Eigen::Vector3d(2 * kPi, 0, 0)).norm(), 1e-12);
  EXPECT_LT((expmap_near(Eigen::Vector3d(-3.1, 0, 0), Eigen::Vector3d(3.1, 0, 0)) - Eigen::Vector3d(2 * kPi - 3.1, 0, 0)).norm(), 1e-12);
}

TEST(Parameterization, QuaternionHemisphereAndSignFlips) {
  const JointRotationCodec codec(Parameterization::Quaternion, {1});
  std::vector<double> prev;
  for (int t = 0; t <= 100; ++t) {
    const double angle = 0.1 * t;  // through 2 pi, where the canonical w >= 0 form flips sign
    const std::vector<double> native = {wrap_angle(angle)};
    std::vector<double> single(4), seq(4);
    codec.encode(native, single);
    EXPECT_GE(single[0], 0.0) << "single pose: w >= 0 at frame " << t;
    codec.encode(native, seq, prev);
    const Eigen::Vector4d q(seq[0], seq[1], seq[2], seq[3]);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    EXPECT_LT((q - Eigen::Vector4d(std::cos(angle / 2), 0, std::sin(angle / 2), 0)).norm(), 1e-12)
        << "sequence follows the continuous half-angle at frame " << t;
    EXPECT_EQ(seq[1], 0.0);
    EXPECT_EQ(seq[3], 0.0);
    if (!prev.empty()) EXPECT_GT(q.dot(Eigen::Vector4d(prev[0], prev[1], prev[2], prev[3])), 0.9);
    prev = seq;
  }
  // Half a turn the other way: w ~ 0 but still >= 0, unit length.
  const Eigen::Vector4d q = euler_axes_to_quaternion(std::vector<int>{0}, std::vector<double>{-kPi});
  EXPECT_GE(q[0], 0.0);
  EXPECT_NEAR(q.norm(), 1.0, 1e-15);
  // Non-unit quaternions are normalised; the zero quaternion is rejected.
  const std::vector<double> scaled = {2 * std::cos(0.3), 2 * std::sin(0.3), 0, 0};
  EXPECT_LT((codec.rotation(std::vector<double>{std::cos(0.3), 0, std::sin(0.3), 0}) - axis_rotation(1, 0.6)).norm(), 1e-12);
  EXPECT_LT((JointRotationCodec(Parameterization::Quaternion, {0}).rotation(scaled) - axis_rotation(0, 0.6)).norm(), 1e-12);
  EXPECT_THROW(codec.rotation(std::vector<double>{0, 0, 0, 0}), InvalidArgument);
}

TEST(Parameterization, FewerDofsFitAndReportResidual) {
  for (Parameterization p : {Parameterization::Quaternion, Parameterization::ExpMap}) {
    const JointRotationCodec codec(p, {0, 2});  // 2-DOF joint, e.g. ASF lfoot (rx rz)
    // Parameters of a rotation outside the X-then-Z family (it also twists about Y by 0.2).
    const Eigen::Matrix3d off = axis_rotation(0, 0.5) * axis_rotation(2, -0.3) * axis_rotation(1, 0.2);
    std::vector<double> params(static_cast<size_t>(codec.size()));
    if (p == Parameterization::Quaternion) {
      const Eigen::Quaterniond q(off);
      params = {q.w(), q.x(), q.y(), q.z()};
    } else {
      const Eigen::Vector3d r = so3_log(off);
      params = {r[0], r[1], r[2]};
    }
    std::vector<double> back(2);
    double residual = 0;
    codec.decode(params, back, {}, &residual);
    // The Tait-Bryan truncation drops exactly the third angle of the decomposition X Z Y.
    EXPECT_NEAR(back[0], 0.5, 1e-9) << parameterization_name(p);
    EXPECT_NEAR(back[1], -0.3, 1e-9) << parameterization_name(p);
    EXPECT_NEAR(residual, 0.2, 1e-9) << parameterization_name(p);
  }
  // 1-DOF: the twist about the axis is the best rotation about it.
  for (Parameterization p : {Parameterization::Quaternion, Parameterization::ExpMap}) {
    const JointRotationCodec codec(p, {0});
    const Eigen::Matrix3d off = axis_rotation(0, 2.5) * axis_rotation(1, 0.2);
    std::vector<double> params(static_cast<size_t>(codec.size()));
    if (p == Parameterization::Quaternion) {
      const Eigen::Quaterniond q(off);
      params = {q.w(), q.x(), q.y(), q.z()};
    } else {
      const Eigen::Vector3d r = so3_log(off);
      params = {r[0], r[1], r[2]};
    }
    std::vector<double> back(1);
    double residual = 0;
    codec.decode(params, back, {}, &residual);
    EXPECT_NEAR(back[0], 2.5, 0.02) << parameterization_name(p);
    EXPECT_NEAR(residual, 0.2, 0.01) << parameterization_name(p);
    for (double d : {-0.02, -0.005, 0.005, 0.02})
      EXPECT_GT(so3_log(axis_rotation(0, back[0] + d).transpose() * off).norm(), residual) << parameterization_name(p);
  }
}

// The projection onto a 1- or 2-DOF joint's family (what decode() produces) and its Jacobian,
// for parameter vectors off the family.
TEST(Parameterization, ProjectedRotationMatchesDecodeAndCentralDifferences) {
  std::mt19937 rng(43);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Parameterization p : kAngular) {
    for (const auto& axes : kAxisSets) {
      const JointRotationCodec codec(p, axes);
      for (int trial = 0; trial < 10; ++trial) {
        std::vector<double> a = random_angles(axes.size(), rng, 1.2);
        std::vector<double> params(static_cast<size_t>(codec.size()));
        codec.encode(a, params);
        for (double& x : params) x += 0.1 * u(rng);  // off the family, as a regression output
        const std::vector<double> reference = a;
        JointAngularJacobian J;
        const Eigen::Matrix3d r0 = codec.projected_rotation(params, reference, &J);
        std::vector<double> angles(axes.size());
        codec.decode(params, angles, reference);
        EXPECT_LT((r0 - euler_product(axes, angles)).norm(), 1e-12) << case_name(p, axes) << " trial " << trial;
        if (axes.size() == 3 || p == Parameterization::Euler || p == Parameterization::CosSin)
          EXPECT_LT((r0 - codec.rotation(params)).norm(), 1e-12) << case_name(p, axes) << ": no projection expected";
        const Eigen::VectorXd x0 = Eigen::Map<const Eigen::VectorXd>(params.data(), codec.size());
        auto f = [&](const Eigen::VectorXd& x) {
          return Eigen::VectorXd(so3_log(
              codec.projected_rotation(std::span<const double>(x.data(), static_cast<size_t>(x.size())), reference) *
              r0.transpose()));
        };
        EXPECT_TRUE(testing::jacobians_match(J, testing::numeric_jacobian(f, x0), 1e-7,
                                             case_name(p, axes) + " projected, trial " + std::to_string(trial)));
      }
    }
  }
}

TEST(Parameterization, RejectsWrongSpanSizes) {
  const JointRotationCodec codec(Parameterization::ExpMap, {0, 1});
  std::vector<double> params(3), angles(2);
  EXPECT_THROW(codec.encode(std::vector<double>{1.0}, params), InvalidArgument);
  EXPECT_THROW(codec.encode(angles, std::span<double>(params.data(), 2)), InvalidArgument);
  EXPECT_THROW(codec.rotation(std::vector<double>{1.0, 2.0}), InvalidArgument);
  EXPECT_THROW(codec.decode(params, std::span<double>(angles.data(), 1)), InvalidArgument);
}

TEST(Parameterization, HeadingFrameRemovesYawOnly) {
  for (const Eigen::Vector3d& up : {Eigen::Vector3d::UnitY().eval(), Eigen::Vector3d::UnitZ().eval()}) {
    const int up_axis = up.y() != 0 ? 1 : 2;
    const Eigen::Vector3d h = Eigen::Vector3d::Unit((up_axis + 1) % 3);  // reference horizontal axis
    EXPECT_LT((heading_R_world(Eigen::Matrix3d::Identity(), up) - Eigen::Matrix3d::Identity()).norm(), 1e-15);
    for (double yaw : {0.3, -2.0, 3.1}) {
      const Eigen::Matrix3d yaw_only = axis_rotation(up_axis, yaw);
      EXPECT_LT((heading_R_world(yaw_only, up) * yaw_only - Eigen::Matrix3d::Identity()).norm(), 1e-12)
          << "yaw " << yaw;
      // Tilt about the (rotated) h axis after the yaw: heading removes the yaw, keeps the tilt.
      const Eigen::Matrix3d tilted = yaw_only * so3_exp(0.4 * h.cross(up));
      const Eigen::Matrix3d rest = heading_R_world(tilted, up) * tilted;
      Eigen::Vector3d f = rest * h;
      f -= f.dot(up) * up;
      EXPECT_LT(f.normalized().cross(h).norm(), 1e-12) << "yaw " << yaw;
      EXPECT_GT(f.dot(h), 0.0);
    }
  }
  // Root's reference axis pointing straight up: falls back to the other horizontal axis.
  const Eigen::Matrix3d pitched = axis_rotation(0, -kPi / 2) * axis_rotation(2, 0.0);  // +Z -> +Y
  const Eigen::Matrix3d h = heading_R_world(axis_rotation(1, 0.7) * pitched, Eigen::Vector3d::UnitY());
  EXPECT_LT((h * axis_rotation(1, 0.7) - Eigen::Matrix3d::Identity()).norm(), 1e-9);
}

}  // namespace
}  // namespace priortrack
