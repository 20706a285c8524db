#include "priortrack/gp/latent_init.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <numeric>
#include <queue>

#include "priortrack/core/error.h"
#include "priortrack/core/thin_svd.h"
#include "priortrack/gp/sequences.h"

namespace priortrack::gp {

namespace {

void check_inputs(const Eigen::Ref<const Eigen::MatrixXd>& Y, int latent_dim, const char* who) {
  if (latent_dim < 1)
    throw InvalidArgument(std::string(who) + ": expected a latent dimension >= 1, found " + std::to_string(latent_dim));
  if (Y.rows() <= latent_dim)
    throw InvalidArgument(std::string(who) + ": expected more poses than latent dimensions (" +
                          std::to_string(latent_dim) + "), found " + std::to_string(Y.rows()));
  if (!Y.allFinite()) throw InvalidArgument(std::string(who) + ": poses contain NaN or infinite values");
}

void check_neighbours(const Eigen::Ref<const Eigen::MatrixXd>& Y, int k, const char* who) {
  if (k < 1 || k >= Y.rows())
    throw InvalidArgument(std::string(who) + ": expected 1 <= neighbours < " + std::to_string(Y.rows()) + ", found " +
                          std::to_string(k));
}

// Makes the largest-magnitude entry of every column positive.
void fix_signs(Eigen::MatrixXd& X) {
  for (Eigen::Index c = 0; c < X.cols(); ++c) {
    Eigen::Index i = 0;
    X.col(c).cwiseAbs().maxCoeff(&i);
    if (X(i, c) < 0) X.col(c) = -X.col(c);
  }
}

void standardize_columns(Eigen::MatrixXd& X) {
  const double n = static_cast<double>(X.rows());
  for (Eigen::Index c = 0; c < X.cols(); ++c) {
    X.col(c).array() -= X.col(c).mean();
    const double sd = std::sqrt(X.col(c).squaredNorm() / std::max(1.0, n - 1.0));
    if (sd > 0) X.col(c) /= sd;
  }
}

Eigen::MatrixXd pairwise_squared_distances(const Eigen::Ref<const Eigen::MatrixXd>& Y) {
  const Eigen::VectorXd norms = Y.rowwise().squaredNorm();
  Eigen::MatrixXd D2 = -2.0 * Y * Y.transpose();
  D2.colwise() += norms;
  D2.rowwise() += norms.transpose();
  D2 = D2.cwiseMax(0.0);
  D2.diagonal().setZero();
  return D2;
}

// Symmetric kNN adjacency lists (i in N(j) or j in N(i)).
std::vector<std::vector<int>> symmetric_knn_graph(const Eigen::Ref<const Eigen::MatrixXd>& Y, int k) {
  const auto knn = nearest_neighbours(Y, k);
  std::vector<std::vector<int>> adj(knn.size());
  for (std::size_t i = 0; i < knn.size(); ++i)
    for (int j : knn[i]) {
      adj[i].push_back(j);
      adj[static_cast<std::size_t>(j)].push_back(static_cast<int>(i));
    }
  for (auto& a : adj) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  return adj;
}

int count_components(const std::vector<std::vector<int>>& adj) {
  std::vector<int> label(adj.size(), -1);
  int comps = 0;
  for (std::size_t s = 0; s < adj.size(); ++s) {
    if (label[s] >= 0) continue;
    std::vector<int> stack{static_cast<int>(s)};
    label[s] = comps;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int u : adj[static_cast<std::size_t>(v)])
        if (label[static_cast<std::size_t>(u)] < 0) {
          label[static_cast<std::size_t>(u)] = comps;
          stack.push_back(u);
        }
    }
    ++comps;
  }
  return comps;
}

void require_connected(const std::vector<std::vector<int>>& adj, int k, const char* who) {
  const int comps = count_components(adj);
  if (comps > 1)
    throw InvalidArgument(std::string(who) + ": the " + std::to_string(k) +
                          "-nearest-neighbour graph is disconnected (expected 1 component, found " + std::to_string(comps) +
                          "); increase the number of neighbours");
}

// Eigenvectors of the symmetric `A` for eigenvalues first..first+count-1 in ascending order.
Eigen::MatrixXd ascending_eigenvectors(const Eigen::MatrixXd& A, int first, int count) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A);
  if (eig.info() != Eigen::Success) throw InternalError("eigen-decomposition failed");
  return eig.eigenvectors().middleCols(first, count);
}

}  // namespace

const char* latent_init_name(LatentInit method) {
  switch (method) {
    case LatentInit::kPca: return "pca";
    case LatentInit::kIsomap: return "isomap";
    case LatentInit::kLle: return "lle";
    case LatentInit::kLaplacianEigenmaps: return "laplacian";
    case LatentInit::kCircle: return "circle";
  }
  return "?";
}

LatentInit parse_latent_init(const std::string& name) {
  for (LatentInit m : {LatentInit::kPca, LatentInit::kIsomap, LatentInit::kLle, LatentInit::kLaplacianEigenmaps,
                       LatentInit::kCircle})
    if (name == latent_init_name(m)) return m;
  throw InvalidArgument("latent initialisation: expected one of pca, isomap, lle, laplacian, circle, found " + priortrack::quoted(name));
}

std::vector<std::vector<int>> nearest_neighbours(const Eigen::Ref<const Eigen::MatrixXd>& Y, int k) {
  check_neighbours(Y, k, "nearest_neighbours");
  const Eigen::MatrixXd D2 = pairwise_squared_distances(Y);
  const int n = static_cast<int>(Y.rows());
  std::vector<std::vector<int>> out(static_cast<std::size_t>(n));
  std::vector<int> idx(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    std::iota(idx.begin(), idx.end(), 0);
    idx.erase(idx.begin() + i);
    // Ties broken by index for determinism.
    std::partial_sort(idx.begin(), idx.begin() + k, idx.end(), [&](int a, int b) {
      return D2(i, a) < D2(i, b) || (D2(i, a) == D2(i, b) && a < b);
    });
    out[static_cast<std::size_t>(i)].assign(idx.begin(), idx.begin() + k);
    idx.resize(static_cast<std::size_t>(n));
  }
  return out;
}

Eigen::MatrixXd graph_geodesic_distances(const Eigen::Ref<const Eigen::MatrixXd>& Y, int neighbours) {
  const auto adj = symmetric_knn_graph(Y, neighbours);
  const int n = static_cast<int>(Y.rows());
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd G = Eigen::MatrixXd::Constant(n, n, inf);
  using Item = std::pair<double, int>;
  for (int s = 0; s < n; ++s) {
    // Dijkstra from s with a binary heap.
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
    G(s, s) = 0.0;
    heap.emplace(0.0, s);
    while (!heap.empty()) {
      const auto [dist, v] = heap.top();
      heap.pop();
      if (dist > G(v, s)) continue;
      for (int u : adj[static_cast<std::size_t>(v)]) {
        const double nd = dist + (Y.row(v) - Y.row(u)).norm();
        if (nd < G(u, s)) {
          G(u, s) = nd;
          heap.emplace(nd, u);
        }
      }
    }
  }
  return G;
}

Eigen::MatrixXd pca_embedding(const Eigen::Ref<const Eigen::MatrixXd>& Y, int latent_dim) {
  check_inputs(Y, latent_dim, "PCA initialisation");
  const Eigen::MatrixXd centred = Y.rowwise() - Y.colwise().mean();
  const ThinSvd svd = thin_svd(centred);
  const Eigen::VectorXd& s = svd.singular_values;
  const double n1 = static_cast<double>(Y.rows() - 1);
  if (s.size() < latent_dim || !(s[latent_dim - 1] > 1e-12 * std::max(1.0, s[0])))
    throw InvalidArgument("PCA initialisation: the poses span fewer than " + std::to_string(latent_dim) +
                          " dimensions (expected rank >= latent dimension)");
  Eigen::MatrixXd V = svd.V.leftCols(latent_dim);
  // Sign convention on the principal directions (not on X) so that it is independent of N.
  for (int c = 0; c < latent_dim; ++c) {
    Eigen::Index i = 0;
    V.col(c).cwiseAbs().maxCoeff(&i);
    if (V(i, c) < 0) V.col(c) = -V.col(c);
  }
  // X = Y V diag(1/sqrt(l)), l = s^2 / (N - 1): unit sample variance per column.
  Eigen::MatrixXd X = centred * V;
  for (int c = 0; c < latent_dim; ++c) X.col(c) *= std::sqrt(n1) / s[c];
  return X;
}

Eigen::MatrixXd isomap_embedding(const Eigen::Ref<const Eigen::MatrixXd>& Y, int latent_dim, int neighbours) {
  check_inputs(Y, latent_dim, "Isomap initialisation");
  check_neighbours(Y, neighbours, "Isomap initialisation");
  require_connected(symmetric_knn_graph(Y, neighbours), neighbours, "Isomap initialisation");
  const Eigen::MatrixXd G = graph_geodesic_distances(Y, neighbours);
  const Eigen::Index n = Y.rows();
  // Classical MDS: B = -1/2 J G^2 J, J the centring matrix.
  Eigen::MatrixXd B = -0.5 * G.array().square().matrix();
  const Eigen::VectorXd row_mean = B.rowwise().mean();
  const double all_mean = row_mean.mean();
  B.colwise() -= row_mean;
  B.rowwise() -= row_mean.transpose();
  B.array() += all_mean;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(B);
  if (eig.info() != Eigen::Success) throw InternalError("Isomap: eigen-decomposition failed");
  Eigen::MatrixXd X(n, latent_dim);
  for (int c = 0; c < latent_dim; ++c) {
    const Eigen::Index k = n - 1 - c;  // descending
    const double l = eig.eigenvalues()[k];
    if (!(l > 0))
      throw InvalidArgument("Isomap initialisation: fewer than " + std::to_string(latent_dim) +
                            " positive MDS eigenvalues (the geodesic distances span a lower dimension)");
    X.col(c) = eig.eigenvectors().col(k) * std::sqrt(l);
  }
  fix_signs(X);
  return X;
}

Eigen::MatrixXd lle_embedding(const Eigen::Ref<const Eigen::MatrixXd>& Y, int latent_dim, int neighbours,
                              double regularization) {
  check_inputs(Y, latent_dim, "LLE initialisation");
  check_neighbours(Y, neighbours, "LLE initialisation");
  if (!(regularization > 0))
    throw InvalidArgument("LLE initialisation: expected a positive regularisation, found " + std::to_string(regularization));
  require_connected(symmetric_knn_graph(Y, neighbours), neighbours, "LLE initialisation");
  const auto knn = nearest_neighbours(Y, neighbours);
  const Eigen::Index n = Y.rows();
  Eigen::MatrixXd IW = Eigen::MatrixXd::Identity(n, n);  // I - W
  Eigen::MatrixXd Z(neighbours, Y.cols());
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int a = 0; a < neighbours; ++a) Z.row(a) = Y.row(knn[static_cast<std::size_t>(i)][static_cast<std::size_t>(a)]) - Y.row(i);
    Eigen::MatrixXd C = Z * Z.transpose();
    const double trace = C.trace();
    C.diagonal().array() += regularization * (trace > 0 ? trace : 1.0);
    Eigen::VectorXd w = C.ldlt().solve(Eigen::VectorXd::Ones(neighbours));
    w /= w.sum();
    for (int a = 0; a < neighbours; ++a) IW(i, knn[static_cast<std::size_t>(i)][static_cast<std::size_t>(a)]) -= w[a];
  }
  const Eigen::MatrixXd M = IW.transpose() * IW;
  // Skip the bottom (constant) eigenvector.
  Eigen::MatrixXd X = ascending_eigenvectors(M, 1, latent_dim) * std::sqrt(static_cast<double>(n));
  fix_signs(X);
  return X;
}

Eigen::MatrixXd laplacian_eigenmap_embedding(const Eigen::Ref<const Eigen::MatrixXd>& Y, int latent_dim, int neighbours,
                                             double heat_kernel_width) {
  check_inputs(Y, latent_dim, "Laplacian-eigenmap initialisation");
  check_neighbours(Y, neighbours, "Laplacian-eigenmap initialisation");
  const auto adj = symmetric_knn_graph(Y, neighbours);
  require_connected(adj, neighbours, "Laplacian-eigenmap initialisation");
  const Eigen::Index n = Y.rows();
  double t = heat_kernel_width;
  if (!(t > 0)) {
    double sum = 0.0;
    long count = 0;
    for (Eigen::Index i = 0; i < n; ++i)
      for (int j : adj[static_cast<std::size_t>(i)]) {
        sum += (Y.row(i) - Y.row(j)).squaredNorm();
        ++count;
      }
    t = count > 0 && sum > 0 ? sum / static_cast<double>(count) : 1.0;
  }
  Eigen::MatrixXd Wg = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int j : adj[static_cast<std::size_t>(i)]) Wg(i, j) = std::exp(-(Y.row(i) - Y.row(j)).squaredNorm() / t);
  const Eigen::VectorXd degree = Wg.rowwise().sum();
  // L v = lambda D v  <=>  D^-1/2 L D^-1/2 u = lambda u with v = D^-1/2 u.
  const Eigen::VectorXd inv_sqrt_d = degree.cwiseSqrt().cwiseInverse();
  Eigen::MatrixXd Lsym = -(inv_sqrt_d.asDiagonal() * Wg * inv_sqrt_d.asDiagonal());
  Lsym.diagonal().array() += 1.0;
  Eigen::MatrixXd X = inv_sqrt_d.asDiagonal() * ascending_eigenvectors(Lsym, 1, latent_dim);
  fix_signs(X);
  return X;
}

Eigen::MatrixXd circle_embedding(const Eigen::Ref<const Eigen::MatrixXd>& Y, int latent_dim,
                                 const std::vector<int>& lengths_in) {
  check_inputs(Y, latent_dim, "circle initialisation");
  if (latent_dim < 2)
    throw InvalidArgument("circle initialisation: expected a latent dimension >= 2, found " + std::to_string(latent_dim));
  const auto lengths = resolve_sequence_lengths(lengths_in, static_cast<int>(Y.rows()), "circle initialisation");
  Eigen::MatrixXd X(Y.rows(), latent_dim);
  int row = 0;
  for (int len : lengths) {
    for (int t = 0; t < len; ++t) {
      const double phase = 2.0 * std::numbers::pi * t / len;
      X(row + t, 0) = std::cos(phase);
      X(row + t, 1) = std::sin(phase);
    }
    row += len;
  }
  if (latent_dim > 2) X.rightCols(latent_dim - 2) = pca_embedding(Y, latent_dim).rightCols(latent_dim - 2);
  return X;
}

bool LatentInitOptions::IsValid(std::string* error) const {
  if (neighbours < 1) return invalid_option(error, "neighbours (k of the kNN graph) must be >= 1, found " + std::to_string(neighbours));
  if (!(lle_regularization >= 0) || !std::isfinite(lle_regularization))
    return invalid_option(error, "lle_regularization must be >= 0, found " + number_text(lle_regularization));
  if (!std::isfinite(heat_kernel_width))
    return invalid_option(error, "heat_kernel_width must be finite (<= 0: from the kNN distances), found " + number_text(heat_kernel_width));
  return true;
}

Eigen::MatrixXd initial_latent_positions(const Eigen::Ref<const Eigen::MatrixXd>& Y, int latent_dim, LatentInit method,
                                         const std::vector<int>& lengths, const LatentInitOptions& options) {
  if (std::string why; !options.IsValid(&why)) throw InvalidArgument("latent initialisation: " + why);
  Eigen::MatrixXd X;
  switch (method) {
    case LatentInit::kPca: X = pca_embedding(Y, latent_dim); break;
    case LatentInit::kIsomap: X = isomap_embedding(Y, latent_dim, options.neighbours); break;
    case LatentInit::kLle: X = lle_embedding(Y, latent_dim, options.neighbours, options.lle_regularization); break;
    case LatentInit::kLaplacianEigenmaps:
      X = laplacian_eigenmap_embedding(Y, latent_dim, options.neighbours, options.heat_kernel_width);
      break;
    case LatentInit::kCircle: X = circle_embedding(Y, latent_dim, lengths); break;
  }
  if (options.standardize) standardize_columns(X);
  return X;
}

}  // namespace priortrack::gp
