#include "priortrack/gp/latent_plot.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/gpdm.h"
#include "priortrack/gp/sequences.h"
#include "priortrack/gp/sgplvm.h"

namespace priortrack::gp {

namespace {

const cv::Scalar kActive(255, 80, 0);     // blue (BGR)
const cv::Scalar kInactive(200, 0, 200);  // magenta
const cv::Scalar kLink(0, 170, 0);        // green
const cv::Scalar kJump(0, 0, 255);        // red

cv::Point to_point(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))};
}

// Values of the hidden coordinates to evaluate (one vector per combination).
std::vector<Eigen::VectorXd> hidden_settings(const Eigen::Ref<const Eigen::MatrixXd>& X, int axis_u, int axis_v,
                                             const LatentPlotOptions& o) {
  const Eigen::Index d = X.cols();
  Eigen::VectorXd base = X.colwise().mean().transpose();
  std::vector<int> hidden;
  for (int a = 0; a < d; ++a)
    if (a != axis_u && a != axis_v) hidden.push_back(a);
  std::vector<Eigen::VectorXd> settings{base};
  if (o.hidden_axes == HiddenAxes::kSliceAtMean || hidden.empty()) return settings;
  // Only the first hidden axis is maximised over (the third for d = 3); the others stay at
  // their mean, which keeps the cost linear in third_axis_samples.
  for (int a : {hidden.front()}) {
    const double lo = X.col(a).minCoeff(), hi = X.col(a).maxCoeff();
    std::vector<Eigen::VectorXd> next;
    for (const Eigen::VectorXd& s : settings)
      for (int k = 0; k < o.third_axis_samples; ++k) {
        Eigen::VectorXd v = s;
        v[a] = o.third_axis_samples == 1 ? 0.5 * (lo + hi) : lo + (hi - lo) * k / (o.third_axis_samples - 1);
        next.push_back(v);
      }
    settings = std::move(next);
  }
  return settings;
}

void check(const PosePrior& prior, const Eigen::Ref<const Eigen::MatrixXd>& X, const LatentPlotOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw InvalidArgument("latent plot options: " + why);
  if (X.cols() < 2) throw InvalidArgument("latent plot: expected a latent space of dimension >= 2, found " + std::to_string(X.cols()));
  if (X.cols() != prior.latent_dim())
    throw InvalidArgument("latent plot: expected latent positions of dimension " + std::to_string(prior.latent_dim()) +
                          ", found " + std::to_string(X.cols()));
  if (X.rows() == 0 || !X.allFinite()) throw InvalidArgument("latent plot: expected finite training latent positions");
}

cv::Mat render_panel(const PosePrior& prior, const Eigen::Ref<const Eigen::MatrixXd>& X, const std::vector<int>& lengths,
                     const std::vector<bool>& is_active, int axis_u, int axis_v, const LatentPlotOptions& o) {
  const LatentMap map = latent_map(prior, X, axis_u, axis_v, o);
  const double lo = map.value.minCoeff(), hi = map.value.maxCoeff();
  const double scale = hi > lo ? 255.0 / (hi - lo) : 0.0;
  cv::Mat grey(o.panel_height, o.panel_width, CV_8UC1);
  for (int r = 0; r < o.panel_height; ++r)
    for (int c = 0; c < o.panel_width; ++c)
      grey.at<std::uint8_t>(r, c) = cv::saturate_cast<std::uint8_t>((map.value(r, c) - lo) * scale);
  cv::Mat panel;
  cv::cvtColor(grey, panel, cv::COLOR_GRAY2BGR);
  if (o.draw_links) {
    const std::vector<int> jumps = jump_steps(X, lengths, o.jump_factor);
    std::vector<bool> is_jump(static_cast<std::size_t>(X.rows()), false);
    for (int j : jumps) is_jump[static_cast<std::size_t>(j)] = true;
    int row = 0;
    for (int len : lengths) {
      for (int t = 0; t + 1 < len; ++t) {
        const int i = row + t;
        const bool jump = is_jump[static_cast<std::size_t>(i)];
        cv::line(panel, to_point(map.pixel(X.row(i).transpose())), to_point(map.pixel(X.row(i + 1).transpose())),
                 jump ? kJump : kLink, jump ? 2 : 1, cv::LINE_AA);
      }
      row += len;
    }
  }
  if (o.draw_points) {
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      const bool active = is_active[static_cast<std::size_t>(i)];
      cv::drawMarker(panel, to_point(map.pixel(X.row(i).transpose())), active ? kActive : kInactive, cv::MARKER_CROSS,
                     active ? 9 : 7, 1, cv::LINE_AA);
    }
  }
  return panel;
}

}  // namespace

bool LatentPlotOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (panel_width < 8 || panel_height < 8 || panel_width > 8192 || panel_height > 8192)
    return fail("panel size must be between 8 and 8192 pixels, found " + std::to_string(panel_width) + "x" +
                std::to_string(panel_height));
  if (!(margin >= 0.0 && margin <= 10.0)) return fail("margin must be in [0, 10]");
  if (third_axis_samples < 1 || third_axis_samples > 256) return fail("third_axis_samples must be in [1, 256]");
  if (grid_step < 1 || grid_step > 64) return fail("grid_step must be in [1, 64], found " + std::to_string(grid_step));
  if (!(jump_factor > 0)) return fail("jump_factor must be > 0");
  return true;
}

Eigen::Vector2d LatentMap::pixel(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  const double w = static_cast<double>(value.cols() - 1), h = static_cast<double>(value.rows() - 1);
  return {(x[axis_u] - u_min) / (u_max - u_min) * w, (v_max - x[axis_v]) / (v_max - v_min) * h};
}

LatentMap latent_map(const PosePrior& prior, const Eigen::Ref<const Eigen::MatrixXd>& X, int axis_u, int axis_v,
                     const LatentPlotOptions& o) {
  check(prior, X, o);
  const int d = static_cast<int>(X.cols());
  if (axis_u < 0 || axis_v < 0 || axis_u >= d || axis_v >= d || axis_u == axis_v)
    throw InvalidArgument("latent plot: expected two distinct axes in [0, " + std::to_string(d) + "), found " +
                          std::to_string(axis_u) + " and " + std::to_string(axis_v));
  LatentMap map;
  map.axis_u = axis_u;
  map.axis_v = axis_v;
  auto frame = [&](int a, double& lo, double& hi) {
    lo = X.col(a).minCoeff();
    hi = X.col(a).maxCoeff();
    double extent = hi - lo;
    if (!(extent > 0)) extent = 1.0;
    lo -= o.margin * extent;
    hi += o.margin * extent;
    if (!(hi > lo)) hi = lo + 1.0;
  };
  frame(axis_u, map.u_min, map.u_max);
  frame(axis_v, map.v_min, map.v_max);
  const int W = o.panel_width, H = o.panel_height;
  const double D = static_cast<double>(prior.pose_dim());
  const std::vector<Eigen::VectorXd> settings = hidden_settings(X, axis_u, axis_v, o);
  // v(x) is evaluated on every grid_step-th pixel (the last row and column included). A cell
  // of that grid is then filled by bilinear interpolation of its corners, unless its estimated
  // interpolation error exceeds kRefine of the map's range or a training point lies in it (v
  // peaks sharply at the training points): such cells are evaluated at every pixel.
  constexpr double kRefine = 0.002;
  const int s = o.grid_step;
  std::vector<int> cols, rows;
  for (int c = 0; c < W; c += s) cols.push_back(c);
  if (cols.back() != W - 1) cols.push_back(W - 1);
  for (int r = 0; r < H; r += s) rows.push_back(r);
  if (rows.back() != H - 1) rows.push_back(H - 1);
  map.value = Eigen::MatrixXd::Constant(H, W, std::numeric_limits<double>::quiet_NaN());
  // v at the listed pixels, maximised over the hidden settings, in batches of kBatch queries.
  constexpr std::size_t kBatch = 512;
  auto evaluate = [&](const std::vector<std::pair<int, int>>& pixels) {
    Eigen::MatrixXd Q;
    Eigen::VectorXd var;
    for (std::size_t start = 0; start < pixels.size(); start += kBatch) {
      const std::size_t n = std::min(kBatch, pixels.size() - start);
      Q.resize(static_cast<Eigen::Index>(n), d);
      Eigen::VectorXd best = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(n), -std::numeric_limits<double>::infinity());
      for (const Eigen::VectorXd& hidden : settings) {
        for (std::size_t k = 0; k < n; ++k) {
          const auto [r, c] = pixels[start + k];
          const auto row = static_cast<Eigen::Index>(k);
          Q.row(row) = hidden.transpose();
          Q(row, axis_u) = map.u_min + (map.u_max - map.u_min) * c / (W - 1);
          Q(row, axis_v) = map.v_max - (map.v_max - map.v_min) * r / (H - 1);
        }
        prior.predict_batch(Q, nullptr, &var);
        for (Eigen::Index k = 0; k < Q.rows(); ++k)
          best[k] = std::max(best[k], -0.5 * D * std::log(var[k]) - 0.5 * Q.row(k).squaredNorm());
      }
      for (std::size_t k = 0; k < n; ++k) map.value(pixels[start + k].first, pixels[start + k].second) = best[static_cast<Eigen::Index>(k)];
    }
  };
  std::vector<std::pair<int, int>> pixels;
  for (int r : rows)
    for (int c : cols) pixels.emplace_back(r, c);
  evaluate(pixels);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int r : rows)
    for (int c : cols) lo = std::min(lo, map.value(r, c)), hi = std::max(hi, map.value(r, c));
  // Cells holding a training point (their projection onto the plotted plane).
  const std::size_t nr = rows.size(), nc = cols.size();
  std::vector<bool> holds_point((nr - 1) * (nc - 1), false);
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    const Eigen::Vector2d p = map.pixel(X.row(i).transpose());
    const int ci = std::clamp(static_cast<int>(p.x()) / s, 0, static_cast<int>(nc) - 2);
    const int ri = std::clamp(static_cast<int>(p.y()) / s, 0, static_cast<int>(nr) - 2);
    holds_point[static_cast<std::size_t>(ri) * (nc - 1) + static_cast<std::size_t>(ci)] = true;
  }
  // Linear interpolation errs by about a second difference / 8: the largest one, along rows or
  // columns, at a cell's corners bounds its error.
  Eigen::MatrixXd bend = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(nr), static_cast<Eigen::Index>(nc));
  auto at = [&](std::size_t ri, std::size_t ci) { return map.value(rows[ri], cols[ci]); };
  for (std::size_t ri = 0; ri < nr; ++ri)
    for (std::size_t ci = 0; ci < nc; ++ci) {
      double b = 0.0;
      if (ci > 0 && ci + 1 < nc) b = std::max(b, std::abs(at(ri, ci - 1) - 2 * at(ri, ci) + at(ri, ci + 1)));
      if (ri > 0 && ri + 1 < nr) b = std::max(b, std::abs(at(ri - 1, ci) - 2 * at(ri, ci) + at(ri + 1, ci)));
      bend(static_cast<Eigen::Index>(ri), static_cast<Eigen::Index>(ci)) = std::isfinite(b) ? b : std::numeric_limits<double>::infinity();
    }
  pixels.clear();
  std::vector<std::pair<int, int>> interpolated;  // cells (row index, column index)
  for (std::size_t ri = 0; ri + 1 < nr; ++ri)
    for (std::size_t ci = 0; ci + 1 < nc; ++ci) {
      const int r0 = rows[ri], r1 = rows[ri + 1], c0 = cols[ci], c1 = cols[ci + 1];
      const auto R = static_cast<Eigen::Index>(ri), C = static_cast<Eigen::Index>(ci);
      const double error = bend.block(R, C, 2, 2).maxCoeff() / 8.0;
      if (holds_point[ri * (nc - 1) + ci] || !(error <= kRefine * (hi - lo))) {
        for (int r = r0; r <= r1; ++r)
          for (int cc = c0; cc <= c1; ++cc)
            if (std::isnan(map.value(r, cc))) pixels.emplace_back(r, cc), map.value(r, cc) = 0.0;  // claimed
      } else {
        interpolated.emplace_back(static_cast<int>(ri), static_cast<int>(ci));
      }
    }
  evaluate(pixels);
  for (const auto& [ri, ci] : interpolated) {
    const int r0 = rows[static_cast<std::size_t>(ri)], r1 = rows[static_cast<std::size_t>(ri) + 1];
    const int c0 = cols[static_cast<std::size_t>(ci)], c1 = cols[static_cast<std::size_t>(ci) + 1];
    const double a = map.value(r0, c0), b = map.value(r0, c1), c = map.value(r1, c0), e = map.value(r1, c1);
    for (int r = r0; r <= r1; ++r)
      for (int cc = c0; cc <= c1; ++cc) {
        if (!std::isnan(map.value(r, cc))) continue;  // evaluated (a corner, or a refined neighbour's edge)
        const double fy = static_cast<double>(r - r0) / (r1 - r0), fx = static_cast<double>(cc - c0) / (c1 - c0);
        map.value(r, cc) = (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * e);
      }
  }
  return map;
}

void write_latent_plot(const std::filesystem::path& path, const PosePrior& prior, const Eigen::Ref<const Eigen::MatrixXd>& X,
                       const std::vector<int>& lengths_in, const std::vector<int>& active,
                       const LatentPlotOptions& o) {
  check(prior, X, o);
  const auto lengths = resolve_sequence_lengths(lengths_in, static_cast<int>(X.rows()), "latent plot");
  std::vector<bool> is_active(static_cast<std::size_t>(X.rows()), active.empty());
  for (int i : active) {
    if (i < 0 || i >= X.rows())
      throw InvalidArgument("latent plot: active-set index " + std::to_string(i) + " outside [0, " +
                            std::to_string(X.rows()) + ")");
    is_active[static_cast<std::size_t>(i)] = true;
  }
  std::vector<std::pair<int, int>> panels{{0, 1}};
  if (o.all_pairs && X.cols() >= 3) panels = {{0, 1}, {0, 2}, {1, 2}};
  std::vector<cv::Mat> images;
  for (const auto& [u, v] : panels) images.push_back(render_panel(prior, X, lengths, is_active, u, v, o));
  cv::Mat image;
  if (images.size() == 1)
    image = images[0];
  else
    cv::hconcat(images, image);
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", image, png)) throw IoError("cannot encode a PNG for '" + path.string() + "'");
  write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

void write_latent_plot(const std::filesystem::path& path, const Sgplvm& model, const LatentPlotOptions& options) {
  write_latent_plot(path, model.pose_prior(), model.latent_positions(), model.sequence_lengths(), model.active_set(),
                    options);
}

void write_latent_plot(const std::filesystem::path& path, const Gpdm& model, const LatentPlotOptions& options) {
  write_latent_plot(path, model.pose_prior(), model.latent_positions(), model.sequence_lengths(), {}, options);
}

}  // namespace priortrack::gp
