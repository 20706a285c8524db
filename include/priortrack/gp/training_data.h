// priortrack/gp/training_data.h — from pose sequences to the mean-subtracted training matrix.
//
// * Mean subtraction (ch. 5.1.1): the models see Y - mu, mu the mean training pose.
// * Subsampling (ch. 5.1.3, fig. 5.3): keeping every s-th frame of each sequence (frames 0, s,
//   2s, ...) is the simplest way to reduce N (the cost of learning is O(N^3)).
// * Cyclic sequences (ch. 6.1.3): "for each subject the first pose is replicated at the end of
//   the sequence to encourage cyclical paths in the latent space": each sequence gets one
//   more row, a copy of its first (kept) pose, with its own latent position that the dynamics
//   link to the last pose. The mean is computed before replication, from distinct frames.
// * Closed cycles (close_cycles): a sequence that ends where it began (a complete gait cycle)
//   gets the transition from its last pose back to its first (gp/sequences.h), so that the
//   dynamics loop instead of ending. Automatic by default: closed when the distance from the
//   last kept pose to the first is at most kClosureRatio times the sequence's median step
//   between kept poses (a cycle cut at its own period returns to within about one step), at
//   most half the farthest the sequence goes from its first pose, and no pose of its
//   middle half comes back as close (one cycle, not two); a file cut anywhere else is left
//   open. Not with replicate_first_pose, which links the end
//   to a copy of the first pose instead.
// * Constant columns (ch. 5.1.2): a pose coordinate that never varies has zero data variance,
//   and the uniform prior on its scale w_j lets w_j grow without bound (the learning
//   objective has no minimum). Remove such columns first (motion/pose_layout.h does this for
//   joint angles) or give the scales a weak Gaussian prior (SgplvmOptions /
//   GpdmOptions::w_prior_variance). constant_columns() finds them; with a W prior the learners
//   set them exactly to zero after mean subtraction, so that rounding residue is not modelled.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace priortrack::gp {

enum class CloseCycles { Automatic, Always, Never };

struct TrainingDataOptions {
  int subsample = 1;                  ///< keep every subsample-th frame of each sequence (>= 1)
  bool replicate_first_pose = false;  ///< cyclic sequences, ch. 6.1.3
  CloseCycles close_cycles = CloseCycles::Automatic;  ///< the loop transition of complete cycles (see above)
  static constexpr double kClosureRatio = 3.0;         ///< automatic: closure distance / median step
  /// False (and why, in *error) for settings out of range.
  bool IsValid(std::string* error = nullptr) const;
};

struct TrainingSet {
  Eigen::MatrixXd Y;                  ///< mean-subtracted training poses, N x D
  Eigen::VectorXd mean;               ///< mu, D
  std::vector<int> sequence_lengths;  ///< lengths after subsampling and replication
  std::vector<int> source_rows;       ///< for each row of Y, the row of the input it copies
  std::vector<bool> replica;          ///< true for the rows added by replicate_first_pose
  std::vector<bool> closed;           ///< per sequence: its last pose transitions back to its first
};

/// The closure distance of each sequence of `poses` (rows stacked by `lengths`) in units of its
/// median step between consecutive rows: |y_last - y_first| / median |y_t+1 - y_t| (infinite
/// for a sequence of fewer than 3 rows or one that never moves).
std::vector<double> closure_ratios(const Eigen::Ref<const Eigen::MatrixXd>& poses, const std::vector<int>& lengths);

/// "auto" | "always" | "never" (the CLI's --close-cycles, Python's close_cycles); throws
/// InvalidArgument naming what was expected.
CloseCycles parse_close_cycles(const std::string& name);

/// Builds the training set from `poses` (rows = poses, sequences stacked; empty lengths = one
/// sequence). Throws InvalidArgument for empty or non-finite data, bad lengths or subsample < 1.
TrainingSet make_training_set(const Eigen::Ref<const Eigen::MatrixXd>& poses, const std::vector<int>& sequence_lengths,
                              const TrainingDataOptions& options = {});

/// Columns whose standard deviation is at most relative_tolerance times the largest column
/// standard deviation (all columns when every one is constant).
std::vector<int> constant_columns(const Eigen::Ref<const Eigen::MatrixXd>& poses, double relative_tolerance = 1e-10);

/// The columns of `poses` not listed in `removed` (sorted or not), in their original order.
Eigen::MatrixXd remove_columns(const Eigen::Ref<const Eigen::MatrixXd>& poses, const std::vector<int>& removed);

}  // namespace priortrack::gp
