#include "priortrack/gp/kernel.h"

#include <cmath>

#include "priortrack/core/error.h"

namespace priortrack::gp {

namespace {

bool positive_finite(double v) { return std::isfinite(v) && v > 0.0; }

// Squared distance between row i of A and row j of B; A and B are tall and thin (d <= ~10),
// so a scalar loop beats any blocked product here.
inline double row_sq_dist(const Eigen::Ref<const Eigen::MatrixXd>& A, Eigen::Index i,
                          const Eigen::Ref<const Eigen::MatrixXd>& B, Eigen::Index j) {
  double s = 0.0;
  for (Eigen::Index c = 0; c < A.cols(); ++c) {
    const double t = A(i, c) - B(j, c);
    s += t * t;
  }
  return s;
}

inline double row_dot(const Eigen::Ref<const Eigen::MatrixXd>& A, Eigen::Index i, const Eigen::Ref<const Eigen::MatrixXd>& B,
                      Eigen::Index j) {
  double s = 0.0;
  for (Eigen::Index c = 0; c < A.cols(); ++c) s += A(i, c) * B(j, c);
  return s;
}

// Fills the lower triangle of E with exp(-gamma/2 |x_i - x_j|^2) and mirrors it.
void unit_rbf_matrix(const Eigen::Ref<const Eigen::MatrixXd>& X, double gamma, Eigen::MatrixXd& E) {
  const Eigen::Index n = X.rows();
  E.resize(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    E(j, j) = 1.0;
    for (Eigen::Index i = j + 1; i < n; ++i) E(i, j) = std::exp(-0.5 * gamma * row_sq_dist(X, i, X, j));
  }
  E.triangularView<Eigen::StrictlyUpper>() = E.transpose();
}

void check_same_dim(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B) {
  if (A.cols() != B.cols())
    throw InvalidArgument("kernel: point sets have different latent dimensions (" + std::to_string(A.cols()) + " vs " +
                          std::to_string(B.cols()) + ")");
}

}  // namespace

void squared_distances(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                       Eigen::MatrixXd& R2) {
  check_same_dim(A, B);
  R2.resize(A.rows(), B.rows());
  for (Eigen::Index j = 0; j < B.rows(); ++j)
    for (Eigen::Index i = 0; i < A.rows(); ++i) R2(i, j) = row_sq_dist(A, i, B, j);
}

// ---------------------------------------------------------------------------------------------
// RbfKernel

Eigen::Vector3d RbfKernel::log_parameters() const { return {std::log(beta1), std::log(beta2), std::log(beta3)}; }

RbfKernel RbfKernel::from_log_parameters(const Eigen::Ref<const Eigen::VectorXd>& p) {
  if (p.size() != kNumParameters)
    throw InvalidArgument("RbfKernel: expected 3 log-parameters, found " + std::to_string(p.size()));
  return RbfKernel{std::exp(p[0]), std::exp(p[1]), std::exp(p[2])};
}

bool RbfKernel::is_valid() const { return positive_finite(beta1) && positive_finite(beta2) && positive_finite(beta3); }

double RbfKernel::covariance(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b) const {
  return beta1 * std::exp(-0.5 * beta2 * (a - b).squaredNorm());
}

void RbfKernel::matrix(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::MatrixXd& K, Eigen::MatrixXd* unit_rbf) const {
  Eigen::MatrixXd local;
  Eigen::MatrixXd& E = unit_rbf ? *unit_rbf : local;
  unit_rbf_matrix(X, beta2, E);
  K.resize(X.rows(), X.rows());
  K = beta1 * E;
  K.diagonal().array() += 1.0 / beta3;
}

void RbfKernel::cross_covariance(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                                 Eigen::MatrixXd& C) const {
  check_same_dim(A, B);
  C.resize(A.rows(), B.rows());
  for (Eigen::Index j = 0; j < B.rows(); ++j)
    for (Eigen::Index i = 0; i < A.rows(); ++i) C(i, j) = beta1 * std::exp(-0.5 * beta2 * row_sq_dist(A, i, B, j));
}

void RbfKernel::cross_covariance(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::VectorXd>& x,
                                 Eigen::Ref<Eigen::VectorXd> k) const {
  const Eigen::Index n = X.rows(), d = X.cols();
  for (Eigen::Index i = 0; i < n; ++i) {
    double s = 0.0;
    for (Eigen::Index c = 0; c < d; ++c) {
      const double t = X(i, c) - x[c];
      s += t * t;
    }
    k[i] = beta1 * std::exp(-0.5 * beta2 * s);
  }
}

void RbfKernel::cross_covariance_jacobian(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::VectorXd>& x,
                                          const Eigen::Ref<const Eigen::VectorXd>& k, Eigen::Ref<Eigen::MatrixXd> J_k_x) const {
  for (Eigen::Index c = 0; c < X.cols(); ++c)
    J_k_x.col(c) = -beta2 * k.cwiseProduct((Eigen::VectorXd::Constant(X.rows(), x[c]) - X.col(c)));
}

void RbfKernel::accumulate_gradient(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& G,
                                    const Eigen::Ref<const Eigen::MatrixXd>& E, Eigen::Ref<Eigen::VectorXd> J_L_log_params,
                                    Eigen::MatrixXd* J_L_X) const {
  const Eigen::Index n = X.rows(), d = X.cols();
  // Off-diagonal pairs count twice (G and K symmetric); the diagonal of E is 1 with r = 0.
  double sum_ge = G.diagonal().sum();  // sum_ij G_ij E_ij
  double sum_ger = 0.0;                // sum_ij G_ij E_ij r_ij^2
  const double c_x = -2.0 * beta1 * beta2;  // d/dx_i of 2 G_ij beta1 E_ij is c_x G_ij E_ij (x_i - x_j)
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const double ge = G(i, j) * E(i, j);
      double r2 = 0.0;
      for (Eigen::Index c = 0; c < d; ++c) {
        const double t = X(i, c) - X(j, c);
        r2 += t * t;
      }
      sum_ge += 2.0 * ge;
      sum_ger += 2.0 * ge * r2;
      if (J_L_X) {
        const double s = c_x * ge;
        for (Eigen::Index c = 0; c < d; ++c) {
          const double t = s * (X(i, c) - X(j, c));
          (*J_L_X)(i, c) += t;
          (*J_L_X)(j, c) -= t;
        }
      }
    }
  }
  J_L_log_params[0] += beta1 * sum_ge;
  J_L_log_params[1] += -0.5 * beta1 * beta2 * sum_ger;
  J_L_log_params[2] += -G.diagonal().sum() / beta3;
}

// ---------------------------------------------------------------------------------------------
// LinearRbfKernel

Eigen::Vector4d LinearRbfKernel::log_parameters() const {
  return {std::log(alpha1), std::log(alpha2), std::log(alpha3), std::log(alpha4)};
}

LinearRbfKernel LinearRbfKernel::from_log_parameters(const Eigen::Ref<const Eigen::VectorXd>& p) {
  if (p.size() != kNumParameters)
    throw InvalidArgument("LinearRbfKernel: expected 4 log-parameters, found " + std::to_string(p.size()));
  return LinearRbfKernel{std::exp(p[0]), std::exp(p[1]), std::exp(p[2]), std::exp(p[3])};
}

bool LinearRbfKernel::is_valid() const {
  return positive_finite(alpha1) && positive_finite(alpha2) && positive_finite(alpha3) && positive_finite(alpha4);
}

double LinearRbfKernel::self_covariance(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  return alpha1 + alpha3 * x.squaredNorm() + 1.0 / alpha4;
}

double LinearRbfKernel::covariance(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b) const {
  return alpha1 * std::exp(-0.5 * alpha2 * (a - b).squaredNorm()) + alpha3 * a.dot(b);
}

void LinearRbfKernel::matrix(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::MatrixXd& K, Eigen::MatrixXd* unit_rbf) const {
  Eigen::MatrixXd local;
  Eigen::MatrixXd& E = unit_rbf ? *unit_rbf : local;
  unit_rbf_matrix(X, alpha2, E);
  const Eigen::Index n = X.rows();
  K.resize(n, n);
  K = alpha1 * E;
  K.noalias() += alpha3 * X * X.transpose();
  K.diagonal().array() += 1.0 / alpha4;
}

void LinearRbfKernel::cross_covariance(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                                       Eigen::MatrixXd& C) const {
  check_same_dim(A, B);
  C.resize(A.rows(), B.rows());
  for (Eigen::Index j = 0; j < B.rows(); ++j)
    for (Eigen::Index i = 0; i < A.rows(); ++i)
      C(i, j) = alpha1 * std::exp(-0.5 * alpha2 * row_sq_dist(A, i, B, j)) + alpha3 * row_dot(A, i, B, j);
}

void LinearRbfKernel::cross_covariance(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::VectorXd>& x,
                                       Eigen::Ref<Eigen::VectorXd> k) const {
  const Eigen::Index n = X.rows(), d = X.cols();
  for (Eigen::Index i = 0; i < n; ++i) {
    double s = 0.0, dot = 0.0;
    for (Eigen::Index c = 0; c < d; ++c) {
      const double t = X(i, c) - x[c];
      s += t * t;
      dot += X(i, c) * x[c];
    }
    k[i] = alpha1 * std::exp(-0.5 * alpha2 * s) + alpha3 * dot;
  }
}

void LinearRbfKernel::cross_covariance_jacobian(const Eigen::Ref<const Eigen::MatrixXd>& X,
                                                const Eigen::Ref<const Eigen::VectorXd>& x,
                                                Eigen::Ref<Eigen::MatrixXd> J_k_x) const {
  const Eigen::Index n = X.rows(), d = X.cols();
  for (Eigen::Index i = 0; i < n; ++i) {
    double s = 0.0;
    for (Eigen::Index c = 0; c < d; ++c) {
      const double t = X(i, c) - x[c];
      s += t * t;
    }
    const double g = -alpha2 * alpha1 * std::exp(-0.5 * alpha2 * s);
    for (Eigen::Index c = 0; c < d; ++c) J_k_x(i, c) = g * (x[c] - X(i, c)) + alpha3 * X(i, c);
  }
}

void LinearRbfKernel::accumulate_gradient(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& G,
                                          const Eigen::Ref<const Eigen::MatrixXd>& E,
                                          Eigen::Ref<Eigen::VectorXd> J_L_log_params, Eigen::MatrixXd* J_L_X) const {
  const Eigen::Index n = X.rows(), d = X.cols();
  double sum_ge = 0.0, sum_ger = 0.0, sum_gdot = 0.0;
  const double c_rbf = -2.0 * alpha1 * alpha2;
  const double c_lin = 2.0 * alpha3;
  for (Eigen::Index j = 0; j < n; ++j) {
    // Diagonal: E_jj = 1 and r = 0; the linear part alpha3 |x_j|^2 has gradient 2 alpha3 x_j.
    const double gjj = G(j, j);
    sum_ge += gjj;
    sum_gdot += gjj * row_dot(X, j, X, j);
    if (J_L_X)
      for (Eigen::Index c = 0; c < d; ++c) (*J_L_X)(j, c) += c_lin * gjj * X(j, c);
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const double g = G(i, j);
      const double ge = g * E(i, j);
      double r2 = 0.0, dot = 0.0;
      for (Eigen::Index c = 0; c < d; ++c) {
        const double t = X(i, c) - X(j, c);
        r2 += t * t;
        dot += X(i, c) * X(j, c);
      }
      sum_ge += 2.0 * ge;
      sum_ger += 2.0 * ge * r2;
      sum_gdot += 2.0 * g * dot;
      if (J_L_X) {
        const double s = c_rbf * ge;
        const double l = c_lin * g;
        for (Eigen::Index c = 0; c < d; ++c) {
          const double t = s * (X(i, c) - X(j, c));
          (*J_L_X)(i, c) += t + l * X(j, c);
          (*J_L_X)(j, c) += -t + l * X(i, c);
        }
      }
    }
  }
  J_L_log_params[0] += alpha1 * sum_ge;
  J_L_log_params[1] += -0.5 * alpha1 * alpha2 * sum_ger;
  J_L_log_params[2] += alpha3 * sum_gdot;
  J_L_log_params[3] += -G.diagonal().sum() / alpha4;
}

}  // namespace priortrack::gp
