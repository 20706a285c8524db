#include "priortrack/gp/training_data.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "priortrack/core/error.h"
#include "priortrack/gp/sequences.h"

namespace priortrack::gp {

bool TrainingDataOptions::IsValid(std::string* error) const {
  if (subsample < 1) return invalid_option(error, "subsample must be >= 1, found " + std::to_string(subsample));
  return true;
}

namespace {
/// Rows start..start+len-1 go round once: the last returns near the first (relative to how far
/// the sequence goes from it), and no row of the middle half comes back as close (a sequence
/// of two cycles passes its start half-way, nearer than its end: closing it would link its end to a start it
/// already revisits).
bool one_cycle(const Eigen::MatrixXd& poses, int start, int len) {
  double farthest = 0, middle_nearest = std::numeric_limits<double>::infinity();
  for (int i = 1; i < len; ++i) {
    const double d = (poses.row(start + i) - poses.row(start)).norm();
    farthest = std::max(farthest, d);
    if (4 * i >= len && 4 * i <= 3 * len) middle_nearest = std::min(middle_nearest, d);
  }
  const double closure = (poses.row(start + len - 1) - poses.row(start)).norm();
  return closure <= 0.5 * farthest && middle_nearest > closure;
}
}  // namespace

TrainingSet make_training_set(const Eigen::Ref<const Eigen::MatrixXd>& poses, const std::vector<int>& lengths_in,
                              const TrainingDataOptions& options) {
  if (poses.rows() == 0 || poses.cols() == 0)
    throw InvalidArgument("training data: expected a non-empty pose matrix, found " + std::to_string(poses.rows()) + "x" +
                          std::to_string(poses.cols()));
  if (!poses.allFinite()) throw InvalidArgument("training data: the pose matrix contains NaN or infinite values");
  if (std::string why; !options.IsValid(&why)) throw InvalidArgument("training data: " + why);
  const auto lengths = resolve_sequence_lengths(lengths_in, static_cast<int>(poses.rows()), "training data");

  TrainingSet set;
  std::vector<int> kept;  // distinct frames, in order
  int row = 0;
  for (int len : lengths) {
    int n = 0;
    const int first = static_cast<int>(kept.size());
    for (int i = 0; i < len; i += options.subsample, ++n) kept.push_back(row + i);
    set.sequence_lengths.push_back(n);
    if (options.replicate_first_pose) {
      set.source_rows.insert(set.source_rows.end(), kept.begin() + first, kept.end());
      set.source_rows.push_back(kept[first]);
      set.replica.insert(set.replica.end(), static_cast<std::size_t>(n), false);
      set.replica.push_back(true);
      ++set.sequence_lengths.back();
    }
    row += len;
  }
  if (!options.replicate_first_pose) {
    set.source_rows = kept;
    set.replica.assign(kept.size(), false);
  }
  set.mean = Eigen::VectorXd::Zero(poses.cols());
  for (int r : kept) set.mean += poses.row(r).transpose();
  set.mean /= static_cast<double>(kept.size());
  set.Y.resize(static_cast<Eigen::Index>(set.source_rows.size()), poses.cols());
  for (std::size_t i = 0; i < set.source_rows.size(); ++i)
    set.Y.row(static_cast<Eigen::Index>(i)) = poses.row(set.source_rows[i]) - set.mean.transpose();
  // Closed cycles, judged on the kept poses (the rows of Y: the mean does not change distances).
  set.closed.assign(set.sequence_lengths.size(), false);
  if (!options.replicate_first_pose && options.close_cycles != CloseCycles::Never) {
    const std::vector<double> ratio = closure_ratios(set.Y, set.sequence_lengths);
    int start = 0;
    for (std::size_t s = 0; s < ratio.size(); ++s) {
      const int len = set.sequence_lengths[s];
      set.closed[s] = len >= 3 && (options.close_cycles == CloseCycles::Always ||
                                   (ratio[s] <= TrainingDataOptions::kClosureRatio && one_cycle(set.Y, start, len)));
      start += len;
    }
  }
  return set;
}

std::vector<double> closure_ratios(const Eigen::Ref<const Eigen::MatrixXd>& poses, const std::vector<int>& lengths_in) {
  const auto lengths = resolve_sequence_lengths(lengths_in, static_cast<int>(poses.rows()), "closure_ratios");
  std::vector<double> out;
  int row = 0;
  for (int len : lengths) {
    double ratio = std::numeric_limits<double>::infinity();
    if (len >= 3) {
      const double median = median_step(poses.middleRows(row, len), {});
      if (median > 0) ratio = (poses.row(row + len - 1) - poses.row(row)).norm() / median;
    }
    out.push_back(ratio);
    row += len;
  }
  return out;
}

CloseCycles parse_close_cycles(const std::string& name) {
  if (name == "auto") return CloseCycles::Automatic;
  if (name == "always") return CloseCycles::Always;
  if (name == "never") return CloseCycles::Never;
  throw InvalidArgument("close_cycles: expected 'auto', 'always' or 'never', found '" + name + "'");
}

std::vector<int> constant_columns(const Eigen::Ref<const Eigen::MatrixXd>& poses, double relative_tolerance) {
  std::vector<int> out;
  if (poses.rows() == 0) return out;
  const Eigen::RowVectorXd mean = poses.colwise().mean();
  const Eigen::RowVectorXd sd = ((poses.rowwise() - mean).colwise().squaredNorm() / static_cast<double>(poses.rows()))
                                    .cwiseSqrt();
  const double largest = sd.size() ? sd.maxCoeff() : 0.0;
  for (Eigen::Index j = 0; j < sd.size(); ++j)
    if (sd[j] <= relative_tolerance * largest || largest == 0.0) out.push_back(static_cast<int>(j));
  return out;
}

Eigen::MatrixXd remove_columns(const Eigen::Ref<const Eigen::MatrixXd>& poses, const std::vector<int>& removed) {
  std::vector<bool> drop(static_cast<std::size_t>(poses.cols()), false);
  for (int c : removed) {
    if (c < 0 || c >= poses.cols())
      throw InvalidArgument("remove_columns: expected column indices in [0, " + std::to_string(poses.cols()) +
                            "), found " + std::to_string(c));
    drop[static_cast<std::size_t>(c)] = true;
  }
  const auto keep = static_cast<Eigen::Index>(std::count(drop.begin(), drop.end(), false));
  Eigen::MatrixXd out(poses.rows(), keep);
  Eigen::Index k = 0;
  for (Eigen::Index c = 0; c < poses.cols(); ++c)
    if (!drop[static_cast<std::size_t>(c)]) out.col(k++) = poses.col(c);
  return out;
}

}  // namespace priortrack::gp
