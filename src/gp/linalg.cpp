#include "gp/linalg.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace priortrack::gp::detail {

CholeskyOutcome cholesky_with_jitter(const Eigen::Ref<const Eigen::MatrixXd>& K, Eigen::MatrixXd& L) {
  const Eigen::Index n = K.rows();
  CholeskyOutcome out;
  if (n == 0) {
    L.resize(0, 0);
    out.ok = true;
    return out;
  }
  if (!K.allFinite()) return out;
  const double mean_diag = std::max(K.diagonal().mean(), 1e-300);
  double jitter = 0.0;
  for (int attempt = 0; attempt < 7; ++attempt) {
    L = K;
    if (jitter > 0.0) L.diagonal().array() += jitter;
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(L);
    if (llt.info() == Eigen::Success && L.diagonal().minCoeff() > 0.0) {
      out.ok = true;
      out.jitter = jitter;
      return out;
    }
    jitter = (jitter == 0.0) ? 1e-10 * mean_diag : jitter * 10.0;
  }
  return out;
}

double log_det_from_factor(const Eigen::Ref<const Eigen::MatrixXd>& L) {
  return 2.0 * L.diagonal().array().log().sum();
}

void lower_triangular_inverse(const Eigen::Ref<const Eigen::MatrixXd>& L, Eigen::MatrixXd& Linv) {
  // Column block j of L^-1 is zero above row j, so each block solves only against the trailing
  // triangle L[j:, j:]: about n^3/3 flops instead of n^3 for a solve against the identity.
  const Eigen::Index n = L.rows();
  Linv.setZero(n, n);
  constexpr Eigen::Index kBlock = 32;
  for (Eigen::Index j = 0; j < n; j += kBlock) {
    const Eigen::Index b = std::min(kBlock, n - j);
    auto block = Linv.block(j, j, n - j, b);
    block.topRows(b).setIdentity();
    L.block(j, j, n - j, n - j).triangularView<Eigen::Lower>().solveInPlace(block);
  }
}

void inverse_from_factor(const Eigen::Ref<const Eigen::MatrixXd>& L, Eigen::MatrixXd& Kinv, Eigen::MatrixXd& work) {
  const Eigen::Index n = L.rows();
  lower_triangular_inverse(L, work);
  // K^-1 = L^-T L^-1. Its column block J (rows >= J) is (L^-1[J:, J:])^T L^-1[J:, J], a
  // triangular-times-general product: about n^3/3 flops over all blocks, a third of a
  // symmetric rank-n update that ignores the zeros of L^-1.
  Kinv.resize(n, n);
  constexpr Eigen::Index kBlock = 32;
  for (Eigen::Index j = 0; j < n; j += kBlock) {
    const Eigen::Index b = std::min(kBlock, n - j);
    Kinv.block(j, j, n - j, b).noalias() =
        work.block(j, j, n - j, n - j).triangularView<Eigen::Lower>().transpose() * work.block(j, j, n - j, b);
  }
  Kinv.triangularView<Eigen::StrictlyUpper>() = Kinv.transpose();
}

}  // namespace priortrack::gp::detail
