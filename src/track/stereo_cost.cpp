#include "priortrack/track/stereo_cost.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "cost_support.h"

namespace priortrack::costs {

using detail::add_volume_row;
using detail::cauchy_psi;
using detail::zero_frame_jacobians;

bool StereoCostOptions::IsValid(std::string* error) const {
  return detail::valid_robust_term(weight, sigma, cauchy_scale, "sigma", error);
}

StereoCost::StereoCost(FrameKinematics* frame, const BodyVolume* volume, std::vector<Eigen::Vector3d> points,
                       const StereoCostOptions& options)
    : frame_(frame), volume_(volume), points_(std::move(points)), opt_(options) {
  if (std::string why; !options.IsValid(&why)) throw InvalidArgument("stereo term: " + why);
  const int N = static_cast<int>(points_.size());
  scale_ = N > 0 ? std::sqrt(opt_.weight / N) : 0.0;
  set_num_residuals(std::max(1, N));
  mutable_parameter_block_sizes()->push_back(3);
  mutable_parameter_block_sizes()->push_back(3);
  mutable_parameter_block_sizes()->push_back(frame->body().pose_block_size());
}

bool StereoCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  if (!frame_->update(parameters[0], parameters[1], parameters[2], jacobians != nullptr)) return false;
  const int N = static_cast<int>(points_.size());
  const int n = frame_->body().pose_block_size();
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
  Eigen::RowVectorXd row(6 + n);
  const double inv = 1.0 / (opt_.sigma * posed.level);
  for (int k = 0; k < N; ++k) {
    if (jacobians) gradient_.reset(nj);
    const double e = posed.stereo_residual(points_[static_cast<size_t>(k)], nullptr, nullptr,
                                           jacobians ? &gradient_ : nullptr);
    double dpsi = 0;
    residuals[k] = scale_ * cauchy_psi(e * inv, opt_.cauchy_scale, &dpsi);
    if (!jacobians) continue;
    row.setZero();
    add_volume_row(gradient_, ws, twists_, scale_ * dpsi * inv, &row);
    if (jacobians[0]) Eigen::Map<RowMatrix>(jacobians[0], N, 3).row(k) = row.segment(0, 3);
    if (jacobians[1]) Eigen::Map<RowMatrix>(jacobians[1], N, 3).row(k) = row.segment(3, 3);
    if (jacobians[2]) Eigen::Map<RowMatrix>(jacobians[2], N, n).row(k) = row.segment(6, n);
  }
  return true;
}

BodyVolume stereo_volume(BodyVolume volume, double sharpness) {
  if (sharpness > 0)
    for (Metaball& m : volume.metaballs) m.sharpness = sharpness;
  return volume;
}

std::vector<std::vector<Eigen::Vector3d>> shuffled_stereo_points(std::span<const StereoSequence> clouds,
                                                                 const std::vector<int>& frames, unsigned seed) {
  std::vector<std::vector<Eigen::Vector3d>> out(frames.size());
  for (size_t s = 0; s < frames.size(); ++s) {
    const size_t f = static_cast<size_t>(frames[s]);
    std::vector<Eigen::Vector3d>& pts = out[s];
    for (const StereoSequence& seq : clouds)
      if (f < seq.frames.size()) pts.insert(pts.end(), seq.frames[f].points.begin(), seq.frames[f].points.end());
    std::mt19937 rng(seed * 7919u + static_cast<unsigned>(f) * 31u);
    std::shuffle(pts.begin(), pts.end(), rng);
  }
  return out;
}

std::vector<Eigen::Vector3d> gated_stereo_points(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& root,
                                                 double gate_mm, int max_points) {
  std::vector<Eigen::Vector3d> out;
  const double gate2 = gate_mm * gate_mm;
  for (const Eigen::Vector3d& p : points) {
    if (static_cast<int>(out.size()) >= max_points) break;
    if ((p - root).squaredNorm() <= gate2) out.push_back(p);
  }
  return out;
}

}  // namespace priortrack::costs
