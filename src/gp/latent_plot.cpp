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
  map.value = Eigen::MatrixXd::Constant(H, W, -std::numeric_limits<double>::infinity());
  // One image row at a time keeps the query matrix small.
  Eigen::MatrixXd Q(W, d);
  Eigen::VectorXd var;
  for (const Eigen::VectorXd& hidden : settings) {
    for (int r = 0; r < H; ++r) {
      const double v = map.v_max - (map.v_max - map.v_min) * r / (H - 1);
      for (int c = 0; c < W; ++c) {
        Q.row(c) = hidden.transpose();
        Q(c, axis_u) = map.u_min + (map.u_max - map.u_min) * c / (W - 1);
        Q(c, axis_v) = v;
      }
      prior.predict_batch(Q, nullptr, &var);
      for (int c = 0; c < W; ++c) {
        const double value = -0.5 * D * std::log(var[c]) - 0.5 * Q.row(c).squaredNorm();
        map.value(r, c) = std::max(map.value(r, c), value);
      }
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
