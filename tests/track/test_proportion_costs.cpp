// The observation cost with a proportion block (tracker_costs.h) against central differences,
// and the proportion batch (proportion_fit.h) recovering known bone-length factors from exact
// projections of a rescaled body.
#include <gtest/gtest.h>

#include <random>

#include "../../src/track/proportion_fit.h"
#include "priortrack/track/body_model.h"
#include "priortrack/track/focal_scale_cost.h"
#include "priortrack/track/joint_observation_cost.h"
#include "priortrack/body/rotation.h"
#include "priortrack/io/asf_amc.h"
#include "support/cost_jacobians.h"
#include "support/test_support.h"
#include "track_fixture.h"

namespace priortrack {
namespace {

using testing::random_vector;

struct Body {
  Skeleton skeleton;
  std::unique_ptr<PoseLayout> layout;
  Eigen::VectorXd template_dofs;
  PinholeCamera camera;
};

Body make_body() {
  Body b;
  const auto asf = testing::data_file("cmu/07/07.asf");
  b.skeleton = read_asf(asf ? *asf : testing::fixture("asf/tiny.asf"));
  PoseLayoutOptions lo;
  lo.parameterization = Parameterization::ExpMap;
  b.layout = std::make_unique<PoseLayout>(b.skeleton, lo);
  b.template_dofs = Eigen::VectorXd::Zero(b.skeleton.num_dofs());
  b.camera.camera_t_world = Eigen::Vector3d(0, 0, 5000);
  b.camera.fx = b.camera.fy = 800;
  return b;
}

TEST(ProportionCosts, ObservationJacobianWithProportions) {
  Body b = make_body();
  costs::BodyModel body(*b.layout, b.template_dofs, b.camera, nullptr);
  std::vector<int> joints;
  for (int j = 0; j < b.skeleton.num_joints(); j += 2) joints.push_back(j);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Matrix3d Q = so3_exp(random_vector(3, rng, 1.0));
    costs::FrameKinematics kin(body, joints, &Q);
    const Eigen::VectorXd z = random_vector(3, rng, 300), phi = random_vector(3, rng, 0.3);
    const Eigen::VectorXd y = random_vector(b.layout->size(), rng, 0.3);
    const Eigen::VectorXd l = random_vector(costs::kNumProportionParams, rng, 0.1);
    for (int k = 0; k < static_cast<int>(joints.size()); k += 3) {
      costs::JointObservationCost cost(&kin, k, Eigen::Vector2d(300, 200), 0.7, true);
      EXPECT_COST_JACOBIANS(cost, {z, phi, y, l}, 1e-6) << "proportions trial " + std::to_string(trial) + " joint " +
                                                                 std::to_string(k);
    }
  }
}

TEST(ProportionCosts, ObservationJacobianWithKeypointOffsets) {
  Body b = make_body();
  costs::BodyModel body(*b.layout, b.template_dofs, b.camera, nullptr);
  for (int j = 1; j < b.skeleton.num_joints(); j += 4) body.offset_joints.push_back(j);
  ASSERT_EQ(body.calibration_size(), costs::kNumProportionParams + 3 * static_cast<int>(body.offset_joints.size()));
  std::vector<int> joints;
  for (int j = 0; j < b.skeleton.num_joints(); j += 2) joints.push_back(j);
  std::mt19937 rng(9);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Matrix3d Q = so3_exp(random_vector(3, rng, 1.0));
    costs::FrameKinematics kin(body, joints, &Q);
    const Eigen::VectorXd z = random_vector(3, rng, 300), phi = random_vector(3, rng, 0.3);
    const Eigen::VectorXd y = random_vector(b.layout->size(), rng, 0.3);
    Eigen::VectorXd l = random_vector(body.calibration_size(), rng, 0.1);
    l.tail(body.calibration_size() - costs::kNumProportionParams) *= 300.0;  // offsets of ~30 mm
    for (int k = 0; k < static_cast<int>(joints.size()); k += 3) {
      costs::JointObservationCost cost(&kin, k, Eigen::Vector2d(300, 200), 0.7, true);
      EXPECT_COST_JACOBIANS(cost, {z, phi, y, l}, 1e-6) << "keypoint offsets trial " + std::to_string(trial) + " joint " +
                                                                 std::to_string(k);
    }
  }
}

TEST(ProportionCosts, FocalScaleIsTheScaledCameraWithExactJacobians) {
  Body b = make_body();
  costs::BodyModel body(*b.layout, b.template_dofs, b.camera, nullptr);
  std::vector<int> joints;
  for (int j = 0; j < b.skeleton.num_joints(); j += 3) joints.push_back(j);
  std::mt19937 rng(13);
  const Eigen::Vector2d m(310, 190);
  const double w = 0.7;
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Matrix3d Q = so3_exp(random_vector(3, rng, 1.0));
    costs::FrameKinematics kin(body, joints, &Q);
    const Eigen::VectorXd z = random_vector(3, rng, 300), phi = random_vector(3, rng, 0.3);
    const Eigen::VectorXd y = random_vector(b.layout->size(), rng, 0.3);
    const Eigen::VectorXd l = random_vector(costs::kNumProportionParams, rng, 0.1);
    const Eigen::VectorXd log_a = random_vector(1, rng, 0.3);
    for (int k = 0; k < static_cast<int>(joints.size()); k += 2) {
      const std::string name = "focal trial " + std::to_string(trial) + " joint " + std::to_string(k);
      costs::FocalScaleCost cost(std::make_unique<costs::JointObservationCost>(&kin, k, m, w, true, &b.camera), w,
                                 Eigen::Vector2d(b.camera.cx, b.camera.cy), m);
      EXPECT_COST_JACOBIANS(cost, {z, phi, y, l, log_a}, 1e-6) << name;
      // Its residual is the plain cost's with the camera's focal lengths scaled by a.
      PinholeCamera scaled = b.camera;
      scaled.fx *= std::exp(log_a[0]);
      scaled.fy *= std::exp(log_a[0]);
      costs::JointObservationCost direct(&kin, k, m, w, true, &scaled);
      const double* p[] = {z.data(), phi.data(), y.data(), l.data(), log_a.data()};
      double r[2], rd[2];
      ASSERT_TRUE(cost.Evaluate(p, r, nullptr)) << name;
      ASSERT_TRUE(direct.Evaluate(p, rd, nullptr)) << name;
      EXPECT_NEAR(r[0], rd[0], 1e-9 * (1 + std::abs(rd[0]))) << name;
      EXPECT_NEAR(r[1], rd[1], 1e-9 * (1 + std::abs(rd[1]))) << name;
    }
  }
}

TEST(ProportionCosts, ZeroLogProportionsAreTheSkeleton) {
  Body b = make_body();
  costs::BodyModel body(*b.layout, b.template_dofs, b.camera, nullptr);
  std::vector<int> joints(static_cast<size_t>(b.skeleton.num_joints()));
  for (int j = 0; j < b.skeleton.num_joints(); ++j) joints[static_cast<size_t>(j)] = j;
  const Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();
  costs::FrameKinematics a(body, joints, &Q), c(body, joints, &Q);
  std::mt19937 rng(2);
  const Eigen::VectorXd z = random_vector(3, rng, 300), phi = random_vector(3, rng, 0.3);
  const Eigen::VectorXd y = random_vector(b.layout->size(), rng, 0.3);
  const double l0[costs::kNumProportionParams] = {};
  ASSERT_TRUE(a.update(z.data(), phi.data(), y.data(), false));
  ASSERT_TRUE(c.update(z.data(), phi.data(), y.data(), false, l0));
  EXPECT_LT((a.positions() - c.positions()).cwiseAbs().maxCoeff(), 1e-9);
  // And a rescaled skeleton equals the same log factors.
  BodyProportions p;
  p.scale = std::exp(0.05);
  p.factor[static_cast<size_t>(BodySegment::Thigh)] = std::exp(-0.1);
  double l[costs::kNumProportionParams] = {};
  l[0] = 0.05;
  l[1 + static_cast<int>(BodySegment::Thigh)] = -0.1;
  const PoseLayout scaled = b.layout->with_skeleton(apply_proportions(b.skeleton, p));
  costs::BodyModel scaled_body(scaled, b.template_dofs, b.camera, nullptr);
  costs::FrameKinematics s(scaled_body, joints, &Q);
  ASSERT_TRUE(s.update(z.data(), phi.data(), y.data(), false));
  ASSERT_TRUE(c.update(z.data(), phi.data(), y.data(), false, l));
  EXPECT_LT((s.positions() - c.positions()).cwiseAbs().maxCoeff(), 1e-9) << "log factors vs apply_proportions";
}

TEST(ProportionCosts, KinematicsCacheMatchesAFreshEvaluation) {
  // FrameKinematics keeps the decoded pose while only the root moves, and reuses a values pass
  // when a Jacobian pass follows at the same point: every step of a mixed sequence of updates
  // gives what a fresh object computes, with and without proportions and offsets.
  Body b = make_body();
  costs::BodyModel body(*b.layout, b.template_dofs, b.camera, nullptr);
  for (int j = 1; j < b.skeleton.num_joints(); j += 4) body.offset_joints.push_back(j);
  std::vector<int> joints;
  for (int j = 0; j < b.skeleton.num_joints(); j += 2) joints.push_back(j);
  std::mt19937 rng(21);
  Eigen::Matrix3d Q = so3_exp(random_vector(3, rng, 1.0));
  const Eigen::VectorXd z1 = random_vector(3, rng, 300), z2 = random_vector(3, rng, 300);
  const Eigen::VectorXd p1 = random_vector(3, rng, 0.3), p2 = random_vector(3, rng, 0.3);
  const Eigen::VectorXd y1 = random_vector(b.layout->size(), rng, 0.3), y2 = random_vector(b.layout->size(), rng, 0.3);
  Eigen::VectorXd l1 = random_vector(body.calibration_size(), rng, 0.1), l2 = l1;
  l2[0] += 0.05;
  struct Step {
    const Eigen::VectorXd *z, *phi, *y, *l;
    bool jacobian;
    const char* name;
  };
  const std::vector<Step> steps = {
      {&z1, &p1, &y1, nullptr, false, "values"},           {&z1, &p1, &y1, nullptr, true, "jacobian at the same point"},
      {&z2, &p2, &y1, nullptr, true, "root moved"},         {&z2, &p2, &y1, nullptr, false, "values again"},
      {&z1, &p2, &y2, nullptr, false, "pose moved"},        {&z2, &p1, &y2, nullptr, true, "root moved, jacobian"},
      {&z2, &p1, &y2, &l1, false, "proportions"},           {&z1, &p1, &y2, &l1, true, "proportions, root moved, jacobian"},
      {&z1, &p1, &y2, &l2, true, "proportions changed"},    {&z1, &p2, &y2, nullptr, true, "proportions dropped"}};
  costs::FrameKinematics kin(body, joints, &Q);
  for (size_t i = 0; i < steps.size(); ++i) {
    const Step& st = steps[i];
    if (i == 5) Q = so3_exp(random_vector(3, rng, 1.0)) * Q;  // the reference rotation moves too (recentre)
    const double* l = st.l ? st.l->data() : nullptr;
    ASSERT_TRUE(kin.update(st.z->data(), st.phi->data(), st.y->data(), st.jacobian, l)) << st.name;
    costs::FrameKinematics fresh(body, joints, &Q);
    ASSERT_TRUE(fresh.update(st.z->data(), st.phi->data(), st.y->data(), st.jacobian, l)) << st.name;
    EXPECT_LE((kin.positions() - fresh.positions()).cwiseAbs().maxCoeff(), 1e-12) << st.name;
    if (st.jacobian) {
      EXPECT_LE((kin.J_pose() - fresh.J_pose()).cwiseAbs().maxCoeff(), 1e-12) << st.name;
      for (int k = 0; k < static_cast<int>(joints.size()); ++k)
        EXPECT_LE((kin.J_phi(k) - fresh.J_phi(k)).cwiseAbs().maxCoeff(), 1e-12) << st.name << " joint " << k;
      if (l) EXPECT_LE((kin.J_proportions() - fresh.J_proportions()).cwiseAbs().maxCoeff(), 1e-12) << st.name;
    }
  }
}

}  // namespace
}  // namespace priortrack
