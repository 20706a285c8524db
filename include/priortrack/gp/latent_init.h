// priortrack/gp/latent_init.h — initial latent positions for GP learning (table 5.1, fig. 5.5).
//
// The SGPLVM / GPDM objectives are non-convex and "very sensitive to the initial conditions"
// (ch. 5.1.3); the thesis compares five starts:
//
// * PCA (default): the d leading principal components, whitened, X = Y U_d diag(1/sqrt(l_d))
//   with l the eigenvalues of the sample covariance Y^T Y / (N - 1) (the reference GPDM code's
//   choice; each column then has unit sample variance).
// * Isomap (Tenenbaum et al. 2000): geodesic distances along the symmetric k-nearest-neighbour
//   graph (Dijkstra), embedded by classical MDS.
// * LLE (Roweis & Saul 2000): reconstruction weights from the k nearest neighbours (local
//   Gram matrix regularised by reg * trace), embedding = eigenvectors 2..d+1 of
//   (I - W)^T (I - W).
// * Laplacian eigenmaps (Belkin & Niyogi 2003): heat-kernel weights exp(-|y_i - y_j|^2 / t) on
//   the symmetric kNN graph (t defaults to the mean squared neighbour distance), embedding =
//   generalised eigenvectors 2..d+1 of L v = lambda D v.
// * Circle: every sequence is laid on the unit circle by its phase, x = (cos 2 pi t/n,
//   sin 2 pi t/n); latent dimensions beyond the second take the corresponding PCA coordinates,
//   because a constant coordinate would receive exactly zero gradient and stay constant.
//
// With `standardize` (default) every method's output is centred and scaled to unit sample
// variance per column, matching the unit Gaussian prior on X (eq. 5.6). Signs are fixed
// deterministically (the largest-magnitude entry of each column is positive), so results
// are reproducible. Graph methods throw InvalidArgument when the neighbourhood graph is
// disconnected (raise `neighbours`).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace priortrack::gp {

enum class LatentInit { kPca, kIsomap, kLle, kLaplacianEigenmaps, kCircle };

/// "pca", "isomap", "lle", "laplacian", "circle".
const char* latent_init_name(LatentInit method);
/// Inverse of latent_init_name; throws InvalidArgument listing the accepted names.
LatentInit parse_latent_init(const std::string& name);

struct LatentInitOptions {
  int neighbours = 8;               ///< k of the kNN graph (Isomap, LLE, Laplacian eigenmaps)
  double lle_regularization = 1e-3; ///< relative to the trace of each local Gram matrix
  double heat_kernel_width = 0.0;   ///< t of the Laplacian weights; <= 0: mean squared kNN distance
  bool standardize = true;          ///< centre and scale every column to unit sample variance
  /// False (and why, in *error) for settings out of range.
  bool IsValid(std::string* error = nullptr) const;
};

/// N x d initial latent positions for the poses `Y` (N x D; centred or not). `lengths` (the
/// sequences stacked in Y; empty = one) are used by the circle start only.
Eigen::MatrixXd initial_latent_positions(const Eigen::Ref<const Eigen::MatrixXd>& Y, int latent_dim, LatentInit method,
                                         const std::vector<int>& lengths = {}, const LatentInitOptions& options = {});

Eigen::MatrixXd pca_embedding(const Eigen::Ref<const Eigen::MatrixXd>& Y, int latent_dim);
Eigen::MatrixXd isomap_embedding(const Eigen::Ref<const Eigen::MatrixXd>& Y, int latent_dim, int neighbours);
Eigen::MatrixXd lle_embedding(const Eigen::Ref<const Eigen::MatrixXd>& Y, int latent_dim, int neighbours,
                              double regularization);
Eigen::MatrixXd laplacian_eigenmap_embedding(const Eigen::Ref<const Eigen::MatrixXd>& Y, int latent_dim, int neighbours,
                                             double heat_kernel_width);
Eigen::MatrixXd circle_embedding(const Eigen::Ref<const Eigen::MatrixXd>& Y, int latent_dim,
                                 const std::vector<int>& lengths);

/// Indices of the k nearest neighbours of every row (excluding itself), nearest first.
std::vector<std::vector<int>> nearest_neighbours(const Eigen::Ref<const Eigen::MatrixXd>& Y, int k);

/// All-pairs shortest path lengths along the symmetric kNN graph (Euclidean edge lengths);
/// +infinity between disconnected vertices.
Eigen::MatrixXd graph_geodesic_distances(const Eigen::Ref<const Eigen::MatrixXd>& Y, int neighbours);

}  // namespace priortrack::gp
