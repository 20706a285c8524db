#include "priortrack/track/pose_pieces.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "cost_support.h"
#include "priortrack/core/error.h"
#include "priortrack/track/latent_term_cost.h"

namespace priortrack::costs {

namespace {
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using detail::all_finite;
}  // namespace

// ---- PosePieces ----------------------------------------------------------------------------

std::optional<PosePieces> PosePieces::from_layout(const PoseLayout& layout) {
  const Skeleton& skeleton = layout.skeleton();
  const int D = layout.size(), nj = skeleton.num_joints();
  PosePieces p;
  p.piece_of_entry.assign(static_cast<size_t>(D), -1);
  std::vector<int> piece_of_joint(static_cast<size_t>(nj), -1);
  for (int i = 0; i < D; ++i) {
    const PoseEntry& e = layout.entry(i);
    if (e.kind == EntryKind::Position || e.joint < 0 || e.joint >= nj) return std::nullopt;
    const size_t j = static_cast<size_t>(e.joint);
    if (piece_of_joint[j] < 0) {
      piece_of_joint[j] = p.num_pieces();
      p.offset.push_back(i);
      p.size.push_back(0);
      p.joint.push_back(e.joint);
    } else if (piece_of_joint[j] != p.num_pieces() - 1) {
      return std::nullopt;  // this joint's entries are not consecutive
    }
    ++p.size.back();
    p.piece_of_entry[static_cast<size_t>(i)] = piece_of_joint[j];
  }
  p.chain.resize(static_cast<size_t>(nj));
  for (int j = 0; j < nj; ++j) {
    for (int a = j; a >= 0; a = skeleton.joint(a).parent)
      if (piece_of_joint[static_cast<size_t>(a)] >= 0) p.chain[static_cast<size_t>(j)].push_back(piece_of_joint[static_cast<size_t>(a)]);
    std::sort(p.chain[static_cast<size_t>(j)].begin(), p.chain[static_cast<size_t>(j)].end());
  }
  return p;
}

// ---- PosePiecesCost ------------------------------------------------------------------------

PosePiecesCost::PosePiecesCost(std::unique_ptr<ceres::CostFunction> inner, int pose_index, const PosePieces& pieces,
                               std::vector<int> used, const Eigen::VectorXd& base)
    : inner_(std::move(inner)), pose_index_(pose_index), pieces_(&pieces), used_(std::move(used)), y_(base) {
  const std::vector<int32_t>& sizes = inner_->parameter_block_sizes();
  if (pose_index_ < 0 || pose_index_ >= static_cast<int>(sizes.size()) || sizes[static_cast<size_t>(pose_index_)] != base.size())
    throw InvalidArgument("pose pieces: the inner cost's pose block does not have the base's " + std::to_string(base.size()) +
                          " entries");
  set_num_residuals(inner_->num_residuals());
  for (int b = 0; b < pose_index_; ++b) mutable_parameter_block_sizes()->push_back(sizes[static_cast<size_t>(b)]);
  for (int p : used_) mutable_parameter_block_sizes()->push_back(pieces.size[static_cast<size_t>(p)]);
  for (size_t b = static_cast<size_t>(pose_index_) + 1; b < sizes.size(); ++b) mutable_parameter_block_sizes()->push_back(sizes[b]);
  after_ = static_cast<int>(sizes.size()) - pose_index_ - 1;
  params_.resize(sizes.size());
  jacobians_.resize(sizes.size());
  J_pose_.resize(static_cast<size_t>(num_residuals()) * static_cast<size_t>(base.size()));
}

bool PosePiecesCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const int u = static_cast<int>(used_.size());
  for (int k = 0; k < u; ++k) {
    const int p = used_[static_cast<size_t>(k)];
    std::memcpy(y_.data() + pieces_->offset[static_cast<size_t>(p)], parameters[pose_index_ + k],
                static_cast<size_t>(pieces_->size[static_cast<size_t>(p)]) * sizeof(double));
  }
  for (int b = 0; b < pose_index_; ++b) params_[static_cast<size_t>(b)] = parameters[b];
  params_[static_cast<size_t>(pose_index_)] = y_.data();
  for (int b = 0; b < after_; ++b) params_[static_cast<size_t>(pose_index_ + 1 + b)] = parameters[pose_index_ + u + b];
  if (!jacobians) return inner_->Evaluate(params_.data(), residuals, nullptr);
  bool any_piece = false;
  for (int k = 0; k < u; ++k) any_piece = any_piece || jacobians[pose_index_ + k] != nullptr;
  for (int b = 0; b < pose_index_; ++b) jacobians_[static_cast<size_t>(b)] = jacobians[b];
  jacobians_[static_cast<size_t>(pose_index_)] = any_piece ? J_pose_.data() : nullptr;
  for (int b = 0; b < after_; ++b) jacobians_[static_cast<size_t>(pose_index_ + 1 + b)] = jacobians[pose_index_ + u + b];
  if (!inner_->Evaluate(params_.data(), residuals, jacobians_.data())) return false;
  if (!any_piece) return true;
  const Eigen::Index rows = num_residuals(), D = y_.size();
  Eigen::Map<const RowMatrix> J(J_pose_.data(), rows, D);
  for (int k = 0; k < u; ++k) {
    if (!jacobians[pose_index_ + k]) continue;
    const int p = used_[static_cast<size_t>(k)];
    const int n = pieces_->size[static_cast<size_t>(p)];
    Eigen::Map<RowMatrix>(jacobians[pose_index_ + k], rows, n) = J.middleCols(pieces_->offset[static_cast<size_t>(p)], n);
  }
  return true;
}

// ---- PosePrediction ------------------------------------------------------------------------

PosePrediction::PosePrediction(const gp::PosePrior& prior)
    : prior_(&prior),
      ws_(prior),
      x_(prior.latent_dim()) {}

bool PosePrediction::update(const double* x, bool need_jacobian) {
  const int d = prior_->latent_dim();
  const bool same = have_ && std::memcmp(x_.data(), x, static_cast<size_t>(d) * sizeof(double)) == 0;
  if (same && (have_jacobian_ || !need_jacobian)) return std::isfinite(var_) && var_ > 0;
  if (same) {
    // The values at this x are there (a residual-only evaluation before): only the Jacobians.
    prior_->predict_jacobians(x_, ws_, var_, &ws_.J_mean_x, &ws_.J_var_x);
    have_jacobian_ = true;
    return std::isfinite(var_) && var_ > 0;
  }
  if (!all_finite(x, d)) return false;
  std::memcpy(x_.data(), x, static_cast<size_t>(d) * sizeof(double));
  var_ = prior_->predict(x_, ws_, ws_.mean, need_jacobian ? &ws_.J_mean_x : nullptr, need_jacobian ? &ws_.J_var_x : nullptr);
  have_ = true;
  have_jacobian_ = need_jacobian;
  return std::isfinite(var_) && var_ > 0 && ws_.mean.allFinite();
}

// ---- PosePieceCost -------------------------------------------------------------------------

PosePieceCost::PosePieceCost(PosePrediction* prediction, int offset, int size)
    : prediction_(prediction), offset_(offset), size_(size) {
  const gp::PosePrior& prior = prediction->prior();
  if (offset < 0 || size < 1 || offset + size > prior.pose_dim())
    throw InvalidArgument("pose piece: entries " + std::to_string(offset) + ".." + std::to_string(offset + size - 1) +
                          " are outside the prior's " + std::to_string(prior.pose_dim()) + " pose entries");
  set_num_residuals(size);
  mutable_parameter_block_sizes()->push_back(prior.latent_dim());
  mutable_parameter_block_sizes()->push_back(size);
}

bool PosePieceCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const gp::PosePrior& prior = prediction_->prior();
  const int d = prior.latent_dim();
  if (!all_finite(parameters[1], size_)) return false;
  if (!prediction_->update(parameters[0], jacobians && jacobians[0])) return false;
  const double var = prediction_->variance(), sigma = std::sqrt(var);
  const auto W = prior.scales().segment(offset_, size_);
  Eigen::Map<const Eigen::VectorXd> y(parameters[1], size_);
  Eigen::Map<Eigen::VectorXd> r(residuals, size_);
  r = W.cwiseProduct(y - prediction_->mean().segment(offset_, size_)) / sigma;
  if (!r.allFinite()) return false;
  if (!jacobians) return true;
  if (jacobians[0]) {
    // As PosePriorCost: dr/dx = -W dmu/dx / sigma - r / (2 var) dvar/dx.
    Eigen::Map<RowMatrix> J(jacobians[0], size_, d);
    J = -(W.asDiagonal() * prediction_->J_mean().middleRows(offset_, size_)) / sigma -
        (r / (2.0 * var)) * prediction_->J_var().transpose();
  }
  if (jacobians[1]) {
    Eigen::Map<RowMatrix> J(jacobians[1], size_, size_);
    J.setZero();
    J.diagonal() = W / sigma;
  }
  return true;
}

// ---- assembly helpers ---------------------------------------------------------------------

std::optional<ceres::SparseLinearAlgebraLibraryType> sparse_cholesky_library() {
  for (ceres::SparseLinearAlgebraLibraryType t : {ceres::SUITE_SPARSE, ceres::EIGEN_SPARSE})
    if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(t)) return t;
  return std::nullopt;
}

PieceEntry piece_entry(const PosePieces* pieces, double* y, int i) {
  if (!pieces) return {y, i};
  const int off = pieces->offset[static_cast<size_t>(pieces->piece_of_entry.at(static_cast<size_t>(i)))];
  return {y + off, i - off};
}

std::vector<std::pair<double*, int>> pose_blocks(const PosePieces* pieces, Eigen::VectorXd& y) {
  if (!pieces) return {{y.data(), static_cast<int>(y.size())}};
  std::vector<std::pair<double*, int>> out;
  for (int p = 0; p < pieces->num_pieces(); ++p)
    out.emplace_back(y.data() + pieces->offset[static_cast<size_t>(p)], pieces->size[static_cast<size_t>(p)]);
  return out;
}

ceres::ResidualBlockId add_on_pieces(ceres::Problem* problem, const PosePieces& pieces, std::unique_ptr<ceres::CostFunction> inner,
                                     ceres::LossFunction* loss, double* z, double* phi, Eigen::VectorXd& y, int joint,
                                     const std::vector<double*>& extra) {
  if (joint < 0 || joint >= static_cast<int>(pieces.chain.size()))
    throw InvalidArgument("pose pieces: joint " + std::to_string(joint) + " is not a joint of the layout's skeleton");
  std::vector<int> used = pieces.chain[static_cast<size_t>(joint)];
  std::vector<double*> blocks = {z, phi};
  for (int p : used) blocks.push_back(y.data() + pieces.offset[static_cast<size_t>(p)]);
  blocks.insert(blocks.end(), extra.begin(), extra.end());
  return problem->AddResidualBlock(new PosePiecesCost(std::move(inner), 2, pieces, std::move(used), y), loss, blocks);
}

void add_pose_prior_on_pieces(ceres::Problem* problem, const PosePieces& pieces, PosePrediction* prediction, double* x,
                              double* y, double robust_scale) {
  for (int p = 0; p < pieces.num_pieces(); ++p) {
    const int off = pieces.offset[static_cast<size_t>(p)];
    ceres::LossFunction* loss = robust_scale > 0 ? new ceres::CauchyLoss(robust_scale) : nullptr;
    problem->AddResidualBlock(new PosePieceCost(prediction, off, pieces.size[static_cast<size_t>(p)]), loss, x, y + off);
  }
  problem->AddResidualBlock(new LatentTermCost(prediction), nullptr, x);
}

}  // namespace priortrack::costs
