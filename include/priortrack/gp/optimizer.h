// priortrack/gp/optimizer.h — unconstrained first-order minimisation for GP learning.
//
// Learning an SGPLVM (eq. 5.7) or a GPDM (eqs. 6.12 / 6.13) minimises a smooth negative log
// posterior over latent positions and log hyperparameters with analytic gradients. Two
// minimisers are offered behind one interface:
//
// * kLbfgs: Ceres' GradientProblemSolver with an L-BFGS direction and a Wolfe line search
//   (ceres::GradientProblem + ceres::FirstOrderFunction).
// * kScaledConjugateGradient: Moller's scaled conjugate gradient (M. F. Moller, "A scaled
//   conjugate gradient algorithm for fast supervised learning", Neural Networks 6, 1993),
//   the method the thesis (ch. 5.1.1, 6.1.3) and the reference implementations use. It avoids a
//   line search: each iteration estimates the curvature along the search direction from one
//   extra gradient (a finite difference of step sigma0/|p|) and controls a Levenberg-Marquardt
//   style scale lambda from the ratio of actual to predicted decrease.
//
// Both stop on the same tests: relative objective change |f_k - f_k+1| <= function_tolerance
// * |f_k| on an accepted step, max-norm of the gradient <= gradient_tolerance, relative step
// size <= parameter_tolerance, or max_iterations / max_seconds. (SCG applies the first and
// the third only to steps not dominated by its scale term: after negative curvature the first
// steps are deliberately tiny and would otherwise look like convergence.) An evaluation that returns
// false (objective undefined: NaN, failed Cholesky) is treated as an infinitely bad point:
// the line search (L-BFGS) or the trust scale (SCG) backs off, and the parameters returned are
// always the last point at which the objective was defined.
//
//   struct Quadratic : gp::DifferentiableFunction { ... };
//   gp::OptimizerOptions options;
//   options.progress = [](const gp::IterationReport& r) { std::cerr << r.iteration << " " << r.objective << "\n"; };
//   Eigen::VectorXd p = start;
//   const gp::LearnSummary summary = gp::minimize(Quadratic{}, p, options);
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>

namespace priortrack::gp {

/// A scalar objective with an analytic gradient.
class DifferentiableFunction {
 public:
  virtual ~DifferentiableFunction() = default;
  virtual int num_parameters() const = 0;
  /// Writes f(parameters) to *value and, when `gradient` is non-null, df/dparameters to
  /// gradient[0..n). Returns false where f is undefined; outputs are then unspecified.
  virtual bool evaluate(const double* parameters, double* value, double* gradient) const = 0;
};

enum class OptimizerMethod { kLbfgs, kScaledConjugateGradient };

/// "lbfgs" / "scg".
const char* optimizer_method_name(OptimizerMethod method);
/// Parses "lbfgs" or "scg"; throws InvalidArgument naming the accepted values.
OptimizerMethod parse_optimizer_method(const std::string& name);

/// What the progress callback sees after each iteration.
struct IterationReport {
  int iteration = 0;
  double objective = 0.0;
  double gradient_norm = 0.0;  ///< Euclidean norm
  double seconds = 0.0;        ///< since minimize() started
};

struct OptimizerOptions {
  OptimizerMethod method = OptimizerMethod::kLbfgs;
  int max_iterations = 1000;
  double function_tolerance = 1e-9;   ///< relative decrease that counts as converged
  double gradient_tolerance = 1e-8;   ///< max-norm of the gradient
  double parameter_tolerance = 1e-12; ///< |step| <= tol * (|x| + tol)
  int lbfgs_rank = 20;                ///< L-BFGS memory
  double max_seconds = 1e9;
  /// Called after every iteration (accepted or not) when set.
  std::function<void(const IterationReport&)> progress;

  /// True when the options make sense; otherwise false with a reason in *error.
  bool IsValid(std::string* error) const;
};

/// Default options with method = kScaledConjugateGradient.
inline OptimizerOptions scaled_conjugate_gradient_options() {
  OptimizerOptions o;
  o.method = OptimizerMethod::kScaledConjugateGradient;
  return o;
}

/// What a minimisation (or a whole learning run made of several) did.
struct LearnSummary {
  OptimizerMethod method = OptimizerMethod::kLbfgs;
  int iterations = 0;
  int evaluations = 0;             ///< objective+gradient evaluations
  double initial_objective = 0.0;
  double final_objective = 0.0;
  double gradient_norm = 0.0;      ///< at the returned parameters
  double seconds = 0.0;
  bool converged = false;          ///< a tolerance test stopped it (not an iteration/time limit or a failure)
  bool usable = false;             ///< the returned parameters are a point where the objective is defined
  std::string message;             ///< why it stopped

  /// One line: method, iterations, objective initial -> final, |g|, time, message.
  std::string brief() const;
};

/// Minimises f from `parameters` (updated in place). Throws InvalidArgument for invalid
/// options or a size mismatch; never throws because of the objective's values: when f is
/// undefined at the start the summary says so and `parameters` is unchanged.
LearnSummary minimize(const DifferentiableFunction& f, Eigen::Ref<Eigen::VectorXd> parameters,
                      const OptimizerOptions& options);

}  // namespace priortrack::gp
