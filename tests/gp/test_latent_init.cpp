#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <numeric>

#include "gp/gp_test_data.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/latent_init.h"
#include "priortrack/gp/training_data.h"
#include "support/test_support.h"

namespace priortrack::gp {
namespace {

// Spearman rank correlation.
double rank_correlation(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  auto ranks = [](const Eigen::VectorXd& v) {
    std::vector<int> idx(static_cast<std::size_t>(v.size()));
    std::iota(idx.begin(), idx.end(), 0);
    std::sort(idx.begin(), idx.end(), [&](int i, int j) { return v[i] < v[j]; });
    Eigen::VectorXd r(v.size());
    for (std::size_t k = 0; k < idx.size(); ++k) r[idx[k]] = static_cast<double>(k);
    return r;
  };
  const Eigen::VectorXd ra = ranks(a), rb = ranks(b);
  const Eigen::VectorXd ca = ra.array() - ra.mean(), cb = rb.array() - rb.mean();
  return ca.dot(cb) / (ca.norm() * cb.norm());
}

// A 306-degree arc of the unit circle (a 1-D manifold) embedded isometrically in 5-D: PCA
// folds its two ends together, graph methods unroll it.
Eigen::MatrixXd arc(int n, Eigen::VectorXd* t_out) {
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, 1.7 * 3.141592653589793);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(testdata::uniform(5, 5, 17)).householderQ();
  Eigen::MatrixXd Y(n, 5);
  for (int i = 0; i < n; ++i) Y.row(i) = Eigen::RowVector2d(std::cos(t[i]), std::sin(t[i])) * Q.topRows(2);
  *t_out = t;
  return Y;
}

TEST(LatentInit, PcaRecoversALinearSubspace) {
  const Eigen::MatrixXd Z = testdata::uniform(50, 2, 3, -2, 2);
  const Eigen::MatrixXd A = testdata::uniform(2, 8, 4);
  const Eigen::MatrixXd Y = (Z * A).rowwise() + Eigen::RowVectorXd::LinSpaced(8, 1, 8);
  const Eigen::MatrixXd X = pca_embedding(Y, 2);
  // Unit sample variance, uncorrelated columns (whitened PCA).
  const Eigen::MatrixXd Xc = X.rowwise() - X.colwise().mean();
  const Eigen::MatrixXd cov = Xc.transpose() * Xc / 49.0;
  EXPECT_LT((cov - Eigen::Matrix2d::Identity()).norm(), 1e-10);
  // The true coordinates are an affine function of X.
  Eigen::MatrixXd design(50, 3);
  design << X, Eigen::VectorXd::Ones(50);
  const Eigen::MatrixXd coef = design.colPivHouseholderQr().solve(Z);
  EXPECT_LT((design * coef - Z).norm(), 1e-9);
  EXPECT_EQ(X, pca_embedding(Y, 2)) << "deterministic";
  EXPECT_THROW(pca_embedding(Y, 3), InvalidArgument) << "rank 2 data cannot give 3 components";
}

TEST(LatentInit, GraphMethodsUnrollAnArc) {
  Eigen::VectorXd t;
  const Eigen::MatrixXd Y = arc(80, &t);
  LatentInitOptions o;
  o.neighbours = 6;
  for (LatentInit m : {LatentInit::kIsomap, LatentInit::kLle, LatentInit::kLaplacianEigenmaps}) {
    const Eigen::MatrixXd X = initial_latent_positions(Y, 1, m, {}, o);
    EXPECT_GT(std::abs(rank_correlation(X.col(0), t)), 0.99) << latent_init_name(m) << " should order points along the arc";
    EXPECT_NEAR(X.col(0).mean(), 0.0, 1e-9) << latent_init_name(m);
    EXPECT_NEAR(X.col(0).squaredNorm() / 79.0, 1.0, 1e-9) << latent_init_name(m) << " standardised";
  }
  const Eigen::MatrixXd P = initial_latent_positions(Y, 1, LatentInit::kPca);
  EXPECT_LT(std::abs(rank_correlation(P.col(0), t)), 0.95) << "PCA cannot unroll the arc (sanity check of the data)";
  // 2-D embeddings work too and are finite.
  for (LatentInit m : {LatentInit::kIsomap, LatentInit::kLle, LatentInit::kLaplacianEigenmaps})
    EXPECT_TRUE(initial_latent_positions(Y, 2, m, {}, o).allFinite()) << latent_init_name(m);
}

TEST(LatentInit, IsomapGeodesicsAlongALine) {
  Eigen::MatrixXd Y(6, 2);
  for (int i = 0; i < 6; ++i) Y.row(i) << 2.0 * i, 0.0;
  const Eigen::MatrixXd G = graph_geodesic_distances(Y, 1);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(G(i, j), 2.0 * std::abs(i - j), 1e-12) << i << "," << j;
  const auto knn = nearest_neighbours(Y, 2);
  EXPECT_EQ(knn[0], (std::vector<int>{1, 2}));
  EXPECT_EQ(knn[3], (std::vector<int>{2, 4}));
}

TEST(LatentInit, DisconnectedNeighbourhoodGraphIsRefused) {
  Eigen::MatrixXd Y = testdata::uniform(20, 3, 5);
  Y.bottomRows(10).array() += 100.0;
  for (LatentInit m : {LatentInit::kIsomap, LatentInit::kLle, LatentInit::kLaplacianEigenmaps}) {
    LatentInitOptions o;
    o.neighbours = 3;
    try {
      initial_latent_positions(Y, 2, m, {}, o);
      ADD_FAILURE() << latent_init_name(m) << " accepted a disconnected graph";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("disconnected"), std::string::npos) << e.what();
    }
  }
  LatentInitOptions bad;
  bad.neighbours = 20;
  EXPECT_THROW(initial_latent_positions(Y, 2, LatentInit::kIsomap, {}, bad), InvalidArgument);
}

TEST(LatentInit, CircleFollowsThePhaseOfEachSequence) {
  const Eigen::MatrixXd Y = testdata::periodic_motion(20, 6, 9, 10.0);
  LatentInitOptions raw;
  raw.standardize = false;
  const Eigen::MatrixXd X = initial_latent_positions(Y, 3, LatentInit::kCircle, {10, 10}, raw);
  for (int i = 0; i < 20; ++i) {
    EXPECT_NEAR(X.row(i).head(2).norm(), 1.0, 1e-12) << "row " << i << " on the unit circle";
    const double phase = std::atan2(X(i, 1), X(i, 0));
    const double expected = std::remainder(2.0 * 3.141592653589793 * (i % 10) / 10.0, 2.0 * 3.141592653589793);
    EXPECT_NEAR(std::remainder(phase - expected, 2 * 3.141592653589793), 0.0, 1e-12) << "row " << i;
  }
  EXPECT_LT((X.col(2) - pca_embedding(Y, 3).col(2)).norm(), 1e-12) << "third coordinate from PCA";
  EXPECT_THROW(initial_latent_positions(Y, 1, LatentInit::kCircle), InvalidArgument);
}

TEST(LatentInit, NamesRoundTrip) {
  for (LatentInit m : {LatentInit::kPca, LatentInit::kIsomap, LatentInit::kLle, LatentInit::kLaplacianEigenmaps,
                       LatentInit::kCircle})
    EXPECT_EQ(parse_latent_init(latent_init_name(m)), m);
  EXPECT_THROW(parse_latent_init("tsne"), InvalidArgument);
}

TEST(TrainingData, SubsamplingReplicationAndConstantColumns) {
  Eigen::MatrixXd poses(7, 3);
  for (int i = 0; i < 7; ++i) poses.row(i) << i, 10.0 * i, 5.0;
  TrainingDataOptions o;
  o.subsample = 2;
  o.replicate_first_pose = true;
  const TrainingSet set = make_training_set(poses, {4, 3}, o);
  // Sequence 1 keeps rows 0, 2 (+ replica of 0); sequence 2 keeps rows 4, 6 (+ replica of 4).
  EXPECT_EQ(set.source_rows, (std::vector<int>{0, 2, 0, 4, 6, 4}));
  EXPECT_EQ(set.sequence_lengths, (std::vector<int>{3, 3}));
  EXPECT_EQ(set.replica, (std::vector<bool>{false, false, true, false, false, true}));
  EXPECT_NEAR(set.mean[0], 3.0, 1e-12) << "mean over the distinct kept frames 0, 2, 4, 6";
  EXPECT_NEAR(set.Y(1, 1), 20.0 - 30.0, 1e-12);
  EXPECT_EQ(constant_columns(poses), std::vector<int>{2});
  const Eigen::MatrixXd reduced = remove_columns(poses, {2});
  EXPECT_EQ(reduced.cols(), 2);
  EXPECT_EQ(reduced.col(1), poses.col(1));
  EXPECT_THROW(remove_columns(poses, {3}), InvalidArgument);
  o.subsample = 0;
  EXPECT_THROW(make_training_set(poses, {}, o), InvalidArgument);
}

TEST(WalkData, PcaStartMatchesTheReferenceCode) {
  PRIORTRACK_DATA_OR_SKIP(y_path, "bench/walk0701_Y.txt");
  PRIORTRACK_DATA_OR_SKIP(x_path, "bench/walk0701_Xinit_pca.txt");
  const Eigen::MatrixXd Y = testdata::read_matrix_text(y_path);
  const Eigen::MatrixXd X_ref = testdata::read_matrix_text(x_path);
  ASSERT_EQ(Y.rows(), 130);
  ASSERT_EQ(Y.cols(), 50);
  EXPECT_EQ(constant_columns(Y).size(), 4u) << "the clavicle angles";
  const Eigen::MatrixXd X = initial_latent_positions(Y, 3, LatentInit::kPca);
  for (int c = 0; c < 3; ++c) {
    const double sign = X.col(c).dot(X_ref.col(c)) >= 0 ? 1.0 : -1.0;
    EXPECT_LT((sign * X.col(c) - X_ref.col(c)).lpNorm<Eigen::Infinity>(), 1e-8) << "principal component " << c;
  }
}

}  // namespace
}  // namespace priortrack::gp
