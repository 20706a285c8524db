// tests/track/track_fixture.h — the body the tracker-cost tests share: the 07 CMU skeleton when
// the data are there (the tiny ASF fixture otherwise), an exp-map pose layout fitted to random
// poses, a GP pose prior and dynamics of learned shape but random values (fixed seeds), and a
// camera 5 m away. Header-only: every file of test_track includes it.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <random>

#include "priortrack/body/camera.h"
#include "priortrack/body/volume.h"
#include "priortrack/gp/dynamics_prior.h"
#include "priortrack/gp/pose_prior.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/motion/pose_layout.h"
#include "support/test_support.h"
#include "priortrack/track/body_model.h"

namespace priortrack::testing {

/// n i.i.d. N(0, scale^2) values.
inline Eigen::VectorXd random_vector(int n, std::mt19937& rng, double scale) {
  std::normal_distribution<double> g(0.0, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = g(rng);
  return v;
}

struct TrackFixture {
  Skeleton skeleton;
  std::unique_ptr<PoseLayout> layout;
  Eigen::VectorXd template_dofs;
  PinholeCamera camera;
  std::unique_ptr<gp::PosePrior> pose;
  std::unique_ptr<gp::DynamicsPrior> dynamics;
};

inline TrackFixture make_track_fixture() {
  TrackFixture f;
  const auto asf = data_file("cmu/07/07.asf");
  f.skeleton = read_asf(asf ? *asf : fixture("asf/tiny.asf"));
  PoseLayoutOptions lo;
  lo.parameterization = Parameterization::ExpMap;
  f.layout = std::make_unique<PoseLayout>(f.skeleton, lo);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.3);
  const int N = 25, d = 3;
  Motion m;
  m.skeleton = f.skeleton;
  m.frames = FrameMatrix::Zero(N, f.skeleton.num_dofs());
  for (int i = 0; i < N; ++i)
    for (int k = 6; k < f.skeleton.num_dofs(); ++k) m.frames(i, k) = n(rng);
  f.layout->fit(f.layout->encode_full(m));
  const Eigen::MatrixXd Y = f.layout->encode(m);
  const Eigen::VectorXd mean = Y.colwise().mean().transpose();
  Eigen::MatrixXd X(N, d);
  for (int i = 0; i < N; ++i)
    for (int c = 0; c < d; ++c) X(i, c) = n(rng) * 3;
  Eigen::VectorXd W = Eigen::VectorXd::Constant(Y.cols(), 1.3);
  f.pose = std::make_unique<gp::PosePrior>(X, Y.rowwise() - mean.transpose(), mean, W, gp::RbfKernel{0.8, 0.7, 50.0});
  f.dynamics = std::make_unique<gp::DynamicsPrior>(X.topRows(N - 1), X.bottomRows(N - 1), gp::LinearRbfKernel{0.9, 0.5, 0.1, 30.0});
  f.template_dofs = Eigen::VectorXd::Zero(f.skeleton.num_dofs());
  f.camera.camera_t_world = Eigen::Vector3d(0, 0, 5000);
  f.camera.fx = f.camera.fy = 800;
  return f;
}

/// The tracker-cost fixture with the default body volume of its skeleton (the image terms' tests).
struct VolumeFixture : TrackFixture {
  BodyVolume volume;
};

inline VolumeFixture make_volume_fixture() {
  VolumeFixture f;
  static_cast<TrackFixture&>(f) = make_track_fixture();
  f.volume = default_body_volume(f.skeleton);
  return f;
}

/// `volume` posed by `kin` at (z, phi, pose).
inline PosedVolume posed_volume_at(costs::FrameKinematics& kin, const BodyVolume& volume, const Eigen::VectorXd& z,
                                   const Eigen::VectorXd& phi, const Eigen::VectorXd& pose) {
  EXPECT_TRUE(kin.update(z.data(), phi.data(), pose.data(), false));
  std::vector<Eigen::Isometry3d> frames;
  kin.world_frames(&frames);
  return pose_volume(volume, frames);
}

}  // namespace priortrack::testing
