// priortrack/pca/phase_spline.h — smooth functions of the phase mu through M samples, with
// their derivative d/dmu (thesis ch. 4.1, eq. 4.3; ch. 4.2.1, eq. 4.9).
//
// A motion vector holds M poses at the phases mu_n = n / (M - 1) (eq. 4.3). The tracker needs
// the pose, and d pose / d mu (eq. 4.9: d theta_j / d mu = sum_i x_i d Theta_ij / d mu), at any
// phase. The thesis evaluates d Theta / d mu by finite differences; here every column of a
// sample matrix V (M x C, row n at mu_n) is interpolated by a cubic spline, which has an exact
// derivative:
//
//   on [mu_k, mu_k+1], h = 1 / (M - 1), t = (mu - mu_k) / h,
//     f(mu)  = (1 - t) V_k + t V_k+1 + h^2 / 6 [((1 - t)^3 - (1 - t)) S_k + (t^3 - t) S_k+1]
//     f'(mu) = (V_k+1 - V_k) / h + h / 6 [-(3 (1 - t)^2 - 1) S_k + (3 t^2 - 1) S_k+1]
//
// with S the second derivatives at the knots, solved once from
//   S_k-1 + 4 S_k + S_k+1 = 6 / h^2 (V_k-1 - 2 V_k + V_k+1).
//
//  * Periodic (cycles: walk, run). Sample M - 1 is the start of the next cycle (the next heel
//    strike), so the knots are n = 0 .. M - 2 with period 1 and V_0 := (V_0 + V_M-1) / 2 closes
//    the cycle; the equations wrap around (cyclic tridiagonal system). mu is taken modulo 1,
//    so a phase that keeps increasing over several cycles is valid.
//  * Natural (acyclic motions: jumps, balances, swings): all M knots, S_0 = S_M-1 = 0; mu is
//    clamped to [0, 1] and the derivative is 0 outside (the motion holds its end poses).
//
// A spline is linear in the samples, so the interpolated columns can be anything that is
// linear in the motion vector: the mean motion Theta_0 and the eigen-motions Theta_i are
// interpolated together (MotionPca stacks them side by side), and the pose for coefficients x is
// the same combination of the interpolated columns. Cost of one evaluation: 4 rows combined.
#pragma once

#include <Eigen/Core>

namespace priortrack::pca {

enum class PhaseBoundary : unsigned char {
  Periodic,  ///< cycles: period 1 in mu
  Natural,   ///< acyclic: zero curvature at both ends, mu clamped to [0, 1]
};

class PhaseSpline {
 public:
  PhaseSpline() = default;
  /// `samples`: M x C, row n at mu_n = n / (M - 1). M >= 3 for Periodic, M >= 2 for Natural.
  /// Throws InvalidArgument for too few rows or non-finite values.
  PhaseSpline(const Eigen::MatrixXd& samples, PhaseBoundary boundary);

  PhaseBoundary boundary() const noexcept { return boundary_; }
  int num_samples() const noexcept { return num_samples_; }
  int num_columns() const noexcept { return static_cast<int>(values_.cols()); }

  /// The phase actually evaluated: mu modulo 1 (Periodic) or clamped to [0, 1] (Natural).
  double reduce_phase(double mu) const noexcept;

  /// f(mu) (C values) and, when not null, f'(mu) = d f / d mu. Throws InvalidArgument for a
  /// non-finite mu. `value` / `derivative` are resized to C.
  void evaluate(double mu, Eigen::VectorXd* value, Eigen::VectorXd* derivative = nullptr) const;

  /// The same for a column block [first, first + count): cheaper when only part is needed.
  void evaluate_columns(double mu, int first, int count, Eigen::Ref<Eigen::VectorXd> value,
                        Eigen::VectorXd* derivative = nullptr) const;

 private:
  /// Interval k, local t and the four weights of (V_k, V_k+1, S_k, S_k+1) for value and derivative.
  struct Weights {
    int k0 = 0, k1 = 0;
    double a = 0, b = 0, c = 0, d = 0;       // value
    double da = 0, db = 0, dc = 0, dd = 0;   // derivative
  };
  Weights weights(double mu) const;

  PhaseBoundary boundary_ = PhaseBoundary::Periodic;
  int num_samples_ = 0;
  double h_ = 1.0;
  Eigen::MatrixXd values_;   ///< knot values (M - 1 rows for Periodic, M for Natural)
  Eigen::MatrixXd second_;   ///< second derivatives at the knots
};

}  // namespace priortrack::pca
