#include <gtest/gtest.h>

#include <fstream>

#include "gp/gp_test_data.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/gpdm.h"
#include "priortrack/gp/latent_plot.h"
#include "priortrack/gp/sequences.h"
#include "support/test_support.h"

namespace priortrack::gp {
namespace {

// Width and height from a PNG's IHDR chunk (bytes 16-23, big-endian), after checking the
// signature; {-1, -1} if the file is not a PNG.
std::pair<int, int> png_size(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char b[24] = {};
  in.read(reinterpret_cast<char*>(b), 24);
  const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (!in || !std::equal(sig, sig + 8, b) || !std::equal(b + 12, b + 16, "IHDR")) return {-1, -1};
  auto be32 = [&](int o) { return (b[o] << 24) | (b[o + 1] << 16) | (b[o + 2] << 8) | b[o + 3]; };
  return {be32(16), be32(20)};
}

// Three well-separated clusters of latent points mapping to distinct poses.
PosePrior clustered_prior(int d, Eigen::MatrixXd* X_out) {
  const int n = 18;
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n, d);
  const Eigen::MatrixXd jitter = testdata::uniform(n, d, 3, -0.1, 0.1);
  for (int i = 0; i < n; ++i) {
    const int c = i / 6;
    X(i, 0) = c == 0 ? -1.5 : (c == 1 ? 1.5 : 0.0);
    X(i, 1) = c == 2 ? 1.5 : -0.5;
  }
  X += jitter;
  const Eigen::MatrixXd Y = testdata::uniform(n, 6, 4, -1, 1);
  *X_out = X;
  return PosePrior(X, Y, Eigen::VectorXd::Zero(6), Eigen::VectorXd::Ones(6), RbfKernel{1.0, 4.0, 1000.0});
}

TEST(LatentPlot, PngHasTheRequestedSizeAndPanels) {
  Eigen::MatrixXd X;
  const PosePrior prior = clustered_prior(3, &X);
  const auto dir = priortrack::testing::temp_dir("latent_plot");
  LatentPlotOptions o;
  o.panel_width = 64;
  o.panel_height = 48;
  write_latent_plot(dir / "one.png", prior, X, {6, 6, 6}, {0, 7, 14}, o);
  EXPECT_EQ(png_size(dir / "one.png"), std::make_pair(64, 48));
  o.all_pairs = true;
  o.hidden_axes = HiddenAxes::kSliceAtMean;
  write_latent_plot(dir / "three.png", prior, X, {}, {}, o);
  EXPECT_EQ(png_size(dir / "three.png"), std::make_pair(3 * 64, 48)) << "three pairwise panels side by side";
  EXPECT_THROW(write_latent_plot(dir / "bad.png", prior, X, {5, 5}, {}, o), InvalidArgument);
  o.panel_width = 2;
  EXPECT_THROW(write_latent_plot(dir / "bad.png", prior, X, {}, {}, o), InvalidArgument);
}

TEST(LatentPlot, BrightestPixelsLieNearTrainingPoints) {
  for (int d : {2, 3}) {
    Eigen::MatrixXd X;
    const PosePrior prior = clustered_prior(d, &X);
    LatentPlotOptions o;
    o.panel_width = 100;
    o.panel_height = 80;
    const LatentMap map = latent_map(prior, X, 0, 1, o);
    ASSERT_EQ(map.value.rows(), 80);
    ASSERT_EQ(map.value.cols(), 100);
    // The 20 brightest pixels of the background must each be within 6 px of a training point.
    std::vector<std::pair<double, Eigen::Vector2d>> pixels;
    for (int r = 0; r < 80; ++r)
      for (int c = 0; c < 100; ++c) pixels.push_back({map.value(r, c), Eigen::Vector2d(c, r)});
    std::partial_sort(pixels.begin(), pixels.begin() + 20, pixels.end(),
                      [](const auto& a, const auto& b) { return a.first > b.first; });
    for (int k = 0; k < 20; ++k) {
      double best = 1e9;
      for (Eigen::Index i = 0; i < X.rows(); ++i)
        best = std::min(best, (map.pixel(X.row(i).transpose()) - pixels[k].second).norm());
      EXPECT_LT(best, 6.0) << "d=" << d << ": bright pixel " << k << " at " << pixels[k].second.transpose()
                           << " is far from every training point";
    }
    // And the map itself is brighter on the data than in the empty corner.
    EXPECT_GT(map.value(map.value.rows() - 1, map.value.cols() / 2) + 1.0, map.value.minCoeff());
    const Eigen::Vector2d p0 = map.pixel(X.row(0).transpose());
    EXPECT_GT(map.value(static_cast<int>(p0.y()), static_cast<int>(p0.x())), map.value(0, map.value.cols() - 1))
        << "a training point is more likely than the top-right corner, d=" << d;
  }
}

TEST(LatentPlot, CoarseGridMatchesEveryPixel) {
  // The default grid_step interpolates between evaluated pixels; against the map evaluated at
  // every pixel it must stay within 1% of the map's range, for d = 2 and for the maximum over
  // the hidden axis (d = 3).
  for (int d : {2, 3}) {
    Eigen::MatrixXd X;
    const PosePrior prior = clustered_prior(d, &X);
    LatentPlotOptions fine;
    fine.panel_width = 200;
    fine.panel_height = 150;
    fine.grid_step = 1;
    LatentPlotOptions coarse = fine;
    coarse.grid_step = LatentPlotOptions{}.grid_step;
    ASSERT_GT(coarse.grid_step, 1);
    const LatentMap a = latent_map(prior, X, 0, 1, fine), b = latent_map(prior, X, 0, 1, coarse);
    ASSERT_EQ(b.value.rows(), 150);
    ASSERT_EQ(b.value.cols(), 200);
    const double range = a.value.maxCoeff() - a.value.minCoeff();
    EXPECT_LT((a.value - b.value).cwiseAbs().maxCoeff(), 0.01 * range) << "d=" << d;
    // The grid pixels are evaluated, not interpolated.
    EXPECT_NEAR(a.value(0, 0), b.value(0, 0), 1e-9 * range) << "d=" << d;
    EXPECT_NEAR(a.value(149, 199), b.value(149, 199), 1e-9 * range) << "d=" << d;
  }
  LatentPlotOptions bad;
  bad.grid_step = 0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("grid_step"), std::string::npos) << why;
}

TEST(LatentPlot, JumpsAreCountedWithinSequencesOnly) {
  Eigen::MatrixXd X(8, 2);
  X << 0, 0, 0.1, 0, 0.2, 0, 0.3, 0, 3.0, 0,  // step 3 -> 4 is a jump (2.7 vs median 0.1)
      10, 10, 10.1, 10, 10.2, 10;             // the gap to row 5 is a sequence boundary
  EXPECT_NEAR(median_step(X, {5, 3}), 0.1, 1e-12);
  EXPECT_EQ(jump_steps(X, {5, 3}), std::vector<int>{3});
  EXPECT_EQ(count_jumps(X, {5, 3}), 1);
  EXPECT_EQ(count_jumps(X, {8}), 2) << "as one sequence the boundary is a jump too";
  EXPECT_EQ(count_jumps(X, {5, 3}, 50.0), 0);
  EXPECT_THROW(count_jumps(X, {5, 3}, 0.0), InvalidArgument);
}

TEST(LatentPlot, ModelOverloadsWriteFiles) {
  const Eigen::MatrixXd poses = testdata::periodic_motion(16, 4, 8, 8.0);
  TrainingSet data = make_training_set(poses, {8, 8});
  const Eigen::MatrixXd X = initial_latent_positions(data.Y, 3, LatentInit::kPca);
  const Gpdm model(std::move(data), X, RbfKernel{1, 1, 100}, LinearRbfKernel{1, 1, 0.1, 100}, Eigen::VectorXd::Ones(4), 1.0);
  const auto dir = priortrack::testing::temp_dir("latent_plot_model");
  LatentPlotOptions o;
  o.panel_width = o.panel_height = 32;
  write_latent_plot(dir / "gpdm.png", model, o);
  EXPECT_EQ(png_size(dir / "gpdm.png"), std::make_pair(32, 32)) << "one panel of the requested size";
  o.all_pairs = true;
  write_latent_plot(dir / "gpdm_pairs.png", model, o);
  EXPECT_EQ(png_size(dir / "gpdm_pairs.png"), std::make_pair(3 * 32, 32)) << "the three pairs of the 3-D latent space";
}

}  // namespace
}  // namespace priortrack::gp
