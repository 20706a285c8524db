// The correspondence term (src/track/flow_cost.h, track/flow_matching.h): its Jacobian
// through the shared checker (EXPECT_COST_JACOBIANS) in Full and MeanPose mode, the matcher on a
// textured body moved between two frames (the correspondences it returns are where the surface
// points really went), and the frames' checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "priortrack/track/body_model.h"
#include "priortrack/track/flow_cost.h"
#include "priortrack/track/flow_matching.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "priortrack/track/frames.h"
#include "support/cost_jacobians.h"
#include "support/volume_images.h"
#include "track_fixture.h"

namespace priortrack {
namespace {

using testing::random_vector;
using testing::textured_image;

using testing::make_volume_fixture;
using testing::VolumeFixture;
using testing::posed_volume_at;

/// Correspondences from pose a to pose b with measurements placed where the points really go at
/// pose b (plus `noise` px), as the matcher would report them without error.
std::vector<costs::FlowPoint> true_points(costs::FrameKinematics& kin, const VolumeFixture& f, const Eigen::VectorXd& z_a,
                                           const Eigen::VectorXd& phi_a, const Eigen::VectorXd& pose_a,
                                           const Eigen::VectorXd& z_b, const Eigen::VectorXd& phi_b,
                                           const Eigen::VectorXd& pose_b, int stride, double noise, std::mt19937& rng) {
  const PosedVolume a = posed_volume_at(kin, f.volume, z_a, phi_a, pose_a);
  const VolumeImage im = project_volume(a, f.camera);
  const PosedVolume b = posed_volume_at(kin, f.volume, z_b, phi_b, pose_b);
  std::normal_distribution<double> g(0.0, noise);
  std::vector<costs::FlowPoint> out;
  int k = 0;
  for (int v = 0; v < im.height; ++v)
    for (int u = 0; u < im.width; ++u) {
      if (im.metaball(v, u) < 0 || (++k % stride) != 0) continue;
      const double depth = im.depth(v, u);
      const Eigen::Vector3d c((u + 0.5 - f.camera.cx) / f.camera.fx * depth, (v + 0.5 - f.camera.cy) / f.camera.fy * depth,
                              depth);
      const Eigen::Vector3d w = f.camera.camera_R_world.transpose() * (c - f.camera.camera_t_world);
      costs::FlowPoint p;
      p.joint = a.metaballs[static_cast<size_t>(im.metaball(v, u))].joint;
      p.joint_p_point = a.world_T_joint[static_cast<size_t>(p.joint)].inverse() * w;
      p.measurement = f.camera.project(b.world_T_joint[static_cast<size_t>(p.joint)] * p.joint_p_point) +
                      Eigen::Vector2d(g(rng), g(rng));
      out.push_back(p);
    }
  return out;
}

TEST(FlowCost, JacobiansFullModeSeveralFrames) {
  VolumeFixture f = make_volume_fixture();
  costs::BodyModel body(*f.layout, f.template_dofs, f.camera, nullptr);
  std::mt19937 rng(31);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Matrix3d Q = so3_exp(random_vector(3, rng, 1.0));
    costs::FrameKinematics kin(body, costs::volume_joints(f.volume), &Q);
    const Eigen::VectorXd z = random_vector(3, rng, 200), phi = random_vector(3, rng, 0.3);
    const Eigen::VectorXd y = f.pose->pose_mean() + random_vector(f.layout->size(), rng, 0.2);
    // Points of a nearby pose: residuals from small (inside the quadratic part of the loss) to
    // large (robustified).
    const Eigen::VectorXd y0 = y + random_vector(f.layout->size(), rng, 0.05);
    const Eigen::VectorXd z0 = z + random_vector(3, rng, 30);
    auto points = true_points(kin, f, z0, phi, y0, z, phi, y, 211, 3.0, rng);
    ASSERT_GT(points.size(), 20u) << "trial " << trial;
    // Some measurements far off (outliers the Cauchy loss damps).
    for (size_t i = 0; i < points.size(); i += 7) points[i].measurement += Eigen::Vector2d(25, -15);
    costs::FlowCostOptions fo;
    fo.weight = 3.0;
    fo.sigma_px = 2.0;
    costs::FlowCost cost(&kin, &f.camera, points, fo);
    Eigen::VectorXd r(cost.num_residuals());
    const double* p[] = {z0.data(), phi.data(), y0.data()};
    ASSERT_TRUE(cost.Evaluate(p, r.data(), nullptr));
    EXPECT_GT(r.norm(), 0.1) << "trial " << trial << ": the term must not be trivially zero where it is checked";
    EXPECT_COST_JACOBIANS(cost, {z0, phi, y0}, 1e-5) << "flow trial " << trial;
    EXPECT_COST_JACOBIANS(cost, {z, phi, y}, 1e-5) << "flow trial " << trial << " at the noisy optimum";
  }
}

TEST(FlowCost, JacobiansMeanPoseMode) {
  VolumeFixture f = make_volume_fixture();
  costs::BodyModel body(*f.layout, f.template_dofs, f.camera, f.pose.get());
  std::mt19937 rng(32);
  const Eigen::Matrix3d Q = so3_exp(random_vector(3, rng, 1.0));
  costs::FrameKinematics kin(body, costs::volume_joints(f.volume), &Q);
  const Eigen::VectorXd z = random_vector(3, rng, 200), phi = random_vector(3, rng, 0.3);
  const Eigen::VectorXd x = f.pose->latent_positions().row(4).transpose() + random_vector(3, rng, 0.3);
  const Eigen::VectorXd x2 = f.pose->latent_positions().row(9).transpose();
  auto points = true_points(kin, f, z, phi, x2, z + random_vector(3, rng, 20), phi, x, 301, 1.0, rng);
  ASSERT_GT(points.size(), 10u);
  costs::FlowCost cost(&kin, &f.camera, points, {});
  EXPECT_COST_JACOBIANS(cost, {z, phi, x}, 1e-5) << "flow mean-pose";
}

TEST(FlowCost, ValueIsTheWeightedMeanCauchyLoss) {
  VolumeFixture f = make_volume_fixture();
  costs::BodyModel body(*f.layout, f.template_dofs, f.camera, nullptr);
  const Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();
  costs::FrameKinematics kin(body, costs::volume_joints(f.volume), &Q);
  std::mt19937 rng(33);
  const Eigen::VectorXd z = Eigen::Vector3d::Zero(), phi = Eigen::Vector3d::Zero(), y = f.pose->pose_mean();
  auto points = true_points(kin, f, z, phi, y, z, phi, y, 97, 0.0, rng);
  ASSERT_GT(points.size(), 20u);
  costs::FlowCostOptions fo;
  fo.weight = 10.0;
  fo.sigma_px = 2.0;
  {
    costs::FlowCost cost(&kin, &f.camera, points, fo);
    Eigen::VectorXd r(cost.num_residuals());
    const double* p[] = {z.data(), phi.data(), y.data()};
    ASSERT_TRUE(cost.Evaluate(p, r.data(), nullptr));
    EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-6) << "at the pose the points came from, every residual is zero";
  }
  // Every measurement 2 sigma off: cost = w rho(2) / 2 = w ln(1 + 4) / 2 whatever the count.
  for (auto& p : points) p.measurement += Eigen::Vector2d(3.2, 2.4);  // |e| = 4 px = 2 sigma
  costs::FlowCost cost(&kin, &f.camera, points, fo);
  Eigen::VectorXd r(cost.num_residuals());
  const double* p[] = {z.data(), phi.data(), y.data()};
  ASSERT_TRUE(cost.Evaluate(p, r.data(), nullptr));
  EXPECT_NEAR(0.5 * r.squaredNorm(), 0.5 * fo.weight * std::log(5.0), 1e-9);
}

TEST(FlowMatching, FindsWhereTheSurfacePointsWent) {
  VolumeFixture f = make_volume_fixture();
  f.camera.fx = f.camera.fy = 1200;  // the body about 400 px tall: textured limbs several px wide
  costs::BodyModel body(*f.layout, f.template_dofs, f.camera, nullptr);
  const Eigen::Matrix3d Q = so3_exp(Eigen::Vector3d(0, 0.4, 0));
  costs::FrameKinematics kin(body, costs::volume_joints(f.volume), &Q);
  std::mt19937 rng(34);
  const Eigen::VectorXd z_a = Eigen::Vector3d(0, 0, 0), phi = Eigen::Vector3d::Zero();
  const Eigen::VectorXd y_a = f.pose->pose_mean();
  // Frame t+1: moved 25 mm sideways (~8 px), turned slightly, the pose changed a little.
  const Eigen::VectorXd z_b = Eigen::Vector3d(25, -6, 10), phi_b = Eigen::Vector3d(0, 0.03, 0.01);
  const Eigen::VectorXd y_b = y_a + random_vector(f.layout->size(), rng, 0.02);
  const PosedVolume a = posed_volume_at(kin, f.volume, z_a, phi, y_a);
  const PosedVolume b = posed_volume_at(kin, f.volume, z_b, phi_b, y_b);
  const GreyImage from = textured_image(a, f.camera), to = textured_image(b, f.camera);
  detail::FlowMatchOptions mo;
  mo.max_points = 150;
  const detail::FlowMatches m = detail::match_flow_points(a, f.camera, from, to, mo);
  ASSERT_GT(m.sampled, 50) << "corners on the textured body";
  ASSERT_GT(m.points.size(), 0.5 * m.sampled) << "most survive the forward-backward check";
  std::vector<double> errors, start_errors, moves;
  for (size_t i = 0; i < m.points.size(); ++i) {
    const costs::FlowPoint& p = m.points[i];
    moves.push_back((p.measurement - m.from_px[i]).norm());
    // The back-projected point lies where it was seen in frame t ...
    start_errors.push_back((f.camera.project(a.world_T_joint[static_cast<size_t>(p.joint)] * p.joint_p_point) - m.from_px[i]).norm());
    // ... and the measurement is where that surface point is in frame t+1.
    errors.push_back((f.camera.project(b.world_T_joint[static_cast<size_t>(p.joint)] * p.joint_p_point) - p.measurement).norm());
  }
  std::sort(errors.begin(), errors.end());
  std::sort(moves.begin(), moves.end());
  // The test's power: the points moved several pixels, many times the error allowed below.
  EXPECT_GT(moves[moves.size() / 2], 4.0) << "median image motion, px";
  EXPECT_LT(*std::max_element(start_errors.begin(), start_errors.end()), 1e-3);
  EXPECT_LT(errors[errors.size() / 2], 0.5) << "median correspondence error, px";
  EXPECT_LT(errors[errors.size() * 9 / 10], 2.0) << "90th percentile, px";
  // The term is then smallest at frame t+1's true pose: the flow carries the motion.
  costs::FlowCost cost(&kin, &f.camera, m.points, {});
  Eigen::VectorXd r(cost.num_residuals());
  const double* at_b[] = {z_b.data(), phi_b.data(), y_b.data()};
  const double* at_a[] = {z_a.data(), phi.data(), y_a.data()};
  ASSERT_TRUE(cost.Evaluate(at_b, r.data(), nullptr));
  const double cost_b = r.squaredNorm();
  ASSERT_TRUE(cost.Evaluate(at_a, r.data(), nullptr));
  EXPECT_LT(cost_b, 0.2 * r.squaredNorm()) << "the cost at frame t+1's pose against frame t's";
}

TEST(FlowMatching, AutomaticWindowIsAPartRadiusWhereTheBodyStands) {
  // lk_window_px = 0: the median smallest metaball radius times f over the median depth of the
  // metaball centres, odd, in [5, 21]; a given window is used as given.
  VolumeFixture f = make_volume_fixture();
  costs::BodyModel body(*f.layout, f.template_dofs, f.camera, nullptr);
  const Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();
  costs::FrameKinematics kin(body, costs::volume_joints(f.volume), &Q);
  const Eigen::VectorXd z = Eigen::Vector3d(0, 0, 0), phi = Eigen::Vector3d::Zero();
  const PosedVolume posed = posed_volume_at(kin, f.volume, z, phi, f.pose->pose_mean());
  std::vector<double> radii, depths;
  for (const PosedMetaball& m : posed.metaballs) {
    radii.push_back(m.radii.minCoeff());
    depths.push_back(f.camera.to_camera(m.center).z());
  }
  std::sort(radii.begin(), radii.end());
  std::sort(depths.begin(), depths.end());
  detail::FlowMatchOptions automatic;
  ASSERT_EQ(automatic.lk_window_px, 0) << "automatic by default";
  for (const double focal : {150.0, 600.0, 1200.0, 2400.0, 20000.0}) {
    PinholeCamera cam = f.camera;
    cam.fx = cam.fy = focal;
    const double px = focal * radii[radii.size() / 2] / depths[depths.size() / 2];
    const int w = detail::flow_window_px(posed, cam, automatic);
    EXPECT_EQ(w % 2, 1) << "focal " << focal;
    EXPECT_GE(w, detail::kMinAutoWindowPx) << "focal " << focal;
    EXPECT_LE(w, detail::kMaxAutoWindowPx) << "focal " << focal;
    if (px > detail::kMinAutoWindowPx + 1 && px < detail::kMaxAutoWindowPx - 1)
      EXPECT_LE(std::abs(w - px), 1.0) << "focal " << focal << ": " << px << " px";
    if (px < detail::kMinAutoWindowPx) EXPECT_EQ(w, detail::kMinAutoWindowPx) << "focal " << focal;
    if (px > detail::kMaxAutoWindowPx) EXPECT_EQ(w, detail::kMaxAutoWindowPx) << "focal " << focal;
  }
  PinholeCamera near = f.camera, far = f.camera;
  near.fx = near.fy = far.fx = far.fy = 2400.0;
  far.camera_t_world.z() += depths[depths.size() / 2];  // twice as far: about half the window
  EXPECT_LT(detail::flow_window_px(posed, far, automatic), detail::flow_window_px(posed, near, automatic));
  detail::FlowMatchOptions given;
  given.lk_window_px = 9;
  EXPECT_EQ(detail::flow_window_px(posed, f.camera, given), 9);
}

TEST(FlowMatching, NoBodyInViewNoPoints) {
  VolumeFixture f = make_volume_fixture();
  costs::BodyModel body(*f.layout, f.template_dofs, f.camera, nullptr);
  const Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();
  costs::FrameKinematics kin(body, costs::volume_joints(f.volume), &Q);
  const Eigen::VectorXd z = Eigen::Vector3d(0, 0, 9000), phi = Eigen::Vector3d::Zero();  // behind the camera
  const PosedVolume a = posed_volume_at(kin, f.volume, z, phi, f.pose->pose_mean());
  GreyImage g;
  g.width = f.camera.width;
  g.height = f.camera.height;
  g.pixels.assign(static_cast<size_t>(g.width) * static_cast<size_t>(g.height), 100);
  const detail::FlowMatches m = detail::match_flow_points(a, f.camera, g, g, {});
  EXPECT_EQ(m.points.size(), 0u);
}

TEST(GreyFrames, Checks) {
  ObservationSequence obs;
  obs.source = "view.obs.json";
  obs.camera.width = 64;
  obs.camera.height = 48;
  obs.u = obs.v = obs.confidence = Eigen::MatrixXd::Zero(3, 0);
  GreyFrames frames;
  frames.source = "clip.mp4";
  GreyImage g;
  g.width = 64;
  g.height = 48;
  g.pixels.assign(64 * 48, 0);
  frames.frames.assign(4, g);
  EXPECT_NO_THROW(check_grey_frames(frames, obs)) << "more frames than observations are allowed";
  frames.frames.resize(2);
  try {
    check_grey_frames(frames, obs);
    ADD_FAILURE() << "too few frames not detected";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("clip.mp4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("view.obs.json"), std::string::npos) << e.what();
  }
  frames.frames.assign(3, g);
  obs.camera.width = 640;
  try {
    check_grey_frames(frames, obs);
    ADD_FAILURE() << "size mismatch not detected";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("clip.mp4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("64x48"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace priortrack
