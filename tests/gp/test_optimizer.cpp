#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <vector>

#include "priortrack/core/error.h"
#include "priortrack/gp/optimizer.h"

namespace priortrack::gp {
namespace {

// Extended Rosenbrock: sum_i 100 (x_{2i+1} - x_{2i}^2)^2 + (1 - x_{2i})^2, minimum 0 at 1.
class Rosenbrock final : public DifferentiableFunction {
 public:
  explicit Rosenbrock(int n) : n_(n) {}
  int num_parameters() const override { return n_; }
  bool evaluate(const double* x, double* value, double* gradient) const override {
    double f = 0;
    if (gradient)
      for (int i = 0; i < n_; ++i) gradient[i] = 0;
    for (int i = 0; i + 1 < n_; i += 2) {
      const double a = x[i + 1] - x[i] * x[i], b = 1 - x[i];
      f += 100 * a * a + b * b;
      if (gradient) {
        gradient[i] += -400 * a * x[i] - 2 * b;
        gradient[i + 1] += 200 * a;
      }
    }
    *value = f;
    return true;
  }

 private:
  int n_;
};

// (x - 5)^2 + y^2, undefined (returns false) for x >= 3.
class Walled final : public DifferentiableFunction {
 public:
  int num_parameters() const override { return 2; }
  bool evaluate(const double* x, double* value, double* gradient) const override {
    if (x[0] >= 3.0) return false;
    *value = (x[0] - 5) * (x[0] - 5) + x[1] * x[1] - std::log(3.0 - x[0]);
    if (gradient) {
      gradient[0] = 2 * (x[0] - 5) + 1.0 / (3.0 - x[0]);
      gradient[1] = 2 * x[1];
    }
    return true;
  }
};

class NanEverywhere final : public DifferentiableFunction {
 public:
  int num_parameters() const override { return 3; }
  bool evaluate(const double*, double* value, double*) const override {
    *value = std::nan("");
    return true;
  }
};

const OptimizerMethod kMethods[] = {OptimizerMethod::kLbfgs, OptimizerMethod::kScaledConjugateGradient};

TEST(Optimizer, BothMethodsSolveExtendedRosenbrock) {
  for (OptimizerMethod method : kMethods) {
    OptimizerOptions o;
    o.method = method;
    o.max_iterations = 5000;
    o.function_tolerance = 1e-14;
    o.gradient_tolerance = 1e-9;
    Rosenbrock f(10);
    Eigen::VectorXd x = Eigen::VectorXd::Constant(10, -1.2);
    const LearnSummary s = minimize(f, x, o);
    EXPECT_TRUE(s.usable) << optimizer_method_name(method);
    EXPECT_LT((x - Eigen::VectorXd::Ones(10)).norm(), 1e-4) << optimizer_method_name(method) << ": " << s.brief();
    EXPECT_LT(s.final_objective, 1e-8) << s.brief();
    EXPECT_GT(s.initial_objective, s.final_objective);
    EXPECT_GT(s.evaluations, s.iterations / 2);
    EXPECT_FALSE(s.message.empty());
    EXPECT_GE(s.seconds, 0.0);
  }
}

TEST(Optimizer, ScgIsExactOnAQuadratic) {
  // A convex quadratic is minimised by conjugate directions in about n steps.
  class Quadratic final : public DifferentiableFunction {
   public:
    Quadratic() {
      A = Eigen::MatrixXd::Identity(6, 6);
      for (int i = 0; i < 6; ++i) A(i, i) = 1.0 + i;
      A(0, 1) = A(1, 0) = 0.5;
      b = Eigen::VectorXd::LinSpaced(6, -1, 2);
    }
    int num_parameters() const override { return 6; }
    bool evaluate(const double* p, double* value, double* gradient) const override {
      const Eigen::Map<const Eigen::VectorXd> x(p, 6);
      *value = 0.5 * x.dot(A * x) - b.dot(x);
      if (gradient) Eigen::Map<Eigen::VectorXd>(gradient, 6) = A * x - b;
      return true;
    }
    Eigen::MatrixXd A;
    Eigen::VectorXd b;
  } f;
  OptimizerOptions o;
  o.method = OptimizerMethod::kScaledConjugateGradient;
  o.gradient_tolerance = 1e-10;
  o.function_tolerance = 0.0;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6);
  const LearnSummary s = minimize(f, x, o);
  EXPECT_TRUE(s.converged) << s.brief();
  EXPECT_LT((x - f.A.ldlt().solve(f.b)).norm(), 1e-8);
  EXPECT_LE(s.iterations, 20) << s.brief();
}

TEST(Optimizer, ProgressCallbackSeesEveryIteration) {
  for (OptimizerMethod method : kMethods) {
    std::vector<IterationReport> reports;
    OptimizerOptions o;
    o.method = method;
    o.max_iterations = 40;
    o.progress = [&](const IterationReport& r) { reports.push_back(r); };
    Rosenbrock f(4);
    Eigen::VectorXd x = Eigen::VectorXd::Constant(4, -1.0);
    const LearnSummary s = minimize(f, x, o);
    ASSERT_FALSE(reports.empty()) << optimizer_method_name(method);
    for (std::size_t i = 1; i < reports.size(); ++i) {
      EXPECT_GT(reports[i].iteration, reports[i - 1].iteration);
      EXPECT_LE(reports[i].objective, reports[i - 1].objective + 1e-12) << "objective increased at report " << i;
      EXPECT_GE(reports[i].gradient_norm, 0.0);
    }
    EXPECT_NEAR(reports.back().objective, s.final_objective, 1e-12) << optimizer_method_name(method);
  }
}

TEST(Optimizer, UndefinedRegionsAreAvoided) {
  for (OptimizerMethod method : kMethods) {
    OptimizerOptions o;
    o.method = method;
    Walled f;
    Eigen::VectorXd x(2);
    x << 0.0, 1.0;
    const LearnSummary s = minimize(f, x, o);
    EXPECT_TRUE(s.usable) << optimizer_method_name(method);
    EXPECT_TRUE(x.allFinite());
    EXPECT_LT(x[0], 3.0);
    // Minimum of (x-5)^2 - ln(3-x): 2(x-5) + 1/(3-x) = 0 -> x = 2.7247...
    EXPECT_NEAR(x[0], 4.0 - std::sqrt(1.5), 1e-5) << s.brief();
    EXPECT_NEAR(x[1], 0.0, 1e-5);
  }
}

TEST(Optimizer, ObjectiveUndefinedAtStartIsReportedNotThrown) {
  for (OptimizerMethod method : kMethods) {
    OptimizerOptions o;
    o.method = method;
    NanEverywhere f;
    Eigen::VectorXd x = Eigen::VectorXd::Constant(3, 0.5);
    const LearnSummary s = minimize(f, x, o);
    EXPECT_FALSE(s.usable) << optimizer_method_name(method);
    EXPECT_FALSE(s.converged);
    EXPECT_EQ(x, Eigen::VectorXd::Constant(3, 0.5)) << "parameters must be left unchanged";
    EXPECT_NE(s.message.find("FAILURE"), std::string::npos) << s.message;
  }
}

TEST(Optimizer, OptionsAreValidated) {
  OptimizerOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.max_iterations = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_iterations"), std::string::npos);
  Rosenbrock f(2);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2);
  EXPECT_THROW(minimize(f, x, o), InvalidArgument);
  Eigen::VectorXd wrong = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(minimize(f, wrong, OptimizerOptions{}), InvalidArgument);
  EXPECT_EQ(parse_optimizer_method("scg"), OptimizerMethod::kScaledConjugateGradient);
  EXPECT_EQ(parse_optimizer_method("lbfgs"), OptimizerMethod::kLbfgs);
  EXPECT_THROW(parse_optimizer_method("newton"), InvalidArgument);
}

TEST(Optimizer, IterationLimitIsNotConvergence) {
  OptimizerOptions o;
  o.method = OptimizerMethod::kScaledConjugateGradient;
  o.max_iterations = 3;
  Rosenbrock f(2);
  Eigen::VectorXd x = Eigen::VectorXd::Constant(2, -1.2);
  const LearnSummary s = minimize(f, x, o);
  EXPECT_EQ(s.iterations, 3);
  EXPECT_FALSE(s.converged);
  EXPECT_TRUE(s.usable);
}

}  // namespace
}  // namespace priortrack::gp
