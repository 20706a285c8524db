// The foreground/background term (src/track/silhouette_cost.h): its Jacobian through the shared
// checker (EXPECT_COST_JACOBIANS) at random poses, the joint twists of FrameKinematics against
// finite differences of the joint frames, the value's meaning, and the mask reader's errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <unistd.h>
#include <random>
#include <set>

#include "priortrack/track/body_model.h"
#include "priortrack/track/silhouette_cost.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/track/noise_estimate.h"
#include "priortrack/track/silhouettes.h"
#include "support/cost_jacobians.h"
#include "support/test_support.h"
#include "track_fixture.h"

namespace priortrack {
namespace {

using testing::random_vector;

using testing::make_volume_fixture;
using testing::VolumeFixture;
using testing::posed_volume_at;

/// Silhouette pixels (centres) of the body at (z, phi, pose), every `stride`-th.
std::vector<Eigen::Vector2d> silhouette_pixels(costs::FrameKinematics& kin, const BodyVolume& volume,
                                               const PinholeCamera& cam, const Eigen::VectorXd& z,
                                               const Eigen::VectorXd& phi, const Eigen::VectorXd& pose, int stride,
                                               bool inside) {
  const VolumeImage im = project_volume(posed_volume_at(kin, volume, z, phi, pose), cam);
  std::vector<Eigen::Vector2d> out;
  int k = 0;
  for (int v = 0; v < im.height; ++v)
    for (int u = 0; u < im.width; ++u)
      if (im.foreground(u, v) == inside && (++k % stride) == 0) out.emplace_back(u + 0.5, v + 0.5);
  return out;
}

TEST(SilhouetteCost, JointTwistsMatchFiniteDifferencesOfTheFrames) {
  VolumeFixture f = make_volume_fixture();
  costs::BodyModel body(*f.layout, f.template_dofs, f.camera, nullptr);
  std::mt19937 rng(21);
  const Eigen::Matrix3d Q = so3_exp(random_vector(3, rng, 1.0));
  std::vector<int> joints = costs::volume_joints(f.volume);
  costs::FrameKinematics kin(body, joints, &Q);
  Eigen::VectorXd params(6 + f.layout->size());
  params << random_vector(3, rng, 300), random_vector(3, rng, 0.3), f.pose->pose_mean() + random_vector(f.layout->size(), rng, 0.2);
  auto frames_at = [&](const Eigen::VectorXd& p) {
    costs::FrameKinematics k2(body, joints, &Q);
    EXPECT_TRUE(k2.update(p.data(), p.data() + 3, p.data() + 6, false));
    std::vector<Eigen::Isometry3d> fr;
    k2.world_frames(&fr);
    return fr;
  };
  ASSERT_TRUE(kin.update(params.data(), params.data() + 3, params.data() + 6, true));
  Eigen::MatrixXd T;
  kin.joint_twists(&T);
  const double h = 1e-6;
  for (int c = 0; c < params.size(); c += 3) {
    Eigen::VectorXd a = params, b = params;
    a[c] += h;
    b[c] -= h;
    const auto fa = frames_at(a), fb = frames_at(b);
    for (int j : joints) {
      const Eigen::Vector3d v = (fa[j].translation() - fb[j].translation()) / (2 * h);
      const Eigen::Matrix3d dR = (fa[j].linear() - fb[j].linear()) / (2 * h);
      const Eigen::Matrix3d W = dR * frames_at(params)[j].linear().transpose();
      const Eigen::Vector3d w(W(2, 1), W(0, 2), W(1, 0));
      EXPECT_LT((T.block<3, 1>(6 * j, c) - w).norm(), 1e-5 * (1 + w.norm())) << "omega joint " << j << " param " << c;
      EXPECT_LT((T.block<3, 1>(6 * j + 3, c) - v).norm(), 1e-4 * (1 + v.norm())) << "velocity joint " << j << " param " << c;
    }
  }
}

TEST(SilhouetteCost, JacobiansFullModeSeveralFrames) {
  VolumeFixture f = make_volume_fixture();
  costs::BodyModel body(*f.layout, f.template_dofs, f.camera, nullptr);
  std::mt19937 rng(22);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Matrix3d Q = so3_exp(random_vector(3, rng, 1.0));
    costs::FrameKinematics kin(body, costs::volume_joints(f.volume), &Q);
    const Eigen::VectorXd z = random_vector(3, rng, 200), phi = random_vector(3, rng, 0.3);
    const Eigen::VectorXd y = f.pose->pose_mean() + random_vector(f.layout->size(), rng, 0.2);
    // Foreground pixels of another pose (many rays miss the body at this one) and background
    // pixels inside this pose's silhouette (rays that enter the body).
    const Eigen::VectorXd y2 = f.pose->pose_mean() + random_vector(f.layout->size(), rng, 0.3);
    const Eigen::VectorXd z2 = z + random_vector(3, rng, 80);
    auto fg = silhouette_pixels(kin, f.volume, f.camera, z2, phi, y2, 97, true);
    auto bg = silhouette_pixels(kin, f.volume, f.camera, z, phi, y, 89, true);
    ASSERT_GT(fg.size(), 10u);
    ASSERT_GT(bg.size(), 10u);
    costs::SilhouetteCostOptions so;
    so.weight = 3.0;
    costs::SilhouetteCost cost(&kin, &f.volume, &f.camera, fg, bg, so);
    // The term is not trivially zero: some foreground rays miss, some background rays enter.
    Eigen::VectorXd r(cost.num_residuals());
    const double* p[] = {z.data(), phi.data(), y.data()};
    ASSERT_TRUE(cost.Evaluate(p, r.data(), nullptr));
    EXPECT_GT((r.head(fg.size()).array() > 0).count(), 0);
    EXPECT_GT((r.tail(bg.size()).array() > 0).count(), 0);
    EXPECT_COST_JACOBIANS(cost, {z, phi, y}, 1e-5) << "silhouette trial " << trial;
  }
}

TEST(SilhouetteCost, JacobiansMeanPoseMode) {
  VolumeFixture f = make_volume_fixture();
  costs::BodyModel body(*f.layout, f.template_dofs, f.camera, f.pose.get());
  std::mt19937 rng(23);
  const Eigen::Matrix3d Q = so3_exp(random_vector(3, rng, 1.0));
  costs::FrameKinematics kin(body, costs::volume_joints(f.volume), &Q);
  const Eigen::VectorXd z = random_vector(3, rng, 200), phi = random_vector(3, rng, 0.3);
  const Eigen::VectorXd x = f.pose->latent_positions().row(4).transpose() + random_vector(3, rng, 0.3);
  const Eigen::VectorXd x2 = f.pose->latent_positions().row(9).transpose();
  auto fg = silhouette_pixels(kin, f.volume, f.camera, z + random_vector(3, rng, 60), phi, x2, 97, true);
  auto bg = silhouette_pixels(kin, f.volume, f.camera, z, phi, x, 89, true);
  costs::SilhouetteCost cost(&kin, &f.volume, &f.camera, fg, bg, {});
  EXPECT_COST_JACOBIANS(cost, {z, phi, x}, 1e-5) << "silhouette mean-pose";
}

TEST(SilhouetteCost, ZeroAtTheTruePoseAndGapsBeforeTheLoss) {
  // At the true pose every residual is 0; moved sideways the foreground rays miss and the cost
  // grows. gaps() gives each sample's e in mm, of which the residual is sqrt(w / N) psi(e /
  // sigma); silhouette_noise_mm() is their RMS (non-finite values left out, 0 when none).
  VolumeFixture f = make_volume_fixture();
  costs::BodyModel body(*f.layout, f.template_dofs, f.camera, nullptr);
  const Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();
  costs::FrameKinematics kin(body, costs::volume_joints(f.volume), &Q);
  const Eigen::VectorXd z = Eigen::Vector3d(0, 0, 0), phi = Eigen::Vector3d::Zero(), y = f.pose->pose_mean();
  auto fg = silhouette_pixels(kin, f.volume, f.camera, z, phi, y, 7, true);
  auto bg = silhouette_pixels(kin, f.volume, f.camera, z, phi, y, 301, false);
  costs::SilhouetteCostOptions so;
  so.weight = 3.0;
  so.sigma_mm = 15.0;
  costs::SilhouetteCost cost(&kin, &f.volume, &f.camera, fg, bg, so);
  Eigen::VectorXd r(cost.num_residuals());
  const double* p[] = {z.data(), phi.data(), y.data()};
  ASSERT_TRUE(cost.Evaluate(p, r.data(), nullptr));
  EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-9);
  const std::vector<double> at_truth = cost.gaps(z.data(), phi.data(), y.data());
  ASSERT_EQ(at_truth.size(), fg.size() + bg.size());
  for (double e : at_truth) EXPECT_LT(std::abs(e), 1e-9);
  EXPECT_LT(silhouette_noise_mm(at_truth), 1e-9);
  for (const double dx : {60.0, 100.0}) {
    const Eigen::VectorXd z2 = Eigen::Vector3d(dx, 0, 0);
    const double* p2[] = {z2.data(), phi.data(), y.data()};
    ASSERT_TRUE(cost.Evaluate(p2, r.data(), nullptr));
    EXPECT_GT(r.squaredNorm(), 1e-3) << "moved " << dx << " mm";
    const std::vector<double> moved = cost.gaps(z2.data(), phi.data(), y.data());
    ASSERT_EQ(moved.size(), fg.size() + bg.size());
    const double scale = std::sqrt(so.weight / static_cast<double>(moved.size()));
    double sum = 0;
    for (size_t k = 0; k < moved.size(); ++k) {
      EXPECT_GE(moved[k], 0.0) << "moved " << dx << " mm, sample " << k;
      const double s = moved[k] / so.sigma_mm;
      EXPECT_NEAR(r[static_cast<Eigen::Index>(k)], scale * std::sqrt(std::log1p(s * s)), 1e-9)
          << "moved " << dx << " mm, sample " << k;
      sum += moved[k] * moved[k];
    }
    EXPECT_NEAR(silhouette_noise_mm(moved), std::sqrt(sum / static_cast<double>(moved.size())), 1e-9) << dx;
  }
  const std::vector<double> with_nan = {3.0, std::nan(""), 4.0, std::numeric_limits<double>::infinity()};
  EXPECT_NEAR(silhouette_noise_mm(with_nan), std::sqrt(12.5), 1e-12) << "RMS of 3 and 4";
  EXPECT_EQ(silhouette_noise_mm(std::vector<double>{}), 0.0);
}

TEST(Silhouettes, FolderReaderAndChecks) {
  const auto dir = std::filesystem::temp_directory_path() / ("pt_sil_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  EXPECT_THROW(read_silhouette_folder(dir), IoError);  // empty folder
  SilhouetteMask m;
  m.width = 64;
  m.height = 48;
  m.pixels.assign(64 * 48, 0);
  for (int v = 10; v < 14; ++v)
    for (int u = 10; u < 15; ++u) m.pixels[static_cast<size_t>(v * 64 + u)] = 1;
  write_silhouette_mask(dir / "000000.png", m);
  write_silhouette_mask(dir / "000001.png", m);
  const SilhouetteSequence s = read_silhouette_folder(dir);
  ASSERT_EQ(s.num_frames(), 2);
  EXPECT_EQ(s.frames[0].area(), 20);
  EXPECT_TRUE(s.frames[0].foreground(10, 10));
  EXPECT_FALSE(s.frames[0].foreground(9, 10));
  ObservationSequence obs;
  obs.camera.width = 64;
  obs.camera.height = 48;
  obs.u = obs.v = obs.confidence = Eigen::MatrixXd::Zero(2, 0);
  EXPECT_NO_THROW(check_silhouettes(s, obs));
  obs.camera.width = 640;
  try {
    check_silhouettes(s, obs);
    ADD_FAILURE() << "size mismatch not detected";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("000000.png"), std::string::npos) << e.what();
  }
  obs.camera.width = 64;
  obs.u = obs.v = obs.confidence = Eigen::MatrixXd::Zero(3, 0);
  EXPECT_THROW(check_silhouettes(s, obs), InvalidArgument);
  // Every mask empty: an error naming the folder; one empty mask among others is fine.
  obs.u = obs.v = obs.confidence = Eigen::MatrixXd::Zero(2, 0);
  SilhouetteSequence empty = s;
  empty.frames[1].pixels.assign(empty.frames[1].pixels.size(), 0);
  EXPECT_NO_THROW(check_silhouettes(empty, obs));
  empty.frames[0].pixels.assign(empty.frames[0].pixels.size(), 0);
  try {
    check_silhouettes(empty, obs);
    ADD_FAILURE() << "all-empty masks accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Silhouettes, SamplingIsReproducibleAndThicknessFavoursThinParts) {
  // A 40 x 80 px "torso" with a 3 px wide, 60 px long "arm" beside it (5% of the area).
  SilhouetteMask m;
  m.width = 200;
  m.height = 160;
  m.pixels.assign(static_cast<size_t>(m.width * m.height), 0);
  auto in_arm = [](double u, double v) { return u >= 100 && u < 103 && v >= 40 && v < 100; };
  for (int v = 30; v < 110; ++v)
    for (int u = 50; u < 90; ++u) m.pixels[static_cast<size_t>(v * m.width + u)] = 255;
  for (int v = 40; v < 100; ++v)
    for (int u = 100; u < 103; ++u) m.pixels[static_cast<size_t>(v * m.width + u)] = 255;
  const double arm_area = 3.0 * 60.0 / static_cast<double>(m.area());
  for (const SilhouetteSampling mode : {SilhouetteSampling::Uniform, SilhouetteSampling::Thickness}) {
    const std::string name = mode == SilhouetteSampling::Uniform ? "uniform" : "thickness";
    const SilhouetteSamples a = sample_silhouette(m, 400, 300, 7, mode), b = sample_silhouette(m, 400, 300, 7, mode);
    const SilhouetteSamples c = sample_silhouette(m, 400, 300, 8, mode);
    ASSERT_EQ(a.foreground.size(), 400u) << name;
    ASSERT_EQ(a.background.size(), 300u) << name;
    EXPECT_EQ(a.foreground, b.foreground) << name << ": same seed, same samples";
    EXPECT_EQ(a.background, b.background) << name;
    EXPECT_NE(a.foreground, c.foreground) << name << ": another seed";
    std::set<std::pair<double, double>> seen;
    int arm = 0;
    for (const Eigen::Vector2d& p : a.foreground) {
      EXPECT_TRUE(m.foreground(static_cast<int>(p.x()), static_cast<int>(p.y()))) << name << " at " << p.transpose();
      EXPECT_TRUE(seen.insert({p.x(), p.y()}).second) << name << ": " << p.transpose() << " drawn twice";
      arm += in_arm(p.x(), p.y());
    }
    double mean_gap = 0;
    for (const Eigen::Vector2d& p : a.background) {
      EXPECT_FALSE(m.foreground(static_cast<int>(p.x()), static_cast<int>(p.y()))) << name << " at " << p.transpose();
      // The mask's box (50..102 x 30..109) grown by half its size.
      EXPECT_TRUE(p.x() >= 24 && p.x() < 130 && p.y() >= 0 && p.y() < 150) << name << " at " << p.transpose();
      const double du = std::max({50.0 - p.x(), p.x() - 103.0, 0.0}), dv = std::max({30.0 - p.y(), p.y() - 110.0, 0.0});
      mean_gap += std::hypot(du, dv) / static_cast<double>(a.background.size());
    }
    const double share = arm / 400.0;
    if (mode == SilhouetteSampling::Uniform) {
      EXPECT_NEAR(share, arm_area, 0.03) << "uniform: the arm's share of the samples is its share of the area";
      EXPECT_GT(mean_gap, 8.0) << "uniform background samples spread over the grown box";
    } else {
      EXPECT_GT(share, 2.0 * arm_area) << "thickness: the thin arm gets more than twice its area's share";
      EXPECT_LT(mean_gap, 8.0) << "thickness: background samples crowd the outline";
    }
  }
  // Fewer pixels than asked: all of them; an empty mask: none.
  const SilhouetteSamples all = sample_silhouette(m, 100000, 10, 1, SilhouetteSampling::Thickness);
  EXPECT_EQ(static_cast<long long>(all.foreground.size()), m.area());
  SilhouetteMask empty = m;
  empty.pixels.assign(empty.pixels.size(), 0);
  for (const SilhouetteSampling mode : {SilhouetteSampling::Uniform, SilhouetteSampling::Thickness}) {
    const SilhouetteSamples none = sample_silhouette(empty, 10, 10, 1, mode);
    EXPECT_TRUE(none.foreground.empty() && none.background.empty());
  }
}

}  // namespace
}  // namespace priortrack
