#include <gtest/gtest.h>

#include "gp/gp_test_data.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/kernel.h"
#include "support/test_support.h"

namespace priortrack::gp {
namespace {

using priortrack::testing::jacobians_match;
using priortrack::testing::numeric_gradient;
using priortrack::testing::numeric_jacobian;

Eigen::MatrixXd symmetric(Eigen::Index n, unsigned seed) {
  const Eigen::MatrixXd A = testdata::uniform(n, n, seed);
  return 0.5 * (A + A.transpose());
}

// Sum_ij G_ij K_ij as a function of [vec(X), log params], for either kernel.
template <class Kernel>
double contraction(const Eigen::VectorXd& v, Eigen::Index n, Eigen::Index d, const Eigen::MatrixXd& G) {
  const Eigen::MatrixXd X = Eigen::Map<const Eigen::MatrixXd>(v.data(), n, d);
  const Kernel k = Kernel::from_log_parameters(v.tail(Kernel::kNumParameters));
  Eigen::MatrixXd K;
  k.matrix(X, K);
  return G.cwiseProduct(K).sum();
}

template <class Kernel>
void check_matrix_gradient(const Kernel& kernel, const char* name) {
  const Eigen::Index n = 7, d = 3;
  const Eigen::MatrixXd X = testdata::uniform(n, d, 11, -1.5, 1.5);
  const Eigen::MatrixXd G = symmetric(n, 12);
  Eigen::MatrixXd K;
  KernelTerms terms;
  kernel.matrix(X, K, &terms);
  Eigen::VectorXd J_theta = Eigen::VectorXd::Zero(Kernel::kNumParameters);
  Eigen::MatrixXd J_X = Eigen::MatrixXd::Zero(n, d);
  kernel.accumulate_gradient(X, G, terms, J_theta, &J_X);
  Eigen::VectorXd v(n * d + Kernel::kNumParameters);
  v.head(n * d) = Eigen::Map<const Eigen::VectorXd>(X.data(), n * d);
  v.tail(Kernel::kNumParameters) = kernel.log_parameters();
  const Eigen::VectorXd num =
      numeric_gradient([&](const Eigen::VectorXd& p) { return contraction<Kernel>(p, n, d, G); }, v);
  Eigen::VectorXd ana(v.size());
  ana.head(n * d) = Eigen::Map<const Eigen::VectorXd>(J_X.data(), n * d);
  ana.tail(Kernel::kNumParameters) = J_theta;
  EXPECT_TRUE(jacobians_match(ana.head(n * d), num.head(n * d), 1e-7, std::string(name) + " dL/dX"));
  EXPECT_TRUE(jacobians_match(ana.tail(Kernel::kNumParameters), num.tail(Kernel::kNumParameters), 1e-7,
                              std::string(name) + " dL/dlog(theta)"));
  // Without the X output only the parameter gradient is accumulated, identically.
  Eigen::VectorXd J_theta2 = Eigen::VectorXd::Zero(Kernel::kNumParameters);
  kernel.accumulate_gradient(X, G, terms, J_theta2, nullptr);
  EXPECT_LT((J_theta2 - J_theta).norm(), 1e-12) << name;
}

TEST(Kernel, RbfMatrixEntriesMatchCovariance) {
  const RbfKernel k{1.7, 0.8, 40.0};
  const Eigen::MatrixXd X = testdata::uniform(6, 2, 3);
  Eigen::MatrixXd K, C;
  KernelTerms terms;
  k.matrix(X, K, &terms);
  const Eigen::MatrixXd& E = terms.unit_rbf;
  EXPECT_LT((K - K.transpose()).norm(), 1e-15);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(K(i, i), 1.7 + 1.0 / 40.0, 1e-14) << "diagonal " << i;
    for (int j = 0; j < 6; ++j)
      if (i != j) {
        EXPECT_NEAR(K(i, j), k.covariance(X.row(i).transpose(), X.row(j).transpose()), 1e-14) << i << "," << j;
        EXPECT_NEAR(E(i, j), K(i, j) / 1.7, 1e-14);
      }
  }
  k.cross_covariance(X, X, C);
  EXPECT_LT((C + Eigen::MatrixXd::Identity(6, 6) / 40.0 - K).norm(), 1e-13) << "cross-covariance has no noise term";
  Eigen::VectorXd kx(6);
  k.cross_covariance(X, X.row(2).transpose(), kx);
  EXPECT_LT((kx - C.col(2)).norm(), 1e-14);
}

TEST(Kernel, LinearRbfMatrixEntriesMatchCovariance) {
  const LinearRbfKernel k{0.9, 1.3, 0.2, 25.0};
  const Eigen::MatrixXd X = testdata::uniform(5, 3, 4);
  Eigen::MatrixXd K, C;
  k.matrix(X, K);
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(K(i, i), k.self_covariance(X.row(i).transpose()), 1e-14);
    for (int j = 0; j < 5; ++j)
      if (i != j) EXPECT_NEAR(K(i, j), k.covariance(X.row(i).transpose(), X.row(j).transpose()), 1e-14);
  }
  k.cross_covariance(X.topRows(2), X, C);
  EXPECT_NEAR(C(1, 3), K(1, 3), 1e-14);
  EXPECT_NEAR(C(1, 1), K(1, 1) - 1.0 / 25.0, 1e-14);
}

TEST(Kernel, RbfMatrixGradientMatchesCentralDifferences) { check_matrix_gradient(RbfKernel{1.3, 0.7, 20.0}, "RBF"); }

TEST(Kernel, LinearRbfMatrixGradientMatchesCentralDifferences) {
  check_matrix_gradient(LinearRbfKernel{0.9, 1.1, 0.3, 15.0}, "linear+RBF");
}

TEST(Kernel, CrossCovarianceJacobiansMatchCentralDifferences) {
  const Eigen::MatrixXd X = testdata::uniform(9, 3, 21, -1.0, 1.0);
  const Eigen::VectorXd x = testdata::uniform(3, 1, 22).col(0);
  const RbfKernel rbf{1.2, 2.0, 10.0};
  const LinearRbfKernel lin{0.7, 1.5, 0.4, 10.0};
  Eigen::VectorXd k(9);
  Eigen::MatrixXd J(9, 3);
  rbf.cross_covariance(X, x, k);
  rbf.cross_covariance_jacobian(X, x, k, J);
  auto f_rbf = [&](const Eigen::VectorXd& z) {
    Eigen::VectorXd out(9);
    rbf.cross_covariance(X, z, out);
    return out;
  };
  EXPECT_TRUE(jacobians_match(J, numeric_jacobian(f_rbf, x), 1e-8, "RBF dk/dx"));
  lin.cross_covariance_jacobian(X, x, J);
  auto f_lin = [&](const Eigen::VectorXd& z) {
    Eigen::VectorXd out(9);
    lin.cross_covariance(X, z, out);
    return out;
  };
  EXPECT_TRUE(jacobians_match(J, numeric_jacobian(f_lin, x), 1e-8, "linear+RBF dk/dx"));
  const Eigen::VectorXd g = numeric_gradient([&](const Eigen::VectorXd& z) { return lin.self_covariance(z); }, x);
  EXPECT_TRUE(jacobians_match(lin.self_covariance_gradient(x), g, 1e-8, "linear+RBF dk(x,x)/dx"));
}

TEST(Kernel, LogParametersRoundTripAndValidation) {
  const RbfKernel k{0.3, 4.0, 123.0};
  const RbfKernel back = RbfKernel::from_log_parameters(k.log_parameters());
  EXPECT_NEAR(back.beta1, 0.3, 1e-15);
  EXPECT_NEAR(back.beta3, 123.0, 1e-12);
  EXPECT_TRUE(k.is_valid());
  EXPECT_FALSE((RbfKernel{-1.0, 1.0, 1.0}).is_valid());
  EXPECT_FALSE((LinearRbfKernel{1.0, 1.0, std::nan(""), 1.0}).is_valid());
  EXPECT_THROW(RbfKernel::from_log_parameters(Eigen::VectorXd::Zero(4)), InvalidArgument);
  EXPECT_THROW(LinearRbfKernel::from_log_parameters(Eigen::VectorXd::Zero(3)), InvalidArgument);
  Eigen::MatrixXd C;
  EXPECT_THROW(k.cross_covariance(Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(2, 3), C), InvalidArgument);
}

TEST(Kernel, SquaredDistances) {
  const Eigen::MatrixXd A = testdata::uniform(4, 3, 31), B = testdata::uniform(5, 3, 32);
  Eigen::MatrixXd R2;
  squared_distances(A, B, R2);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 5; ++j) EXPECT_NEAR(R2(i, j), (A.row(i) - B.row(j)).squaredNorm(), 1e-14);
}

}  // namespace
}  // namespace priortrack::gp
