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

// Squared distances and the unit RBF E = exp(-gamma/2 R2), both exactly symmetric: the lower
// triangle is computed (points read as contiguous columns of X^T; the exponential vectorised
// over column segments) and mirrored, so each pair costs one distance and one exp.
void fill_terms(const Eigen::Ref<const Eigen::MatrixXd>& X, double gamma, KernelTerms& t) {
  const Eigen::Index n = X.rows(), d = X.cols();
  const Eigen::MatrixXd Xt = X.transpose();
  t.sq_dist.resize(n, n);
  t.unit_rbf.resize(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double* xj = Xt.col(j).data();
    t.sq_dist(j, j) = 0.0;
    t.unit_rbf(j, j) = 1.0;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const double* xi = Xt.col(i).data();
      double s = 0.0;
      for (Eigen::Index c = 0; c < d; ++c) {
        const double e = xi[c] - xj[c];
        s += e * e;
      }
      t.sq_dist(i, j) = s;
    }
    const Eigen::Index m = n - j - 1;
    if (m > 0) t.unit_rbf.col(j).tail(m) = (-0.5 * gamma * t.sq_dist.col(j).tail(m).array()).exp().matrix();
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Index m = n - j - 1;
    t.sq_dist.row(j).tail(m) = t.sq_dist.col(j).tail(m).transpose();
    t.unit_rbf.row(j).tail(m) = t.unit_rbf.col(j).tail(m).transpose();
  }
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

void RbfKernel::matrix(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::MatrixXd& K, KernelTerms* terms) const {
  KernelTerms local;
  KernelTerms& t = terms ? *terms : local;
  fill_terms(X, beta2, t);
  K.resize(X.rows(), X.rows());
  K = beta1 * t.unit_rbf;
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
                                    KernelTerms& t, Eigen::Ref<Eigen::VectorXd> J_L_log_params,
                                    Eigen::MatrixXd* J_L_X) const {
  // P = G o E. dL/dln b1 = b1 sum P, dL/dln b2 = -b1 b2/2 sum P o R2, dL/dln b3 = -tr(G)/b3,
  // dL/dx_i = -2 b1 b2 sum_j P_ij (x_i - x_j) = -2 b1 b2 (rowsum(P)_i x_i - (P X)_i).
  t.scratch.resize(G.rows(), G.cols());
  t.scratch.array() = G.array() * t.unit_rbf.array();
  J_L_log_params[0] += beta1 * t.scratch.sum();
  J_L_log_params[1] += -0.5 * beta1 * beta2 * (t.scratch.array() * t.sq_dist.array()).sum();
  J_L_log_params[2] += -G.diagonal().sum() / beta3;
  if (J_L_X) {
    const double c = -2.0 * beta1 * beta2;
    t.scratch_n = t.scratch.rowwise().sum();
    t.scratch_x.noalias() = t.scratch * X;
    J_L_X->noalias() += c * (t.scratch_n.asDiagonal() * X);
    J_L_X->noalias() -= c * t.scratch_x;
  }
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

void LinearRbfKernel::matrix(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::MatrixXd& K, KernelTerms* terms) const {
  KernelTerms local;
  KernelTerms& t = terms ? *terms : local;
  fill_terms(X, alpha2, t);
  const Eigen::Index n = X.rows();
  K.resize(n, n);
  K = alpha1 * t.unit_rbf;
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
                                          KernelTerms& t, Eigen::Ref<Eigen::VectorXd> J_L_log_params,
                                          Eigen::MatrixXd* J_L_X) const {
  // RBF part as for RbfKernel with (alpha1, alpha2); linear part alpha3 X X^T:
  // dL/dln a3 = a3 sum_ij G_ij x_i.x_j = a3 sum(X o G X), dL/dX += 2 a3 G X.
  t.scratch.resize(G.rows(), G.cols());
  t.scratch.array() = G.array() * t.unit_rbf.array();
  J_L_log_params[0] += alpha1 * t.scratch.sum();
  J_L_log_params[1] += -0.5 * alpha1 * alpha2 * (t.scratch.array() * t.sq_dist.array()).sum();
  t.scratch_x.noalias() = G * X;
  J_L_log_params[2] += alpha3 * (X.array() * t.scratch_x.array()).sum();
  J_L_log_params[3] += -G.diagonal().sum() / alpha4;
  if (J_L_X) {
    J_L_X->noalias() += (2.0 * alpha3) * t.scratch_x;
    const double c = -2.0 * alpha1 * alpha2;
    t.scratch_n = t.scratch.rowwise().sum();
    t.scratch_x.noalias() = t.scratch * X;
    J_L_X->noalias() += c * (t.scratch_n.asDiagonal() * X);
    J_L_X->noalias() -= c * t.scratch_x;
  }
}

}  // namespace priortrack::gp
