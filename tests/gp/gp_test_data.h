// tests/gp/gp_test_data.h — small deterministic data sets for the GP tests.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace priortrack::gp::testdata {

/// Random matrix with entries uniform in [lo, hi] from a fixed seed.
inline Eigen::MatrixXd uniform(Eigen::Index rows, Eigen::Index cols, unsigned seed, double lo = -1.0, double hi = 1.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = u(rng);
  return m;
}

/// A periodic "gait-like" motion: N poses of dimension D, a smooth function of the phase
/// 2 pi t / period (first and second harmonics mixed by a fixed random matrix), plus small
/// noise. Every column varies.
inline Eigen::MatrixXd periodic_motion(int n, int dim, unsigned seed, double period = 0.0, double noise = 0.01) {
  if (period <= 0) period = n;
  const Eigen::MatrixXd mix = uniform(4, dim, seed, -1.0, 1.0);
  std::mt19937 rng(seed + 1);
  std::normal_distribution<double> g(0.0, noise);
  Eigen::MatrixXd Y(n, dim);
  for (int t = 0; t < n; ++t) {
    const double a = 2.0 * std::numbers::pi * t / period;
    const Eigen::RowVector4d basis(std::cos(a), std::sin(a), 0.5 * std::cos(2 * a), 0.5 * std::sin(2 * a));
    Y.row(t) = basis * mix;
    for (int j = 0; j < dim; ++j) Y(t, j) += g(rng) + 0.1 * j;
  }
  return Y;
}

/// Whitespace-separated numbers, one matrix row per line (the format of shared/data/bench).
inline Eigen::MatrixXd read_matrix_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::vector<double> row;
    double v;
    while (ss >> v) row.push_back(v);
    if (!row.empty()) rows.push_back(std::move(row));
  }
  if (rows.empty()) throw std::runtime_error(path.string() + ": no numbers");
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows[0].size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].size() != rows[0].size()) throw std::runtime_error(path.string() + ": ragged rows");
    for (std::size_t j = 0; j < rows[i].size(); ++j) m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = rows[i][j];
  }
  return m;
}

}  // namespace priortrack::gp::testdata
