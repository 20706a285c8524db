#include "gp/learn_common.h"

#include <cmath>

#include "priortrack/core/error.h"
#include "priortrack/gp/training_data.h"

namespace priortrack::gp::detail {

void require_no_constant_columns(const Eigen::Ref<const Eigen::MatrixXd>& Y, double tolerance, double w_prior_variance,
                                 const char* who) {
  if (w_prior_variance > 0) return;
  const std::vector<int> constant = constant_columns(Y, tolerance);
  if (constant.empty()) return;
  std::string list;
  for (std::size_t i = 0; i < constant.size() && i < 12; ++i) list += (i ? ", " : "") + std::to_string(constant[i]);
  if (constant.size() > 12) list += ", ...";
  throw InvalidArgument(std::string(who) + ": expected pose columns that vary, found " + std::to_string(constant.size()) +
                        " constant column(s) (" + list +
                        "); remove constant pose dimensions before learning (thesis ch. 5.1.2) or set a Gaussian "
                        "prior on the scales (w_prior_variance > 0)");
}

void zero_constant_columns(Eigen::MatrixXd& Y, double tolerance) {
  for (int c : constant_columns(Y, tolerance)) Y.col(c).setZero();
}

Eigen::MatrixXd gather_rows(const Eigen::Ref<const Eigen::MatrixXd>& M, const std::vector<int>& rows) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), M.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = M.row(rows[i]);
  return out;
}

void accumulate_summary(LearnSummary& total, const LearnSummary& next, bool first) {
  if (first) {
    total = next;
    return;
  }
  total.iterations += next.iterations;
  total.evaluations += next.evaluations;
  total.seconds += next.seconds;
  total.final_objective = next.final_objective;
  total.gradient_norm = next.gradient_norm;
  total.converged = next.converged;
  total.usable = total.usable && next.usable;
  total.message = next.message;
}

void require_usable(const LearnSummary& summary, bool parameters_finite, const char* who) {
  if (!summary.usable || !parameters_finite || !std::isfinite(summary.final_objective))
    throw Error(std::string(who) + ": learning failed: " + summary.message);
}

}  // namespace priortrack::gp::detail
