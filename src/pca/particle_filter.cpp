#include "priortrack/pca/particle_filter.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "pca/root_pose.h"
#include "priortrack/body/joint_sets.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "priortrack/track/body_model.h"

namespace priortrack::pca {

namespace {

using Clock = std::chrono::steady_clock;

struct Particle {
  Eigen::VectorXd x;
  double mu = 0, rate = 0;
  Eigen::Vector3d z = Eigen::Vector3d::Zero(), zvel = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
};

struct FrameData {
  std::vector<int> joints;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<double> confidence;
};

// One random stream for the whole run: the draws happen in the same order as they always did,
// so a seed gives the same result.
struct Sampler {
  explicit Sampler(std::uint64_t seed) : rng(seed) {}
  double normal() { return unit(rng); }
  // Last component drawn first: the order GCC gave the former Vector3d(n(), n(), n()), whose
  // argument order C++ leaves unspecified; fixed now, so every compiler gives the same result.
  Eigen::Vector3d normal3() {
    const double z = normal(), y = normal(), x = normal();
    return Eigen::Vector3d(x, y, z);
  }
  std::mt19937_64 rng;
  std::normal_distribution<double> unit{0.0, 1.0};
};

// The observed joints of every frame (the tracker's keypoint matching).
std::vector<FrameData> observed_frames(const MotionPca& model, const ObservationSequence& obs) {
  const SkeletonKeypoints keys = resolve_keypoints(model.skeleton());
  const auto columns = obs.keypoints();
  std::vector<FrameData> frames(static_cast<size_t>(obs.num_frames()));
  for (int t = 0; t < obs.num_frames(); ++t)
    for (int k = 0; k < obs.num_joints(); ++k) {
      const auto& kp = columns[static_cast<size_t>(k)];
      if (!kp || !keys.has(*kp) || !obs.observed(t, k)) continue;
      frames[static_cast<size_t>(t)].joints.push_back(keys[*kp]);
      frames[static_cast<size_t>(t)].pixels.emplace_back(obs.u(t, k), obs.v(t, k));
      frames[static_cast<size_t>(t)].confidence.push_back(obs.confidence(t, k));
    }
  return frames;
}

// N particles spread around the initial state (coefficients by sqrt(lambda_i)).
std::vector<Particle> initial_particles(const InitialState& start, int T, int d, const Eigen::VectorXd& sqrt_lambda,
                                        const ParticleFilterOptions& o, Sampler& sample) {
  const double rate0 = T > 1 ? start.phase[1] - start.phase[0] : 0.0;
  std::vector<Particle> particles(static_cast<size_t>(o.particles));
  for (Particle& p : particles) {
    p.x = Eigen::VectorXd::Zero(d);
    for (int i = 0; i < d; ++i) p.x[i] = o.sigma_x_step * sqrt_lambda[i] * sample.normal();
    p.mu = start.phase[0] + o.sigma_mu * sample.normal();
    p.rate = rate0 + o.sigma_rate * sample.normal();
    p.z = start.world_p_root + o.sigma_z * sample.normal3();
    p.R = so3_exp(o.sigma_o * sample.normal3()) * start.world_R_root;
  }
  return particles;
}

// The proposal: a random walk on coefficients, phase rate, root velocity and orientation.
void propagate(Particle& p, const Eigen::VectorXd& sqrt_lambda, const ParticleFilterOptions& o, Sampler& sample) {
  for (Eigen::Index c = 0; c < p.x.size(); ++c) p.x[c] += o.sigma_x_step * sqrt_lambda[c] * sample.normal();
  p.rate += o.sigma_rate * sample.normal();
  p.mu += p.rate + o.sigma_mu * sample.normal();
  p.zvel += o.sigma_zvel * sample.normal3();
  p.z += p.zvel + o.sigma_z * sample.normal3();
  p.R = so3_exp(o.sigma_o * sample.normal3()) * p.R;
}

// Normalised weights from log-weights; returns the effective sample size 1 / sum w^2.
double normalise_weights(const std::vector<double>& logw, std::vector<double>& w) {
  const double best = *std::max_element(logw.begin(), logw.end());
  double sum = 0, sum2 = 0;
  for (size_t i = 0; i < logw.size(); ++i) {
    w[i] = std::isfinite(best) ? std::exp(logw[i] - best) : 1.0;
    sum += w[i];
  }
  for (double& v : w) v /= sum, sum2 += v * v;
  return 1.0 / sum2;
}

struct Estimate {
  Eigen::VectorXd x;
  double mu = 0;
  Eigen::Vector3d z = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
};

// Weighted mean of the particles; orientations as quaternions on the best particle's side.
Estimate weighted_estimate(const std::vector<Particle>& particles, const std::vector<double>& w, int d) {
  Estimate e;
  e.x = Eigen::VectorXd::Zero(d);
  Eigen::Vector4d qm = Eigen::Vector4d::Zero();
  const Eigen::Quaterniond ref(particles[static_cast<size_t>(std::max_element(w.begin(), w.end()) - w.begin())].R);
  for (size_t i = 0; i < particles.size(); ++i) {
    const Particle& p = particles[i];
    const double wi = w[i];
    e.x += wi * p.x;
    e.mu += wi * p.mu;
    e.z += wi * p.z;
    Eigen::Quaterniond q(p.R);
    if (q.dot(ref) < 0) q.coeffs() = -q.coeffs();
    qm += wi * Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  }
  e.R = Eigen::Quaterniond(qm[0], qm[1], qm[2], qm[3]).normalized().toRotationMatrix();
  return e;
}

// Systematic resampling (one uniform draw).
void systematic_resample(std::vector<Particle>& particles, const std::vector<double>& w, Sampler& sample,
                         std::vector<Particle>& scratch) {
  const int N = static_cast<int>(particles.size());
  scratch.resize(particles.size());
  std::uniform_real_distribution<double> u01(0.0, 1.0 / N);
  double u = u01(sample.rng), c = w[0];
  size_t j = 0;
  for (int i = 0; i < N; ++i) {
    const double target = u + static_cast<double>(i) / N;
    while (target > c && j + 1 < particles.size()) c += w[++j];
    scratch[static_cast<size_t>(i)] = particles[j];
  }
  particles.swap(scratch);
}

}  // namespace

bool ParticleFilterOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (particles < 1) return fail("particles must be >= 1");
  if (!(sigma_e > 0) || !(likelihood_sigma_px >= 0)) return fail("sigma_e must be > 0 and likelihood_sigma_px >= 0");
  if (!(sigma_x_step >= 0) || !(sigma_mu >= 0) || !(sigma_rate >= 0) || !(sigma_z >= 0) || !(sigma_zvel >= 0) ||
      !(sigma_o >= 0))
    return fail("diffusion standard deviations must be >= 0");
  if (!(resample_threshold >= 0 && resample_threshold <= 1)) return fail("resample_threshold must be in [0, 1]");
  std::string why;
  if (!init.IsValid(&why)) return fail("init: " + why);
  return true;
}

ParticleFilterResult track_particles(const MotionPca& model, const ObservationSequence& obs,
                                     const ParticleFilterOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw InvalidArgument("particle filter: " + why);
  const auto t0 = Clock::now();
  PcaTrackerOptions init = o.init;
  init.sigma_e = o.sigma_e;
  const InitialState start = initial_state(model, obs, init);
  const int T = obs.num_frames(), d = model.dims(), N = o.particles;
  ParticleFilterResult result;
  result.init_seconds = std::chrono::duration<double>(Clock::now() - t0).count();

  const std::vector<FrameData> frames = observed_frames(model, obs);
  const priortrack::costs::BodyModel body(model.layout(), Eigen::VectorXd::Zero(model.skeleton().num_dofs()), obs.camera,
                                           nullptr);
  const double sigma_l = o.likelihood_sigma_px > 0 ? o.likelihood_sigma_px : o.sigma_e;
  const Eigen::VectorXd sqrt_lambda = model.retained_eigenvalues().array().sqrt();
  Sampler sample(o.seed);
  std::vector<Particle> particles = initial_particles(start, T, d, sqrt_lambda, o, sample), scratch;

  std::vector<double> logw(static_cast<size_t>(N)), w(static_cast<size_t>(N));
  result.coefficients.resize(T, d);
  result.phase.resize(static_cast<size_t>(T));
  result.effective_sample_size.resize(static_cast<size_t>(T));
  std::vector<Eigen::Matrix3d> est_R(static_cast<size_t>(T));
  std::vector<Eigen::Vector3d> est_z(static_cast<size_t>(T));
  Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();
  const double zero3[3] = {0, 0, 0};
  Eigen::VectorXd pose;

  for (int t = 0; t < T; ++t) {
    const FrameData& f = frames[static_cast<size_t>(t)];
    priortrack::costs::FrameKinematics fk(body, f.joints.empty() ? std::vector<int>{0} : f.joints, &Q);
    for (int i = 0; i < N; ++i) {
      Particle& p = particles[static_cast<size_t>(i)];
      if (t > 0) propagate(p, sqrt_lambda, o, sample);
      // Log-likelihood: the confidence-weighted squared reprojection errors (eq. 4.6 terms).
      double e = 0;
      if (!f.joints.empty()) {
        model.pose_at(p.mu, p.x, &pose);
        Q = p.R;
        if (!fk.update(p.z.data(), zero3, pose.data(), false)) {
          logw[static_cast<size_t>(i)] = -std::numeric_limits<double>::infinity();
          continue;
        }
        ++result.likelihood_evaluations;
        for (size_t k = 0; k < f.joints.size(); ++k) {
          const Eigen::Vector3d pc = obs.camera.to_camera(fk.positions().col(static_cast<Eigen::Index>(k)));
          const double r2 = pc.z() > 1.0 ? (obs.camera.project_camera(pc) - f.pixels[k]).squaredNorm() : 1e12;
          e += 0.5 * f.confidence[k] * r2 / (sigma_l * sigma_l);
        }
      }
      logw[static_cast<size_t>(i)] = -e;
    }
    result.effective_sample_size[static_cast<size_t>(t)] = normalise_weights(logw, w);
    const Estimate estimate = weighted_estimate(particles, w, d);
    result.coefficients.row(t) = estimate.x.transpose();
    result.phase[static_cast<size_t>(t)] = estimate.mu;
    est_z[static_cast<size_t>(t)] = estimate.z;
    est_R[static_cast<size_t>(t)] = estimate.R;
    if (result.effective_sample_size[static_cast<size_t>(t)] < o.resample_threshold * N)
      systematic_resample(particles, w, sample, scratch);
  }

  // Motion of the estimates.
  const Skeleton& s = model.skeleton();
  result.motion.skeleton = s;
  result.motion.frame_time = obs.fps > 0 ? 1.0 / obs.fps : model.frame_time();
  result.motion.source = "pca-motion particle filter";
  result.motion.frames.resize(T, s.num_dofs());
  Eigen::VectorXd dofs = Eigen::VectorXd::Zero(s.num_dofs());
  for (int t = 0; t < T; ++t) {
    model.pose_at(result.phase[static_cast<size_t>(t)], result.coefficients.row(t).transpose(), &pose);
    dofs = model.layout().decode(pose, dofs);
    detail::set_root_dofs(s, est_R[static_cast<size_t>(t)], est_z[static_cast<size_t>(t)], &dofs);
    result.motion.frames.row(t) = dofs.transpose();
  }
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

}  // namespace priortrack::pca
