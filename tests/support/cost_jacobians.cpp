#include "support/cost_jacobians.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace priortrack::testing {
namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// One Evaluate call; `wanted[b]` says whether block b's Jacobian is asked for (nullptr if not).
struct Evaluation {
  bool ok = false;
  Eigen::VectorXd residuals;
  std::vector<RowMajor> jacobians;
};

Evaluation evaluate(const ceres::CostFunction& cost, const std::vector<Eigen::VectorXd>& blocks,
                    const std::vector<bool>& wanted) {
  Evaluation e;
  const int nr = cost.num_residuals();
  const auto& sizes = cost.parameter_block_sizes();
  std::vector<const double*> parameters;
  for (const auto& b : blocks) parameters.push_back(b.data());
  e.residuals = Eigen::VectorXd::Constant(nr, std::numeric_limits<double>::quiet_NaN());
  const bool any = std::find(wanted.begin(), wanted.end(), true) != wanted.end();
  std::vector<double*> pointers(blocks.size(), nullptr);
  e.jacobians.resize(blocks.size());
  for (size_t b = 0; b < blocks.size(); ++b) {
    if (!wanted[b]) continue;
    e.jacobians[b] = RowMajor::Constant(nr, sizes[b], std::numeric_limits<double>::quiet_NaN());
    pointers[b] = e.jacobians[b].data();
  }
  e.ok = cost.Evaluate(parameters.data(), e.residuals.data(), any ? pointers.data() : nullptr);
  return e;
}

std::string at(size_t block, Eigen::Index column) {
  return "block " + std::to_string(block) + " column " + std::to_string(column);
}

}  // namespace

::testing::AssertionResult cost_jacobians_match(const ceres::CostFunction& cost, const std::vector<Eigen::VectorXd>& blocks,
                                                const CostJacobianCheck& check) {
  const auto& sizes = cost.parameter_block_sizes();
  const int nr = cost.num_residuals();
  if (sizes.size() != blocks.size())
    return ::testing::AssertionFailure() << "the cost has " << sizes.size() << " parameter blocks, " << blocks.size() << " given";
  for (size_t b = 0; b < blocks.size(); ++b)
    if (blocks[b].size() != sizes[b])
      return ::testing::AssertionFailure() << "block " << b << " has " << blocks[b].size() << " values, the cost expects "
                                           << sizes[b];
  if (nr <= 0) return ::testing::AssertionFailure() << "the cost has " << nr << " residuals";

  const std::vector<bool> all(blocks.size(), true), none(blocks.size(), false);
  const Evaluation full = evaluate(cost, blocks, all);
  if (!full.ok) return ::testing::AssertionFailure() << "Evaluate with Jacobians returned false";
  if (!full.residuals.allFinite()) return ::testing::AssertionFailure() << "residuals not finite: " << full.residuals.transpose();
  for (size_t b = 0; b < blocks.size(); ++b)
    if (!full.jacobians[b].allFinite()) return ::testing::AssertionFailure() << "analytic Jacobian of block " << b << " not finite (or not written)";

  const double residual_scale = std::max(1.0, full.residuals.cwiseAbs().maxCoeff());
  const double same = 1e-12 * residual_scale;
  const Evaluation plain = evaluate(cost, blocks, none);
  if (!plain.ok) return ::testing::AssertionFailure() << "Evaluate without Jacobians returned false";
  if ((plain.residuals - full.residuals).cwiseAbs().maxCoeff() > same)
    return ::testing::AssertionFailure() << "residuals differ with and without Jacobians: " << full.residuals.transpose()
                                         << " vs " << plain.residuals.transpose();
  if (blocks.size() > 1) {
    for (size_t left_out = 0; left_out < blocks.size(); ++left_out) {
      std::vector<bool> wanted = all;
      wanted[left_out] = false;
      const Evaluation partial = evaluate(cost, blocks, wanted);
      if (!partial.ok) return ::testing::AssertionFailure() << "Evaluate returned false with block " << left_out << "'s Jacobian left out";
      if ((partial.residuals - full.residuals).cwiseAbs().maxCoeff() > same)
        return ::testing::AssertionFailure() << "residuals change when block " << left_out << "'s Jacobian is left out";
      for (size_t b = 0; b < blocks.size(); ++b) {
        if (b == left_out) continue;
        const double scale = std::max(1.0, full.jacobians[b].cwiseAbs().maxCoeff());
        if (!partial.jacobians[b].allFinite() || (partial.jacobians[b] - full.jacobians[b]).cwiseAbs().maxCoeff() > 1e-12 * scale)
          return ::testing::AssertionFailure() << "the Jacobian of block " << b << " changes when block " << left_out
                                               << "'s is left out";
      }
    }
  }

  // Central differences, column by column.
  constexpr double kRoundingFactor = 100.0;
  const double eps = std::numeric_limits<double>::epsilon();
  std::ostringstream worst_message;
  double worst_ratio = 0.0;  // error / allowed of the worst column
  for (size_t b = 0; b < blocks.size(); ++b) {
    for (Eigen::Index c = 0; c < blocks[b].size(); ++c) {
      std::vector<Eigen::VectorXd> plus = blocks, minus = blocks;
      const double step = check.step * std::max(1.0, std::abs(blocks[b][c]));
      plus[b][c] += step;
      minus[b][c] -= step;
      const Evaluation ep = evaluate(cost, plus, none), em = evaluate(cost, minus, none);
      if (!ep.ok || !em.ok)
        return ::testing::AssertionFailure() << "Evaluate returned false at a central-difference step of " << at(b, c);
      const Eigen::VectorXd numeric = (ep.residuals - em.residuals) / (2.0 * step);
      if (!numeric.allFinite())
        return ::testing::AssertionFailure() << "numeric Jacobian not finite at " << at(b, c) << ": " << numeric.transpose();
      const Eigen::VectorXd analytic = full.jacobians[b].col(c);
      Eigen::Index row = 0;
      const double error = (analytic - numeric).cwiseAbs().maxCoeff(&row);
      const double scale = std::max(analytic.cwiseAbs().maxCoeff(), numeric.cwiseAbs().maxCoeff());
      const double noise = kRoundingFactor * eps * residual_scale / step;
      const double allowed = check.tolerance * scale + noise;
      if (error > allowed && error / allowed > worst_ratio) {
        worst_ratio = error / allowed;
        worst_message.str("");
        worst_message << at(b, c) << " row " << row << ": analytic " << analytic[row] << ", numeric " << numeric[row]
                      << ", error " << error << " > " << allowed << " (tolerance " << check.tolerance << " x column scale "
                      << scale << " + rounding " << noise << ")";
      }
    }
  }
  if (worst_ratio > 0.0) return ::testing::AssertionFailure() << "worst Jacobian column: " << worst_message.str();
  return ::testing::AssertionSuccess();
}

}  // namespace priortrack::testing
