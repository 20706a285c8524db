// priortrack/pca/particle_filter.h — a Condensation particle filter with the PCA motion model,
// the Monte Carlo baseline of the cost argument of thesis ch. 4.2.2.
//
// "Monte Carlo approaches ... rely on randomly generating particles and evaluating their
// fitness ... the main cost of each iteration comes from evaluating a log likelihood ... for
// each particle. In a typical particle filter, like the Condensation algorithm, the number of
// particles needed to effectively approximate the posterior on a D-dimensional state space
// grows exponentially with D." (ch. 4.2.2). This filter uses the same model, state and
// likelihood as pca/pca_tracker.h, so that the two can be compared at equal error:
//
//   state s_t = (x, mu_t, mu_rate_t, z_t, z_vel_t, o_t)
//   proposal (constant velocity + diffusion, per frame):
//     x      <- x + sigma_x_step sqrt(lambda) . n            (random walk in the subspace)
//     mu_rate<- mu_rate + sigma_rate n,   mu <- mu + mu_rate + sigma_mu n
//     z_vel  <- z_vel + sigma_zvel n,     z <- z + z_vel + sigma_z n          (mm)
//     o      <- exp(sigma_o n) o                                            (rad)
//   weight w ~ exp(-E_obs), E_obs = sum_k c_k rho(|P(p_k) - m_k|^2 / sigma_e^2) / 2, the
//     observation term of the tracker's energy (track area's joint observation cost);
//     optionally tempered by likelihood_sigma_px instead of sigma_e (a broader likelihood keeps
//     a few-thousand-particle filter from collapsing on 1 px noise);
//   estimate: weighted mean of x, mu, z, and the weighted, sign-aligned quaternion mean of o;
//   systematic resampling when the effective sample size falls below resample_threshold N.
// Initial particles: the tracker's initial state (phases and frame-0 global pose from
// pca_tracker.h's initial_state()) spread by the diffusion, x around 0 (the mean motion).
// Deterministic for a given seed.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "priortrack/motion/motion.h"
#include "priortrack/pca/motion_pca.h"
#include "priortrack/pca/pca_tracker.h"
#include "priortrack/track/observations.h"

namespace priortrack::pca {

struct ParticleFilterOptions {
  int particles = 1000;
  double sigma_e = 10.0;              ///< px, the tracker's image noise
  double likelihood_sigma_px = 0;     ///< px used in the weights; 0 = sigma_e
  double sigma_x_step = 0.1;          ///< per frame, in units of sqrt(lambda_i)
  double sigma_mu = 0.002;            ///< phase per frame
  double sigma_rate = 0.0005;         ///< phase rate per frame
  double sigma_z = 5.0;               ///< mm per frame
  double sigma_zvel = 2.0;            ///< mm per frame^2
  double sigma_o = 0.01;              ///< rad per frame
  double resample_threshold = 0.5;    ///< resample when ESS < threshold * particles
  std::uint64_t seed = 1;
  /// How the initial state is found (phase init, initial motion, yaw candidates, sigma_e).
  PcaTrackerOptions init;

  bool IsValid(std::string* error) const;
};

struct ParticleFilterResult {
  Motion motion;                  ///< weighted-mean estimate per frame, model skeleton
  Eigen::MatrixXd coefficients;   ///< frames x d
  std::vector<double> phase;
  std::vector<double> effective_sample_size;  ///< per frame, before resampling
  int likelihood_evaluations = 0;
  double seconds = 0;             ///< wall time, initialisation included
  double init_seconds = 0;
  double seconds_per_frame() const { return phase.empty() ? 0.0 : seconds / phase.size(); }
};

/// Throws InvalidArgument for invalid options or unusable observations (as track_pca).
ParticleFilterResult track_particles(const MotionPca& model, const ObservationSequence& observations,
                                     const ParticleFilterOptions& options);

}  // namespace priortrack::pca
