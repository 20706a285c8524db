// priortrack/gp/sequences.h — several training motions stacked in one pose matrix.
//
// The GP models take all training poses as one N x D matrix Y (rows = poses) together with
// the lengths of the sequences it stacks (ch. 6.1: "one simply concatenates all the input
// sequences, ignoring temporal transitions from the end of one sequence to the beginning of
// the next"). For the first-order dynamics of eq. 6.9:
//
//   X_in  = every latent position except the last of each sequence,
//   X_out = every latent position except the first of each sequence,
//
// so that row t of X_out follows row t of X_in in time. An empty lengths vector means one
// sequence of all N rows. A *closed* sequence (a complete cycle of a periodic motion, e.g. one
// gait cycle from `priortrack cycles`) has one more transition, from its last row back to its
// first: the frame after a cycle's last is the next cycle's first, which repeats the first.
// Without it the end of every training cycle is a dead end of the learned dynamics, whose mean
// there predicts the end again (a tracker's latent then stalls at that phase).
//
// Smoothness of a learned embedding (ch. 5.1.4, fig. 6.2, figs. 7.14-7.15) is summarised by
// the jumps: consecutive latent steps |x_t+1 - x_t| within a sequence that are longer than
// `factor` (5) times the median such step over all sequences.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace priortrack::gp {

/// `lengths` checked against `num_rows` (every length >= min_length, sum == num_rows);
/// empty -> {num_rows}. Throws InvalidArgument naming `who` and the mismatch.
std::vector<int> resolve_sequence_lengths(const std::vector<int>& lengths, int num_rows, const char* who,
                                          int min_length = 1);

/// Row indices of the first-order transitions: X_in = X(in, :), X_out = X(out, :).
struct Transitions {
  std::vector<int> in;
  std::vector<int> out;
  std::vector<int> starts;  ///< first row of each sequence (the x_1 that gets a Gaussian prior)
};
/// `closed` (empty: none) has one flag per sequence; a closed one adds the transition from its
/// last row to its first.
Transitions make_transitions(const std::vector<int>& lengths, const std::vector<bool>& closed = {});

/// Median of |x_t+1 - x_t| over consecutive rows within each sequence (0 if there are none).
double median_step(const Eigen::Ref<const Eigen::MatrixXd>& X, const std::vector<int>& lengths);

/// Rows t such that the step t -> t+1 (same sequence) is longer than factor * median_step.
std::vector<int> jump_steps(const Eigen::Ref<const Eigen::MatrixXd>& X, const std::vector<int>& lengths,
                            double factor = 5.0);

/// jump_steps(X, lengths, factor).size().
int count_jumps(const Eigen::Ref<const Eigen::MatrixXd>& X, const std::vector<int>& lengths, double factor = 5.0);

}  // namespace priortrack::gp
