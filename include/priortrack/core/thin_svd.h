// priortrack/core/thin_svd.h — the thin singular value decomposition behind every PCA in the
// library (the latent initialisation of gp/latent_init.h, the PCA motion models of pca/).
//
// Eigen's BDCSVD, instantiated once, in src/core/thin_svd.cpp: one instantiation costs about
// 20 s of compile time, and each area that named the template paid it again.
#pragma once

#include <Eigen/Core>

namespace priortrack {

struct ThinSvd {
  Eigen::VectorXd singular_values;  ///< min(rows, cols), descending
  Eigen::MatrixXd V;                ///< cols x min(rows, cols): the right singular vectors
};

/// A = U diag(s) V^T (U is not formed). Throws InvalidArgument when A is empty or not finite.
ThinSvd thin_svd(const Eigen::Ref<const Eigen::MatrixXd>& A);

}  // namespace priortrack
