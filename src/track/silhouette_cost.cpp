#include "priortrack/track/silhouette_cost.h"

#include "cost_support.h"

#include <algorithm>
#include <cmath>

namespace priortrack::costs {

using detail::add_volume_row;
using detail::cauchy_psi;
using detail::zero_frame_jacobians;

namespace {
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Eigen::Vector3d ray_direction(const PinholeCamera& cam, const Eigen::Vector2d& px) {
  const Eigen::Vector3d d_cam((px.x() - cam.cx) / cam.fx, (px.y() - cam.cy) / cam.fy, 1.0);
  return (cam.camera_R_world.transpose() * d_cam).normalized();
}

}  // namespace

std::vector<int> volume_joints(const BodyVolume& volume) {
  std::vector<int> j;
  for (const Metaball& m : volume.metaballs) j.push_back(m.joint);
  std::sort(j.begin(), j.end());
  j.erase(std::unique(j.begin(), j.end()), j.end());
  return j;
}

bool SilhouetteCostOptions::IsValid(std::string* error) const {
  return detail::valid_robust_term(weight, sigma_mm, cauchy_scale, "sigma_mm", error);
}

SilhouetteCost::SilhouetteCost(FrameKinematics* frame, const BodyVolume* volume, const PinholeCamera* camera,
                               std::vector<Eigen::Vector2d> foreground, std::vector<Eigen::Vector2d> background,
                               const SilhouetteCostOptions& options)
    : frame_(frame), volume_(volume), camera_(camera), origin_(camera->center_world()), opt_(options) {
  if (std::string why; !options.IsValid(&why)) throw InvalidArgument("silhouette term: " + why);
  for (const auto& p : foreground) fg_.push_back(ray_direction(*camera, p));
  for (const auto& p : background) bg_.push_back(ray_direction(*camera, p));
  const int N = static_cast<int>(fg_.size() + bg_.size());
  scale_ = N > 0 ? std::sqrt(opt_.weight / N) : 0.0;
  set_num_residuals(std::max(1, N));
  mutable_parameter_block_sizes()->push_back(3);
  mutable_parameter_block_sizes()->push_back(3);
  mutable_parameter_block_sizes()->push_back(frame->body().pose_block_size());
}

double SilhouetteCost::gap(const PosedVolume& posed, int k, VolumeGradient* gradient, double* de) const {
  *de = 0.0;
  if (k < static_cast<int>(fg_.size())) {
    *de = 1.0;
    return posed.line_of_sight_distance(origin_, fg_[static_cast<size_t>(k)], gradient);
  }
  const RayApproach a = posed.ray_approach(origin_, bg_[static_cast<size_t>(k) - fg_.size()], gradient);
  if (a.metaball < 0 || !(a.distance < 1.0)) return 0.0;
  const double r_eff = posed.metaballs[static_cast<size_t>(a.metaball)].radii.minCoeff();
  *de = -0.5 * r_eff;
  return 0.5 * r_eff * (1.0 - a.distance);
}

std::vector<double> SilhouetteCost::gaps(const double* z, const double* phi, const double* pose) const {
  if (!frame_->update(z, phi, pose, false)) return {};
  frame_->world_frames(&frames_);
  const PosedVolume posed = pose_volume(*volume_, frames_);
  const int N = static_cast<int>(fg_.size() + bg_.size());
  std::vector<double> out(static_cast<size_t>(N));
  double de = 0;
  for (int k = 0; k < N; ++k) out[static_cast<size_t>(k)] = gap(posed, k, nullptr, &de);
  return out;
}

bool SilhouetteCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  if (!frame_->update(parameters[0], parameters[1], parameters[2], jacobians != nullptr)) return false;
  const int N = static_cast<int>(fg_.size() + bg_.size());
  const int n = frame_->body().pose_block_size();
  const int P = 6 + n;
  if (N == 0) {
    residuals[0] = 0;
    zero_frame_jacobians(jacobians, 1, n);
    return true;
  }
  frame_->world_frames(&frames_);
  const PosedVolume posed = pose_volume(*volume_, frames_);
  const auto& ws = frame_->workspace();
  const int nj = static_cast<int>(frames_.size());
  if (jacobians) frame_->joint_twists(&twists_);
  Eigen::RowVectorXd row(P);
  const double inv_sigma = 1.0 / opt_.sigma_mm;
  for (int k = 0; k < N; ++k) {
    if (jacobians) gradient_.reset(nj);
    double de = 0;  // the factor of the volume gradient
    const double e = gap(posed, k, jacobians ? &gradient_ : nullptr, &de);
    double dpsi = 0;
    const double psi = cauchy_psi(e * inv_sigma, opt_.cauchy_scale, &dpsi);
    residuals[k] = scale_ * psi;
    if (!jacobians) continue;
    row.setZero();
    const double f = scale_ * dpsi * inv_sigma * de;
    add_volume_row(gradient_, ws, twists_, f, &row);
    if (jacobians[0]) Eigen::Map<RowMatrix>(jacobians[0], N, 3).row(k) = row.segment(0, 3);
    if (jacobians[1]) Eigen::Map<RowMatrix>(jacobians[1], N, 3).row(k) = row.segment(3, 3);
    if (jacobians[2]) Eigen::Map<RowMatrix>(jacobians[2], N, n).row(k) = row.segment(6, n);
  }
  return true;
}

}  // namespace priortrack::costs
