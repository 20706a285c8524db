#include "priortrack/pca/phase_spline.h"

#include <Eigen/LU>
#include <cmath>
#include <string>

#include "priortrack/core/error.h"

namespace priortrack::pca {

PhaseSpline::PhaseSpline(const Eigen::MatrixXd& samples, PhaseBoundary boundary)
    : boundary_(boundary), num_samples_(static_cast<int>(samples.rows())) {
  const int m = num_samples_;
  const int min_rows = boundary == PhaseBoundary::Periodic ? 3 : 2;
  if (m < min_rows)
    throw InvalidArgument("phase spline: expected at least " + std::to_string(min_rows) + " samples, found " +
                          std::to_string(m));
  if (!samples.allFinite()) throw InvalidArgument("phase spline: the samples hold a non-finite value");
  h_ = 1.0 / (m - 1);
  const double rhs_scale = 6.0 / (h_ * h_);
  if (boundary == PhaseBoundary::Periodic) {
    const int k = m - 1;  // knots 0 .. M-2, period 1
    values_ = samples.topRows(k);
    values_.row(0) = 0.5 * (samples.row(0) + samples.row(m - 1));
    // Cyclic tridiagonal system; K <= a few hundred, so a dense LU solved once is simplest.
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(k, k);
    Eigen::MatrixXd rhs(k, values_.cols());
    for (int i = 0; i < k; ++i) {
      const int prev = (i + k - 1) % k, next = (i + 1) % k;
      a(i, i) += 4.0;
      a(i, prev) += 1.0;
      a(i, next) += 1.0;
      rhs.row(i) = rhs_scale * (values_.row(prev) - 2.0 * values_.row(i) + values_.row(next));
    }
    second_ = a.partialPivLu().solve(rhs);
  } else {
    values_ = samples;
    second_ = Eigen::MatrixXd::Zero(m, samples.cols());
    if (m > 2) {
      const int n = m - 2;  // interior knots
      Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
      Eigen::MatrixXd rhs(n, samples.cols());
      for (int i = 0; i < n; ++i) {
        a(i, i) = 4.0;
        if (i > 0) a(i, i - 1) = 1.0;
        if (i + 1 < n) a(i, i + 1) = 1.0;
        rhs.row(i) = rhs_scale * (samples.row(i) - 2.0 * samples.row(i + 1) + samples.row(i + 2));
      }
      second_.middleRows(1, n) = a.partialPivLu().solve(rhs);
    }
  }
}

double PhaseSpline::reduce_phase(double mu) const noexcept {
  if (boundary_ == PhaseBoundary::Periodic) return mu - std::floor(mu);
  return mu < 0.0 ? 0.0 : (mu > 1.0 ? 1.0 : mu);
}

PhaseSpline::Weights PhaseSpline::weights(double mu) const {
  if (!std::isfinite(mu)) throw InvalidArgument("phase spline: phase is not finite");
  if (values_.rows() == 0) throw InvalidArgument("phase spline: evaluated before it was built");
  const int knots = static_cast<int>(values_.rows());
  const int intervals = boundary_ == PhaseBoundary::Periodic ? knots : knots - 1;
  const bool clamped = boundary_ == PhaseBoundary::Natural && (mu < 0.0 || mu > 1.0);
  const double u = reduce_phase(mu);
  int k = static_cast<int>(std::floor(u / h_));
  if (k >= intervals) k = intervals - 1;
  if (k < 0) k = 0;
  double t = (u - k * h_) / h_;
  t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
  Weights w;
  w.k0 = k;
  w.k1 = (k + 1) % knots;
  if (boundary_ == PhaseBoundary::Natural) w.k1 = k + 1;
  const double s = 1.0 - t, h2 = h_ * h_ / 6.0;
  w.a = s;
  w.b = t;
  w.c = h2 * (s * s * s - s);
  w.d = h2 * (t * t * t - t);
  if (!clamped) {
    w.da = -1.0 / h_;
    w.db = 1.0 / h_;
    w.dc = -h_ / 6.0 * (3.0 * s * s - 1.0);
    w.dd = h_ / 6.0 * (3.0 * t * t - 1.0);
  }
  return w;
}

void PhaseSpline::evaluate(double mu, Eigen::VectorXd* value, Eigen::VectorXd* derivative) const {
  value->resize(values_.cols());
  evaluate_columns(mu, 0, static_cast<int>(values_.cols()), *value, derivative);
}

void PhaseSpline::evaluate_columns(double mu, int first, int count, Eigen::Ref<Eigen::VectorXd> value,
                                   Eigen::VectorXd* derivative) const {
  if (first < 0 || count < 0 || first + count > values_.cols() || value.size() != count)
    throw InvalidArgument("phase spline: column block [" + std::to_string(first) + ", " + std::to_string(first + count) +
                          ") outside the " + std::to_string(values_.cols()) + " columns");
  const Weights w = weights(mu);
  const auto v0 = values_.row(w.k0).segment(first, count).transpose();
  const auto v1 = values_.row(w.k1).segment(first, count).transpose();
  const auto s0 = second_.row(w.k0).segment(first, count).transpose();
  const auto s1 = second_.row(w.k1).segment(first, count).transpose();
  value = w.a * v0 + w.b * v1 + w.c * s0 + w.d * s1;
  if (derivative) *derivative = w.da * v0 + w.db * v1 + w.dc * s0 + w.dd * s1;
}

}  // namespace priortrack::pca
