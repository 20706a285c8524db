// priortrack/track/pose_pieces.h — a frame's pose vector y as one parameter block per joint, so
// that the window solve can use the sparsity of the tracking objective.
//
// With y as one D-vector block, Ceres treats every block that touches y as dense in y: the pose
// prior's D whitened residuals (whose y-Jacobian is diagonal) make the normal equations' y-y
// block a dense D x D matrix, and forming and factorising it costs O(D^3) per frame and
// iteration. With one block per joint (the joint's consecutive entries of the reduced layout),
//   - a keypoint's residual touches only the joints on its chain (ancestors and itself),
//   - the pose prior is one residual block per joint (W_i (y_i - mu_i(x)) / sigma(x) over the
//     joint's entries: separable given x) plus the latent term on x,
// so the normal equations are block-sparse and a sparse Cholesky solves them in about linear
// time in D. The blocks alias disjoint ranges of the frame's y (no copies): Ceres writes the
// solution straight into y. The mathematics is that of the whole-block solve.
//
// Applies to angular layouts whose joints' entries are consecutive (every layout priortrack
// builds); PosePieces::from_layout returns nullopt otherwise and the tracker keeps one block.
// Thread-safety: as body_model.h (mutable workspaces; one thread per cost object).
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "priortrack/gp/pose_prior.h"
#include "priortrack/motion/pose_layout.h"

namespace priortrack::costs {

/// The per-joint blocks of a reduced pose vector.
struct PosePieces {
  std::vector<int> offset, size, joint;  ///< per piece: first entry, entry count, skeleton joint
  std::vector<int> piece_of_entry;       ///< per reduced entry
  std::vector<std::vector<int>> chain;   ///< per skeleton joint: pieces of its ancestors and itself, ascending
  int num_pieces() const { return static_cast<int>(offset.size()); }
  /// Null when the layout is not angular (Positions) or a joint's entries are not consecutive.
  static std::optional<PosePieces> from_layout(const PoseLayout& layout);
};

/// Exposes an inner cost whose parameter block `pose_index` is the whole pose vector (D values)
/// as one block per piece in `used` (the pieces the inner cost depends on; the other entries
/// are held at `base`, so they must not change its value). Parameter blocks: the inner ones
/// before `pose_index`, the used pieces (in `used` order), then the inner ones after it.
class PosePiecesCost final : public ceres::CostFunction {
 public:
  PosePiecesCost(std::unique_ptr<ceres::CostFunction> inner, int pose_index, const PosePieces& pieces,
                 std::vector<int> used, const Eigen::VectorXd& base);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  int pose_index_;
  const PosePieces* pieces_;
  std::vector<int> used_;
  int after_ = 0;  ///< inner blocks after the pose block
  mutable Eigen::VectorXd y_;
  mutable std::vector<double> J_pose_;
  mutable std::vector<const double*> params_;
  mutable std::vector<double*> jacobians_;
};

/// mu_Y(x), sigma^2(x) and their Jacobians, cached on x: the per-piece prior blocks of a frame
/// share one kernel evaluation.
class PosePrediction {
 public:
  explicit PosePrediction(const gp::PosePrior& prior);
  /// Recomputes when x differs from the cached one or a Jacobian is needed and missing; false
  /// when x or the prediction is not finite.
  bool update(const double* x, bool need_jacobian);
  const gp::PosePrior& prior() const { return *prior_; }
  double variance() const { return var_; }
  const Eigen::VectorXd& mean() const { return ws_.mean; }
  const Eigen::MatrixXd& J_mean() const { return ws_.J_mean_x; }  ///< D x d
  const Eigen::VectorXd& J_var() const { return ws_.J_var_x; }    ///< d

 private:
  const gp::PosePrior* prior_;
  gp::PosePrior::Workspace ws_;  ///< also holds the cached mean and Jacobians
  Eigen::VectorXd x_;
  double var_ = 0;
  bool have_ = false, have_jacobian_ = false;
};

/// The whitened residuals W_i (y_i - mu_i(x)) / sigma(x) of one piece's entries i; blocks
/// [x, y_piece]. With LatentTermCost on x, the pieces of a frame sum to PosePriorCost.
class PosePieceCost final : public ceres::CostFunction {
 public:
  PosePieceCost(PosePrediction* prediction, int offset, int size);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  PosePrediction* prediction_;
  int offset_, size_;
};

// ---- assembly helpers (the window solves and the proportion batch) ----

/// The sparse library for the pieces' normal equations (SuiteSparse, else Eigen), or none.
std::optional<ceres::SparseLinearAlgebraLibraryType> sparse_cholesky_library();

/// Parameter block and index of pose entry i of the frame whose pose vector starts at y: in its
/// piece, or in y itself when `pieces` is null (one block).
struct PieceEntry {
  double* block;
  int index;
};
PieceEntry piece_entry(const PosePieces* pieces, double* y, int i);

/// The frame's pose blocks (start, size): its pieces, or y whole when `pieces` is null.
std::vector<std::pair<double*, int>> pose_blocks(const PosePieces* pieces, Eigen::VectorXd& y);

/// The keypoint cost `inner` (blocks z, phi, pose, then `extra`) of skeleton joint `joint`, added
/// on the pieces of the joint's chain in y (the frame's pose vector, which also gives the
/// entries held fixed). InvalidArgument when `joint` is not a joint of the layout's skeleton.
ceres::ResidualBlockId add_on_pieces(ceres::Problem* problem, const PosePieces& pieces, std::unique_ptr<ceres::CostFunction> inner,
                                     ceres::LossFunction* loss, double* z, double* phi, Eigen::VectorXd& y, int joint,
                                     const std::vector<double*>& extra = {});

/// The pose prior of a frame (x, y): one PosePieceCost per piece and the latent term, all on
/// `prediction` (which must outlive the problem). `robust_scale` > 0: each piece's whitened
/// residuals under a Cauchy loss of that scale (a joint far off the prior's prediction costs
/// log-like, not quadratically: TrackerOptions::robust_prior_scale).
void add_pose_prior_on_pieces(ceres::Problem* problem, const PosePieces& pieces, PosePrediction* prediction, double* x,
                              double* y, double robust_scale = 0.0);

}  // namespace priortrack::costs
