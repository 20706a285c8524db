// Condensation baseline (pca/particle_filter.h): runs, is deterministic per seed, and tracks a
// synthetic walk with the PCA motion model.
#include <gtest/gtest.h>

#include <algorithm>

#include "pca_test_data.h"
#include "priortrack/core/error.h"
#include "priortrack/pca/particle_filter.h"
#include "priortrack/track/evaluation.h"
#include "priortrack/track/synth.h"

namespace priortrack::pca {
namespace {

using namespace priortrack::testing;

TEST(ParticleFilter, TracksASyntheticWalkDeterministically) {
  const MotionPca model = MotionPca::learn(build_motion_database(synthetic_sources(), {}), {});
  const SyntheticSubject b = synthetic_subjects()[1];
  WalkSpec w = synthetic_spec(b, 1100, 31);
  w.duration_s = 1.2 * b.period;
  SynthOptions so;
  so.noise_px = 1.0;
  so.no_global_motion = true;
  Motion truth;
  const ObservationSequence obs = synthesize_observations(synthetic_walk(w), so, &truth);
  const MotionPca own = model_on_skeleton(model, truth.skeleton);
  ParticleFilterOptions o;
  o.particles = 200;
  o.sigma_e = 3.0;
  const ParticleFilterResult r = track_particles(own, obs, o);
  ASSERT_EQ(r.motion.num_frames(), obs.num_frames());
  EXPECT_TRUE(r.motion.frames.allFinite());
  EXPECT_EQ(r.likelihood_evaluations, o.particles * obs.num_frames());
  ASSERT_EQ(r.effective_sample_size.size(), static_cast<size_t>(obs.num_frames()));
  // The effective sample size 1 / sum w^2 measures how sharp the likelihood is: an image noise
  // far above the residuals leaves the weights nearly uniform (ESS ~ N), a small one
  // concentrates them on a few particles.
  const auto median_ess = [](std::vector<double> ess) {
    std::nth_element(ess.begin(), ess.begin() + static_cast<std::ptrdiff_t>(ess.size() / 2), ess.end());
    return ess[ess.size() / 2];
  };
  ParticleFilterOptions flat = o;
  flat.sigma_e = 1e5;
  EXPECT_GT(median_ess(track_particles(own, obs, flat).effective_sample_size), 0.99 * o.particles) << "sigma_e 1e5 px";
  ParticleFilterOptions sharp = o;
  sharp.sigma_e = 0.5;
  EXPECT_LT(median_ess(track_particles(own, obs, sharp).effective_sample_size), 0.25 * o.particles) << "sigma_e 0.5 px";
  const Evaluation e = evaluate_motion(truth, r.motion);
  // The ch. 4.2.2 argument in miniature: more particles, smaller error (the deterministic
  // tracker reaches ~6 mm on this walk; see bench/bench_pca_tracking.cpp for the comparison).
  ParticleFilterOptions more = o;
  more.particles = 800;
  const Evaluation e_more = evaluate_motion(truth, track_particles(own, obs, more).motion);
  EXPECT_LT(e_more.mpjpe_mm, e.mpjpe_mm) << "800 vs 200 particles";
  EXPECT_LT(e_more.mpjpe_mm, 70.0);
  const ParticleFilterResult again = track_particles(own, obs, o);
  EXPECT_EQ(again.motion.frames, r.motion.frames) << "same seed, same result";
  o.seed = 2;
  EXPECT_NE(track_particles(own, obs, o).motion.frames, r.motion.frames);
  o.particles = 0;
  EXPECT_THROW(track_particles(own, obs, o), InvalidArgument);
}

}  // namespace
}  // namespace priortrack::pca
