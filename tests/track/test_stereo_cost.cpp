// The stereo term (src/track/stereo_cost.h, thesis eq. 4.14): its Jacobian through the shared
// checker (EXPECT_COST_JACOBIANS) at random poses, the value's meaning (zero on the skin, a
// constant with no pull far away), the point gating, and the clouds file (PLY) reader's errors.
#include <gtest/gtest.h>

#include <random>

#include "priortrack/track/body_model.h"
#include "priortrack/track/stereo_cost.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "priortrack/track/stereo_clouds.h"
#include "support/cost_jacobians.h"
#include "support/test_support.h"
#include "track_fixture.h"

namespace priortrack {
namespace {

using testing::random_vector;

using testing::make_volume_fixture;
using testing::VolumeFixture;
using testing::posed_volume_at;

/// Surface points of the body at (z, phi, pose): the first intersection of rays through every
/// `stride`-th silhouette pixel, moved by `offset_mm` along the ray (positive = behind the skin).
std::vector<Eigen::Vector3d> surface_points(costs::FrameKinematics& kin, const BodyVolume& volume,
                                            const PinholeCamera& cam, const Eigen::VectorXd& z, const Eigen::VectorXd& phi,
                                            const Eigen::VectorXd& pose, int stride, double offset_mm) {
  const PosedVolume posed = posed_volume_at(kin, volume, z, phi, pose);
  const VolumeImage im = project_volume(posed, cam);
  const Eigen::Vector3d o = cam.center_world();
  std::vector<Eigen::Vector3d> out;
  int k = 0;
  for (int v = 0; v < im.height; ++v)
    for (int u = 0; u < im.width; ++u) {
      if (!im.foreground(u, v) || (++k % stride) != 0) continue;
      const Eigen::Vector3d d =
          (cam.camera_R_world.transpose() * Eigen::Vector3d((u + 0.5 - cam.cx) / cam.fx, (v + 0.5 - cam.cy) / cam.fy, 1.0))
              .normalized();
      const auto hit = posed.intersect(o, d);
      if (hit) out.push_back(o + (hit->first + offset_mm) * d);
    }
  return out;
}

TEST(StereoCost, JacobiansAtRandomPoses) {
  VolumeFixture f = make_volume_fixture();
  costs::BodyModel body(*f.layout, f.template_dofs, f.camera, nullptr);
  std::mt19937 rng(31);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Matrix3d Q = so3_exp(random_vector(3, rng, 1.0));
    costs::FrameKinematics kin(body, costs::volume_joints(f.volume), &Q);
    const Eigen::VectorXd z = random_vector(3, rng, 200), phi = random_vector(3, rng, 0.3);
    const Eigen::VectorXd y = f.pose->pose_mean() + random_vector(f.layout->size(), rng, 0.2);
    // Points of another pose: some inside this body, some just outside, some far.
    const Eigen::VectorXd y2 = f.pose->pose_mean() + random_vector(f.layout->size(), rng, 0.3);
    auto pts = surface_points(kin, f.volume, f.camera, z + random_vector(3, rng, 30), phi, y2, 53, 5.0);
    ASSERT_GT(pts.size(), 20u) << "trial " << trial;
    costs::StereoCostOptions so;
    so.weight = 5.0;
    const BodyVolume a1 = costs::stereo_volume(f.volume, 1.0);  // the trackers' default sharpness
    costs::StereoCost cost(&kin, &a1, pts, so);
    Eigen::VectorXd r(cost.num_residuals());
    const double* p[] = {z.data(), phi.data(), y.data()};
    ASSERT_TRUE(cost.Evaluate(p, r.data(), nullptr));
    EXPECT_GT(r.squaredNorm(), 1e-4) << "trial " << trial << ": the term should not vanish at another pose";
    EXPECT_COST_JACOBIANS(cost, {z, phi, y}, 1e-5) << "stereo trial " << trial;
  }
}

TEST(StereoCost, JacobiansMeanPoseMode) {
  VolumeFixture f = make_volume_fixture();
  costs::BodyModel body(*f.layout, f.template_dofs, f.camera, f.pose.get());
  std::mt19937 rng(32);
  const Eigen::Matrix3d Q = so3_exp(random_vector(3, rng, 1.0));
  costs::FrameKinematics kin(body, costs::volume_joints(f.volume), &Q);
  const Eigen::VectorXd z = random_vector(3, rng, 200), phi = random_vector(3, rng, 0.3);
  const Eigen::VectorXd x = f.pose->latent_positions().row(4).transpose() + random_vector(3, rng, 0.3);
  const Eigen::VectorXd x2 = f.pose->latent_positions().row(9).transpose();
  auto pts = surface_points(kin, f.volume, f.camera, z + random_vector(3, rng, 30), phi, x2, 61, 0.0);
  const BodyVolume a1 = costs::stereo_volume(f.volume, 1.0);
  costs::StereoCost cost(&kin, &a1, pts, {});
  EXPECT_COST_JACOBIANS(cost, {z, phi, x}, 1e-5) << "stereo mean-pose";
}

TEST(StereoCost, ZeroOnTheSkinConstantFarAway) {
  VolumeFixture f = make_volume_fixture();
  costs::BodyModel body(*f.layout, f.template_dofs, f.camera, nullptr);
  const Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();
  costs::FrameKinematics kin(body, costs::volume_joints(f.volume), &Q);
  const Eigen::VectorXd z = Eigen::Vector3d::Zero(), phi = Eigen::Vector3d::Zero(), y = f.pose->pose_mean();
  // Points on the union of ellipsoids lie on the skin except in the blends, where the field of
  // two metaballs adds.
  auto pts = surface_points(kin, f.volume, f.camera, z, phi, y, 11, 0.0);
  ASSERT_GT(pts.size(), 50u);
  // The volume's own a = 4, whose skin is nearly the union of the ellipsoids.
  costs::StereoCost cost(&kin, &f.volume, pts, {});
  Eigen::VectorXd r(cost.num_residuals());
  const double* p[] = {z.data(), phi.data(), y.data()};
  ASSERT_TRUE(cost.Evaluate(p, r.data(), nullptr));
  // The default a = 1 blends the metaballs of a part more: its skin lies outside the union, so
  // the union's surface points are inside it (residual >= 0), but for those attached to a
  // neighbouring part at a junction (eq. 4.13; 17% of them here).
  {
    const BodyVolume a1 = costs::stereo_volume(f.volume, 1.0);
    costs::StereoCost wide(&kin, &a1, pts, {});
    Eigen::VectorXd rw(wide.num_residuals());
    ASSERT_TRUE(wide.Evaluate(p, rw.data(), nullptr));
    const double inside = static_cast<double>((rw.array() > -1e-9).count()) / static_cast<double>(rw.size());
    EXPECT_GT(inside, 0.75) << "share (0.83 when written) of the union's surface points inside the a = 1 skin";
  }
  std::vector<double> a(r.data(), r.data() + r.size());
  for (double& v : a) v = std::abs(v);
  std::nth_element(a.begin(), a.begin() + static_cast<long>(a.size() / 2), a.end());
  // psi(e / sigma) = |r| sqrt(N / w): below 0.1 for the median point, i.e. e within 5% of the
  // level (the blends of a part's metaballs add a little field on the union's surface).
  EXPECT_LT(a[a.size() / 2] * std::sqrt(static_cast<double>(pts.size())), 0.1) << "median psi of skin points";
  // Moved sideways by 60 mm the points leave the skin and the cost grows.
  const Eigen::VectorXd z2 = Eigen::Vector3d(60, 0, 0);
  const double* p2[] = {z2.data(), phi.data(), y.data()};
  Eigen::VectorXd r2(cost.num_residuals());
  ASSERT_TRUE(cost.Evaluate(p2, r2.data(), nullptr));
  EXPECT_GT(r2.squaredNorm(), r.squaredNorm() + 1e-3);
  // A point 3 m from the body costs a constant and has no gradient (an outlier pulls nothing).
  std::vector<Eigen::Vector3d> far{Eigen::Vector3d(3000, 0, 0)};
  costs::StereoCost outlier(&kin, &f.volume, far, {});
  double rf = 0;
  std::vector<double> Jz(3), Jphi(3), Jy(static_cast<size_t>(f.layout->size()));
  double* J[] = {Jz.data(), Jphi.data(), Jy.data()};
  ASSERT_TRUE(outlier.Evaluate(p, &rf, J));
  EXPECT_LT(rf, 0.0);
  for (double v : Jz) EXPECT_NEAR(v, 0.0, 1e-12);
  for (double v : Jy) EXPECT_NEAR(v, 0.0, 1e-12);
}

TEST(StereoCost, GatingAndOrderAreDeterministic) {
  StereoSequence a, b;
  a.frames.resize(2);
  b.frames.resize(2);
  for (int i = 0; i < 50; ++i) a.frames[1].points.emplace_back(10.0 * i, 0, 0);
  for (int i = 0; i < 50; ++i) b.frames[1].points.emplace_back(0, 10.0 * i, 0);
  const std::vector<StereoSequence> clouds{a, b};
  const auto s1 = costs::shuffled_stereo_points(clouds, {0, 1}, 7);
  const auto s2 = costs::shuffled_stereo_points(clouds, {1}, 7);
  ASSERT_EQ(s1.size(), 2u);
  EXPECT_TRUE(s1[0].empty());
  ASSERT_EQ(s1[1].size(), 100u);
  EXPECT_EQ(s1[1], s2[0]) << "the order of a frame must not depend on the other frames";
  const auto g = costs::gated_stereo_points(s1[1], Eigen::Vector3d::Zero(), 100.0, 1000);
  EXPECT_EQ(g.size(), 22u) << "points within 100 mm: 11 on each axis (the origin is in both clouds)";
  for (const auto& p : g) EXPECT_LE(p.norm(), 100.0);
  EXPECT_EQ(costs::gated_stereo_points(s1[1], Eigen::Vector3d::Zero(), 1e6, 30).size(), 30u);
}

TEST(StereoClouds, PlyRoundTripAndForeignFiles) {
  StereoSequence s;
  s.frames.resize(3);
  s.frames[0].points = {Eigen::Vector3d(1.5, -2.25, 3000), Eigen::Vector3d(4, 5, 6)};
  s.frames[2].points = {Eigen::Vector3d(-7, 8, 9)};
  const StereoSequence r = parse_stereo_ply(format_stereo_ply(s), "mem.ply");
  ASSERT_EQ(r.num_frames(), 3) << "the declared frame count keeps the empty trailing frame";
  ASSERT_EQ(r.frames[0].points.size(), 2u);
  EXPECT_TRUE(r.frames[1].points.empty());
  EXPECT_NEAR((r.frames[0].points[0] - s.frames[0].points[0]).norm(), 0.0, 1e-9);
  EXPECT_NEAR((r.frames[2].points[0] - s.frames[2].points[0]).norm(), 0.0, 1e-9);
  // Another writer's PLY: CRLF, colours, properties in another order, a face element after.
  const std::string foreign =
      "ply\r\nformat ascii 1.0\r\ncomment made elsewhere\r\nelement vertex 2\r\nproperty int frame\r\n"
      "property uchar red\r\nproperty double z\r\nproperty double y\r\nproperty double x\r\n"
      "element face 0\r\nproperty list uchar int vertex_indices\r\nend_header\r\n0 255 3 2 1\r\n4 0 30 20 10\r\n";
  const StereoSequence g = parse_stereo_ply(foreign, "other.ply");
  ASSERT_EQ(g.num_frames(), 5);
  EXPECT_NEAR((g.frames[0].points[0] - Eigen::Vector3d(1, 2, 3)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((g.frames[4].points[0] - Eigen::Vector3d(10, 20, 30)).norm(), 0.0, 1e-12);
}

TEST(StereoClouds, MalformedFilesNameFileAndLine) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n";
  struct Case {
    const char* name;
    std::string text;
    int line;
  };
  const std::vector<Case> cases = {
      {"not a PLY", "hello\n", 1},
      {"binary", "ply\nformat binary_little_endian 1.0\n", 2},
      {"no frame property", head + "end_header\n1 2 3\n4 5 6\n", 7},
      {"non-numeric", head + "property int frame\nend_header\n1 2 3 0\n1 x 3 0\n", 10},
      {"NaN", head + "property int frame\nend_header\nnan 2 3 0\n1 2 3 0\n", 9},
      {"negative frame", head + "property int frame\nend_header\n1 2 3 -1\n1 2 3 0\n", 9},
      {"fractional frame", head + "property int frame\nend_header\n1 2 3 0.5\n1 2 3 0\n", 9},
      {"truncated", head + "property int frame\nend_header\n1 2 3 0\n", 10},
      {"too few values", head + "property int frame\nend_header\n1 2 3\n1 2 3 0\n", 9},
      {"no end_header", head, 7},
  };
  for (const Case& c : cases) {
    try {
      parse_stereo_ply(c.text, "bad.ply");
      ADD_FAILURE() << c.name << ": no error";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.file(), "bad.ply") << c.name;
      EXPECT_EQ(e.line(), c.line) << c.name << ": " << e.what();
    }
  }
  EXPECT_THROW(read_stereo_clouds("/nonexistent/clouds.ply"), IoError);
}

TEST(StereoClouds, CheckAgainstTheView) {
  StereoSequence s;
  s.source = "c.ply";
  s.frames.resize(2);
  ObservationSequence obs;
  obs.source = "v.json";
  obs.u = obs.v = obs.confidence = Eigen::MatrixXd::Zero(2, 0);
  EXPECT_NO_THROW(check_stereo_clouds(s, obs));
  obs.u = obs.v = obs.confidence = Eigen::MatrixXd::Zero(3, 0);
  try {
    check_stereo_clouds(s, obs);
    ADD_FAILURE() << "frame count mismatch not detected";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("c.ply"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("v.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace priortrack
