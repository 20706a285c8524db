#include "proportion_fit.h"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <set>
#include <cmath>
#include <memory>

#include "priortrack/body/rotation.h"
#include "priortrack/track/focal_scale_cost.h"
#include "priortrack/track/joint_limit_cost.h"
#include "priortrack/track/joint_observation_cost.h"
#include "priortrack/track/latent_term_cost.h"
#include "priortrack/track/pose_pieces.h"
#include "priortrack/track/pose_prior_cost.h"

namespace priortrack::detail {

namespace {

/// l_i / sigma_i: the Gaussian prior of the calibration block (log proportions, offsets).
class ProportionPriorCost final : public ceres::CostFunction {
 public:
  explicit ProportionPriorCost(std::vector<double> inv_sigma) : inv_sigma_(std::move(inv_sigma)) {
    set_num_residuals(static_cast<int>(inv_sigma_.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(inv_sigma_.size()));
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int n = static_cast<int>(inv_sigma_.size());
    for (int i = 0; i < n; ++i) residuals[i] = parameters[0][i] * inv_sigma_[static_cast<size_t>(i)];
    if (jacobians && jacobians[0]) {
      std::fill(jacobians[0], jacobians[0] + static_cast<size_t>(n) * static_cast<size_t>(n), 0.0);
      for (int i = 0; i < n; ++i) jacobians[0][i * n + i] = inv_sigma_[static_cast<size_t>(i)];
    }
    return true;
  }

 private:
  std::vector<double> inv_sigma_;
};

}  // namespace

ProportionFitResult fit_proportions(const costs::BodyModel& body, const TrackingPrior& prior, std::vector<FrameVars> frames,
                                    const std::vector<const FrameObservations*>& observations,
                                    const ProportionFitOptions& options) {
  ProportionFitResult result;
  const bool mean_pose = body.mean_pose_prior != nullptr;
  // Frames with enough evidence, evenly spread.
  std::vector<int> usable;
  for (size_t f = 0; f < frames.size(); ++f)
    if (observations[f] && observations[f]->size() >= 4 && frames[f].initialized) usable.push_back(static_cast<int>(f));
  if (usable.empty()) return result;
  std::vector<int> chosen;
  const int n = std::min<int>(options.max_frames, static_cast<int>(usable.size()));
  for (int i = 0; i < n; ++i)
    chosen.push_back(usable[static_cast<size_t>(std::lround(i * (usable.size() - 1.0) / std::max(1, n - 1)))]);
  chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());

  const int K = body.calibration_size();
  std::vector<double> calibration(static_cast<size_t>(K), 0.0);
  double* l = calibration.data();
  std::vector<std::unique_ptr<costs::FrameKinematics>> kinematics;
  std::vector<std::unique_ptr<costs::PosePrediction>> predictions;
  // refine_focal: log a_v of each view, and whether a measurement of the view is in the batch.
  int num_views = 1;
  std::set<int> measured_views;  // the views with a measurement in the batch
  for (int f : chosen)
    for (int k = 0; k < observations[static_cast<size_t>(f)]->size(); ++k) {
      const int view = observations[static_cast<size_t>(f)]->view_of(k);
      num_views = std::max(num_views, view + 1);
      measured_views.insert(view);
    }
  std::vector<double> log_focal(static_cast<size_t>(num_views), 0.0);
  std::vector<bool> focal_used(static_cast<size_t>(num_views), false);
  ceres::Problem problem;  // after what its costs point to, so it is destroyed first
  const int D = body.layout->size();
  // In Full mode y is one block per joint (track/pose_pieces.h): the batch's normal equations
  // stay sparse instead of holding a dense D x D block per frame.
  std::optional<costs::PosePieces> pieces;
  if (!mean_pose && options.pose_pieces) pieces = costs::PosePieces::from_layout(*body.layout);
  for (int f : chosen) {
    FrameVars& v = frames[static_cast<size_t>(f)];
    const FrameObservations& fo = *observations[static_cast<size_t>(f)];
    if (!pieces) kinematics.push_back(std::make_unique<costs::FrameKinematics>(body, fo.joints, &v.Q));
    double* pose = mean_pose ? v.x.data() : v.y.data();
    for (int k = 0; k < fo.size(); ++k) {
      const size_t view = static_cast<size_t>(fo.view_of(k));
      const double sigma = view < options.sigma_e_per_view.size() ? options.sigma_e_per_view[view] : options.sigma_e;
      const double weight = std::sqrt(fo.confidence[static_cast<size_t>(k)]) / sigma;
      const PinholeCamera& camera = fo.camera_or(k, *body.camera);
      const Eigen::Vector2d& m = fo.m[static_cast<size_t>(k)];
      // The keypoint's own kinematics (its chain only) on the pieces of its chain, or the frame's.
      std::unique_ptr<ceres::CostFunction> cost;
      if (!pieces) {
        cost = std::make_unique<costs::JointObservationCost>(kinematics.back().get(), k, m, weight, true, &camera);
      } else {
        kinematics.push_back(std::make_unique<costs::FrameKinematics>(body, std::vector<int>{fo.joints[static_cast<size_t>(k)]}, &v.Q));
        cost = std::make_unique<costs::JointObservationCost>(kinematics.back().get(), 0, m, weight, true, &camera);
      }
      std::vector<double*> extra = {l};
      if (options.refine_focal) {
        cost = std::make_unique<costs::FocalScaleCost>(std::move(cost), weight, Eigen::Vector2d(camera.cx, camera.cy), m);
        extra.push_back(&log_focal[view]);
        focal_used[view] = true;
      }
      if (!pieces) {
        std::vector<double*> blocks = {v.z, v.phi, pose};
        blocks.insert(blocks.end(), extra.begin(), extra.end());
        problem.AddResidualBlock(cost.release(), new ceres::CauchyLoss(3.0), blocks);
      } else {
        costs::add_on_pieces(&problem, *pieces, std::move(cost), new ceres::CauchyLoss(3.0), v.z, v.phi, v.y,
                             fo.joints[static_cast<size_t>(k)], extra);
      }
    }
    if (prior.pose) {
      if (mean_pose) {
        problem.AddResidualBlock(new costs::LatentTermCost(*prior.pose), nullptr, v.x.data());
      } else if (pieces) {
        predictions.push_back(std::make_unique<costs::PosePrediction>(*prior.pose));
        costs::add_pose_prior_on_pieces(&problem, *pieces, predictions.back().get(), v.x.data(), v.y.data());
      } else {
        problem.AddResidualBlock(new costs::PosePriorCost(*prior.pose), nullptr, v.x.data(), v.y.data());
      }
    }
    if (!mean_pose && options.lower.size() == static_cast<size_t>(D) && options.upper.size() == static_cast<size_t>(D))
      costs::add_joint_limits(&problem, pieces ? &*pieces : nullptr, v.y.data(), options.lower, options.upper, 0.0);
  }
  // A segment is estimated only where the observations delimit it (both end keypoints of one
  // side seen) in at least a third of the frames; the others keep the global scale. Otherwise
  // the length of an unseen segment (a thigh without hip points) trades freely against the
  // poses and the lengths of its neighbours.
  std::array<int, kNumBodySegments> seen_frames{};
  const Skeleton& skeleton = body.layout->skeleton();
  for (int f : chosen) {
    std::array<bool, kNumKeypoints> seen{};
    for (int j : observations[static_cast<size_t>(f)]->joints)
      if (const auto k = keypoint_of_joint(skeleton, j)) seen[static_cast<size_t>(*k)] = true;
    for (int s = 0; s < kNumBodySegments; ++s)
      if (segment_observable(static_cast<BodySegment>(s), seen)) ++seen_frames[static_cast<size_t>(s)];
  }
  std::vector<double> inv_sigma(static_cast<size_t>(K), 1.0 / options.sigma_offset_mm);
  inv_sigma[0] = 1.0 / options.sigma_scale;
  for (int s = 0; s < kNumBodySegments; ++s) {
    const bool estimable = body.segments.present[static_cast<size_t>(s)] &&
                           3 * seen_frames[static_cast<size_t>(s)] >= static_cast<int>(chosen.size());
    result.estimated[static_cast<size_t>(s)] = estimable;
    inv_sigma[static_cast<size_t>(1 + s)] = estimable ? 1.0 / options.sigma_segment : 1e4;
  }
  problem.AddResidualBlock(new ProportionPriorCost(inv_sigma), nullptr, l);
  // Each segment's factor stays within what people differ by (ProportionFitOptions).
  const double bound = std::log(measured_views.size() >= 2 ? options.max_segment_factor_views : options.max_segment_factor_one_view);
  for (int s = 0; s < kNumBodySegments; ++s) {
    problem.SetParameterLowerBound(l, 1 + s, -bound);
    problem.SetParameterUpperBound(l, 1 + s, bound);
  }
  if (options.fixed_proportions) {  // the skeleton as given: the calibration block held at zero
    problem.SetParameterBlockConstant(l);
    result.estimated = {};
  }
  for (int view = 0; view < num_views; ++view)
    if (focal_used[static_cast<size_t>(view)])
      problem.AddResidualBlock(new ProportionPriorCost({1.0 / options.focal_sigma_log}), nullptr, &log_focal[static_cast<size_t>(view)]);

  ceres::Solver::Options so;
  if (const auto sparse = costs::sparse_cholesky_library()) {
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so.sparse_linear_algebra_library_type = *sparse;
  } else {
    so.linear_solver_type = ceres::DENSE_QR;
  }
  so.max_num_iterations = options.max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.function_tolerance = options.function_tolerance;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  result.frames = static_cast<int>(chosen.size());
  result.iterations = static_cast<int>(summary.iterations.size());
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  bool finite = std::isfinite(summary.final_cost);
  for (double v : calibration) finite = finite && std::isfinite(v);
  for (double v : log_focal) finite = finite && std::isfinite(v);
  result.solved = summary.termination_type != ceres::FAILURE && finite;
  result.converged = result.solved && summary.termination_type == ceres::CONVERGENCE;
  if (!result.solved) return result;
  if (options.refine_focal)
    for (double lf : log_focal) result.focal_scale.push_back(std::exp(lf));
  if (options.fixed_proportions) return result;  // identity proportions, no offsets
  result.proportions.scale = std::exp(l[0]);
  for (int s = 0; s < kNumBodySegments; ++s) result.proportions.factor[static_cast<size_t>(s)] = std::exp(l[1 + s]);
  for (size_t i = 0; i < body.offset_joints.size(); ++i) {
    const size_t o = costs::kNumProportionParams + 3 * i;
    result.offsets.emplace_back(l[o], l[o + 1], l[o + 2]);
  }
  return result;
}

}  // namespace priortrack::detail
