#include "priortrack/gp/optimizer.h"

#include <ceres/ceres.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "priortrack/core/error.h"

namespace priortrack::gp {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Evaluates f and rejects non-finite results, so that both minimisers only ever see
// well-defined values.
bool safe_evaluate(const DifferentiableFunction& f, const double* x, double* value, double* gradient, int n) {
  if (!f.evaluate(x, value, gradient)) return false;
  if (!std::isfinite(*value)) return false;
  if (gradient)
    for (int i = 0; i < n; ++i)
      if (!std::isfinite(gradient[i])) return false;
  return true;
}

class CeresAdapter final : public ceres::FirstOrderFunction {
 public:
  CeresAdapter(const DifferentiableFunction& f, int* evaluations) : f_(f), evaluations_(evaluations) {}
  bool Evaluate(const double* parameters, double* cost, double* gradient) const override {
    ++*evaluations_;
    return safe_evaluate(f_, parameters, cost, gradient, f_.num_parameters());
  }
  int NumParameters() const override { return f_.num_parameters(); }

 private:
  const DifferentiableFunction& f_;
  int* evaluations_;
};

class ProgressCallback final : public ceres::IterationCallback {
 public:
  ProgressCallback(const OptimizerOptions& options, Clock::time_point start) : options_(options), start_(start) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    last_gradient_norm = s.gradient_norm;
    if (options_.progress) {
      IterationReport r;
      r.iteration = s.iteration;
      r.objective = s.cost;
      r.gradient_norm = s.gradient_norm;
      r.seconds = seconds_since(start_);
      options_.progress(r);
    }
    return ceres::SOLVER_CONTINUE;
  }
  double last_gradient_norm = 0.0;

 private:
  const OptimizerOptions& options_;
  Clock::time_point start_;
};

LearnSummary minimize_lbfgs(const DifferentiableFunction& f, Eigen::Ref<Eigen::VectorXd> x, const OptimizerOptions& o) {
  const auto start = Clock::now();
  LearnSummary summary;
  summary.method = OptimizerMethod::kLbfgs;
  int evaluations = 0;
  ceres::GradientProblem problem(new CeresAdapter(f, &evaluations));
  ceres::GradientProblemSolver::Options options;
  options.line_search_direction_type = ceres::LBFGS;
  options.line_search_type = ceres::WOLFE;
  options.max_lbfgs_rank = o.lbfgs_rank;
  options.max_num_iterations = o.max_iterations;
  options.max_solver_time_in_seconds = o.max_seconds;
  options.function_tolerance = o.function_tolerance;
  options.gradient_tolerance = o.gradient_tolerance;
  options.parameter_tolerance = o.parameter_tolerance;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ProgressCallback callback(o, start);
  options.callbacks.push_back(&callback);

  Eigen::VectorXd work = x;  // Ceres only writes back a usable solution
  ceres::GradientProblemSolver::Summary s;
  ceres::Solve(options, problem, work.data(), &s);
  summary.seconds = seconds_since(start);
  summary.evaluations = evaluations;
  summary.iterations = s.iterations.empty() ? 0 : s.iterations.back().iteration;
  summary.initial_objective = s.initial_cost;
  summary.final_objective = s.final_cost;
  summary.gradient_norm = s.iterations.empty() ? 0.0 : s.iterations.back().gradient_norm;
  summary.converged = s.termination_type == ceres::CONVERGENCE;
  summary.message = std::string(ceres::TerminationTypeToString(s.termination_type)) + ": " + s.message;
  if (s.IsSolutionUsable() && work.allFinite() && std::isfinite(s.final_cost)) {
    x = work;
    summary.usable = true;
  } else {
    summary.converged = false;
    if (s.iterations.empty() || !std::isfinite(s.initial_cost))
      summary.message = "objective undefined (NaN or failed factorisation) at the initial parameters; " + summary.message;
  }
  return summary;
}

// Moller (1993), with the curvature kept unscaled (kappa = p^T s) and delta = kappa +
// lambda |p|^2 recomputed every iteration, which is algebraically the paper's steps 3-4 with
// its lambda-bar bookkeeping.
LearnSummary minimize_scg(const DifferentiableFunction& f, Eigen::Ref<Eigen::VectorXd> w, const OptimizerOptions& o) {
  const auto start = Clock::now();
  const int n = f.num_parameters();
  LearnSummary summary;
  summary.method = OptimizerMethod::kScaledConjugateGradient;
  constexpr double kSigma0 = 1e-4;
  constexpr double kLambdaMin = 1e-15, kLambdaMax = 1e100;
  double lambda = 1e-6;

  Eigen::VectorXd g(n), g_new(n), g_probe(n), r(n), p(n), w_new(n), w_probe(n);
  double fw = 0.0;
  ++summary.evaluations;
  if (!safe_evaluate(f, w.data(), &fw, g.data(), n)) {
    summary.message = "FAILURE: objective undefined (NaN or failed factorisation) at the initial parameters";
    summary.seconds = seconds_since(start);
    return summary;
  }
  summary.initial_objective = fw;
  summary.usable = true;
  r = -g;
  p = r;
  bool success = true;
  double kappa = 0.0;  // p^T (Hessian estimate) p
  int since_restart = 0;
  std::string why = "NO_CONVERGENCE: maximum number of iterations reached";
  bool stop = false;

  for (int k = 1; k <= o.max_iterations && !stop; ++k) {
    summary.iterations = k;
    const double p2 = p.squaredNorm();
    if (p2 == 0.0) {
      why = "CONVERGENCE: zero search direction";
      summary.converged = true;
      break;
    }
    if (success) {
      // Curvature along p from a gradient difference; shrink the probe if it lands where the
      // objective is undefined.
      double sigma = kSigma0 / std::sqrt(p2);
      bool probed = false;
      for (int attempt = 0; attempt < 8 && !probed; ++attempt, sigma *= 0.1) {
        w_probe = w + sigma * p;
        double f_probe;
        ++summary.evaluations;
        if (safe_evaluate(f, w_probe.data(), &f_probe, g_probe.data(), n)) {
          kappa = p.dot(g_probe - g) / sigma;
          probed = true;
        }
      }
      if (!probed) {
        why = "FAILURE: objective undefined next to the current parameters (curvature probe)";
        break;
      }
    }
    double delta = kappa + lambda * p2;
    // A step dominated by the scale term (negative curvature, or lambda |p|^2 > p^T H p) is a
    // cautious trust-region step: its small effect says nothing about convergence.
    bool damped = lambda * p2 > kappa;
    if (delta <= 0.0) {
      // Make the local quadratic model positive definite (Moller step 4).
      lambda = 2.0 * (lambda - delta / p2);
      delta = kappa + lambda * p2;
      damped = true;
    }
    const double mu = p.dot(r);
    const double alpha = mu / delta;
    w_new = w + alpha * p;
    double f_new = std::numeric_limits<double>::infinity();
    ++summary.evaluations;
    const bool defined = safe_evaluate(f, w_new.data(), &f_new, g_new.data(), n);
    const double comparison = defined ? 2.0 * delta * (fw - f_new) / (mu * mu) : -1.0;
    if (comparison >= 0.0 && defined) {
      const double f_old = fw;
      const double step_norm = (alpha * p).norm();
      w = w_new;
      fw = f_new;
      g = g_new;
      const Eigen::VectorXd r_old = r;
      r = -g;
      success = true;
      ++since_restart;
      if (since_restart >= n) {
        p = r;
        since_restart = 0;
      } else {
        const double beta = (r.squaredNorm() - r.dot(r_old)) / mu;
        p = r + beta * p;
      }
      if (comparison >= 0.75) lambda = std::max(lambda / 4.0, kLambdaMin);
      if (g.lpNorm<Eigen::Infinity>() <= o.gradient_tolerance) {
        why = "CONVERGENCE: gradient tolerance reached";
        summary.converged = true;
        stop = true;
      } else if (!damped && std::abs(f_old - f_new) <= o.function_tolerance * std::abs(f_old)) {
        why = "CONVERGENCE: function tolerance reached";
        summary.converged = true;
        stop = true;
      } else if (!damped && step_norm <= o.parameter_tolerance * (w.norm() + o.parameter_tolerance)) {
        why = "CONVERGENCE: parameter tolerance reached";
        summary.converged = true;
        stop = true;
      }
    } else {
      success = false;
    }
    if (comparison < 0.25) lambda = std::min(lambda + delta * (1.0 - comparison) / p2, kLambdaMax);
    if (lambda >= kLambdaMax && !stop) {
      why = "FAILURE: scale parameter diverged (no decrease possible along the search direction)";
      break;
    }
    if (o.progress) {
      IterationReport rep;
      rep.iteration = k;
      rep.objective = fw;
      rep.gradient_norm = g.norm();
      rep.seconds = seconds_since(start);
      o.progress(rep);
    }
    if (seconds_since(start) > o.max_seconds && !stop) {
      why = "NO_CONVERGENCE: maximum solver time reached";
      break;
    }
  }
  summary.final_objective = fw;
  summary.gradient_norm = g.norm();
  summary.seconds = seconds_since(start);
  summary.message = why;
  return summary;
}

}  // namespace

const char* optimizer_method_name(OptimizerMethod method) {
  return method == OptimizerMethod::kLbfgs ? "lbfgs" : "scg";
}

OptimizerMethod parse_optimizer_method(const std::string& name) {
  if (name == "lbfgs") return OptimizerMethod::kLbfgs;
  if (name == "scg") return OptimizerMethod::kScaledConjugateGradient;
  throw InvalidArgument("optimizer: expected 'lbfgs' or 'scg', found " + priortrack::quoted(name));
}

bool OptimizerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (max_iterations < 0) return fail("max_iterations must be >= 0, found " + std::to_string(max_iterations));
  if (!(function_tolerance >= 0.0)) return fail("function_tolerance must be >= 0");
  if (!(gradient_tolerance >= 0.0)) return fail("gradient_tolerance must be >= 0");
  if (!(parameter_tolerance >= 0.0)) return fail("parameter_tolerance must be >= 0");
  if (lbfgs_rank < 1) return fail("lbfgs_rank must be >= 1, found " + std::to_string(lbfgs_rank));
  if (!(max_seconds > 0.0)) return fail("max_seconds must be > 0");
  return true;
}

std::string LearnSummary::brief() const {
  std::ostringstream s;
  s << optimizer_method_name(method) << ": " << iterations << " iterations, " << evaluations << " evaluations, objective "
    << initial_objective << " -> " << final_objective << ", |g| " << gradient_norm << ", " << seconds << " s, "
    << message;
  return s.str();
}

LearnSummary minimize(const DifferentiableFunction& f, Eigen::Ref<Eigen::VectorXd> parameters,
                      const OptimizerOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InvalidArgument("optimizer options: " + error);
  if (parameters.size() != f.num_parameters())
    throw InvalidArgument("optimizer: expected " + std::to_string(f.num_parameters()) + " parameters, found " +
                          std::to_string(parameters.size()));
  if (!parameters.allFinite()) {
    LearnSummary s;
    s.method = options.method;
    s.message = "FAILURE: initial parameters are not finite";
    return s;
  }
  return options.method == OptimizerMethod::kLbfgs ? minimize_lbfgs(f, parameters, options)
                                                   : minimize_scg(f, parameters, options);
}

}  // namespace priortrack::gp
