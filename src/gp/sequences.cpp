#include "priortrack/gp/sequences.h"

#include <algorithm>
#include <numeric>
#include <string>

#include "priortrack/core/error.h"

namespace priortrack::gp {

std::vector<int> resolve_sequence_lengths(const std::vector<int>& lengths, int num_rows, const char* who,
                                          int min_length) {
  if (lengths.empty()) {
    if (num_rows < min_length)
      throw InvalidArgument(std::string(who) + ": expected at least " + std::to_string(min_length) +
                            " poses, found " + std::to_string(num_rows));
    return {num_rows};
  }
  long total = 0;
  for (std::size_t s = 0; s < lengths.size(); ++s) {
    if (lengths[s] < min_length)
      throw InvalidArgument(std::string(who) + ": expected every sequence to have at least " +
                            std::to_string(min_length) + " poses, found " + std::to_string(lengths[s]) +
                            " in sequence " + std::to_string(s));
    total += lengths[s];
  }
  if (total != num_rows)
    throw InvalidArgument(std::string(who) + ": expected sequence lengths summing to the " + std::to_string(num_rows) +
                          " pose rows, found a sum of " + std::to_string(total));
  return lengths;
}

Transitions make_transitions(const std::vector<int>& lengths, const std::vector<bool>& closed) {
  if (!closed.empty() && closed.size() != lengths.size())
    throw InvalidArgument("make_transitions: expected one closed flag per sequence (" + std::to_string(lengths.size()) +
                          "), found " + std::to_string(closed.size()));
  Transitions t;
  int row = 0;
  for (std::size_t s = 0; s < lengths.size(); ++s) {
    const int len = lengths[s];
    t.starts.push_back(row);
    for (int i = 0; i + 1 < len; ++i) {
      t.in.push_back(row + i);
      t.out.push_back(row + i + 1);
    }
    if (!closed.empty() && closed[s] && len >= 2) {
      t.in.push_back(row + len - 1);
      t.out.push_back(row);
    }
    row += len;
  }
  return t;
}

namespace {
std::vector<double> steps(const Eigen::Ref<const Eigen::MatrixXd>& X, const std::vector<int>& lengths,
                          std::vector<int>* rows) {
  std::vector<double> s;
  int row = 0;
  for (int len : lengths) {
    for (int i = 0; i + 1 < len; ++i) {
      s.push_back((X.row(row + i + 1) - X.row(row + i)).norm());
      if (rows) rows->push_back(row + i);
    }
    row += len;
  }
  return s;
}
}  // namespace

double median_step(const Eigen::Ref<const Eigen::MatrixXd>& X, const std::vector<int>& lengths_in) {
  const auto lengths = resolve_sequence_lengths(lengths_in, static_cast<int>(X.rows()), "median_step");
  std::vector<double> s = steps(X, lengths, nullptr);
  if (s.empty()) return 0.0;
  const std::size_t mid = s.size() / 2;
  std::nth_element(s.begin(), s.begin() + static_cast<long>(mid), s.end());
  if (s.size() % 2 == 1) return s[mid];
  const double upper = s[mid];
  const double lower = *std::max_element(s.begin(), s.begin() + static_cast<long>(mid));
  return 0.5 * (lower + upper);
}

std::vector<int> jump_steps(const Eigen::Ref<const Eigen::MatrixXd>& X, const std::vector<int>& lengths_in,
                            double factor) {
  if (!(factor > 0.0)) throw InvalidArgument("jump_steps: expected a positive factor, found " + std::to_string(factor));
  const auto lengths = resolve_sequence_lengths(lengths_in, static_cast<int>(X.rows()), "jump_steps");
  std::vector<int> rows;
  const std::vector<double> s = steps(X, lengths, &rows);
  const double threshold = factor * median_step(X, lengths);
  std::vector<int> jumps;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s[i] > threshold) jumps.push_back(rows[i]);
  return jumps;
}

int count_jumps(const Eigen::Ref<const Eigen::MatrixXd>& X, const std::vector<int>& lengths, double factor) {
  return static_cast<int>(jump_steps(X, lengths, factor).size());
}

}  // namespace priortrack::gp
