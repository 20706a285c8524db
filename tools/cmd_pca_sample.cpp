// sample_pca_motion() — `priortrack sample --model MODEL --out motion.bvh [--seed s]
// [--sigma r] [--frames n]`: a motion drawn from the subspace Gaussian of the PCA motion model
// (thesis ch. 4.1.5, figs. 4.8-4.9) at Mahalanobis radius r (0 = the mean motion), with the
// model's mean root trajectory; reports joint-limit violations and the foot-height range.
#include <iostream>
#include <random>

#include "model_commands.h"
#include "priortrack/core/error.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/pca/motion_pca.h"
#include "priortrack/pca/synthesis.h"

namespace priortrack::cli {

void sample_pca_motion(const SampleArgs& args) {
  if (args.out.empty()) throw InvalidArgument("sample: --out FILE (.bvh or .amc) is required");
  if (args.frames < 2) throw InvalidArgument("sample: --frames must be >= 2, found " + std::to_string(args.frames));
  const pca::MotionPca model = pca::read_motion_pca(args.model);
  std::mt19937_64 rng(args.seed);
  const Eigen::VectorXd x = model.sample_coefficients(rng, args.sigma);
  pca::SynthesisOptions o;
  o.frames = args.frames;
  const Motion m = pca::synthesize_motion(model, x, o);
  save_motion(args.out, m);
  const pca::Plausibility p = pca::check_plausibility(m, model.up());
  std::cout << "sampled x = [" << x.transpose() << "] at radius " << args.sigma << " (seed " << args.seed << ")\n"
            << "wrote " << args.out << ": " << m.num_frames() << " frames\n"
            << "joint limits: " << p.violating_values << " of " << p.frames * p.limited_dofs << " values outside ("
            << p.violations.size() << " DOFs, worst " << p.worst_violation << " rad)\n"
            << "foot height: lowest foot " << p.lowest_foot_min_mm << " .. " << p.lowest_foot_max_mm << " mm, highest "
            << p.highest_foot_max_mm << " mm\n";
}

}  // namespace priortrack::cli
