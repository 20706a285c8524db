// src/gp/linalg.h — private dense linear-algebra helpers shared by the GP models.
//
// Kernel matrices are symmetric positive definite in exact arithmetic (the noise term puts
// 1/beta3 on the diagonal), but nearly coincident latent points and large beta1 * beta3 make
// them numerically indefinite. cholesky_with_jitter() retries with an escalating diagonal
// jitter so that learning can continue; the jitter actually used is reported so the caller
// includes it in the matrix it differentiates.
#pragma once

#include <Eigen/Core>
#include <string>

namespace priortrack::gp::detail {

/// "RxC", for messages about matrix sizes.
inline std::string dims_text(Eigen::Index rows, Eigen::Index cols) { return std::to_string(rows) + "x" + std::to_string(cols); }

struct CholeskyOutcome {
  bool ok = false;
  double jitter = 0.0;  ///< added to the diagonal of K before the factorisation succeeded
};

/// L (lower triangle) with L L^T = K + jitter I. Tries jitter = 0 first, then
/// 1e-10, 1e-9, ..., 1e-5 times the mean diagonal. `L` is resized if needed; its strictly upper
/// triangle is left unspecified.
CholeskyOutcome cholesky_with_jitter(const Eigen::Ref<const Eigen::MatrixXd>& K, Eigen::MatrixXd& L);

/// ln |K| = 2 sum ln L_ii.
double log_det_from_factor(const Eigen::Ref<const Eigen::MatrixXd>& L);

/// K^-1 (full symmetric) from the lower Cholesky factor, via L^-1 and K^-1 = L^-T L^-1, both
/// blocked so as to skip the zero triangles (about 2n^3/3 flops in all). `work` is scratch.
void inverse_from_factor(const Eigen::Ref<const Eigen::MatrixXd>& L, Eigen::MatrixXd& Kinv, Eigen::MatrixXd& work);

/// In-place lower-triangular inverse: on return the lower triangle of `Linv` is L^-1.
void lower_triangular_inverse(const Eigen::Ref<const Eigen::MatrixXd>& L, Eigen::MatrixXd& Linv);

}  // namespace priortrack::gp::detail
