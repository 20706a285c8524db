// priortrack/gp/latent_plot.h — pictures of learned latent spaces (figs. 5.3, 5.4, 5.9, 6.4).
//
// The background is the thesis's map of where poses are likely,
//
//   v(x) = -(D/2) ln sigma^2(x) - |x|^2 / 2          (sigma^2 of eq. 5.13, fig. 5.3)
//
// drawn in greyscale, bright = likely, scaled linearly between its minimum and maximum over
// the panel. On top: the training latent positions (crosses; active-set points blue, the
// others magenta), and the temporal links between consecutive poses of each sequence (green
// lines; jumps — steps longer than jump_factor = 5 times the median step, gp/sequences.h —
// red, as in figs. 7.14-7.15). Image coordinates: the first plotted latent axis grows to the
// right, the second upwards; the panel covers the training positions plus `margin` (a fraction
// of their extent) on every side.
//
// Latent spaces of d >= 3 dimensions are shown on two axes at a time. The hidden coordinate
// (the first hidden one when d > 3; any others are held at their mean) is either maximised
// over (kMaxOver, default: each pixel shows the best v over `third_axis_samples` values
// spanning its training range — a projection that never hides a likely region) or held at the
// mean of the training positions (kSliceAtMean, a true slice). `all_pairs` draws the three
// panels (0,1), (0,2), (1,2) side by side (d >= 3).
//
//   gp::LatentPlotOptions options;
//   gp::write_latent_plot("walk_latent.png", model, options);
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <vector>

#include "priortrack/gp/pose_prior.h"

namespace priortrack::gp {

class Sgplvm;
class Gpdm;

enum class HiddenAxes { kMaxOver, kSliceAtMean };

struct LatentPlotOptions {
  int panel_width = 400;   ///< pixels
  int panel_height = 400;  ///< pixels
  double margin = 0.15;    ///< of the latent extent, on each side
  HiddenAxes hidden_axes = HiddenAxes::kMaxOver;
  int third_axis_samples = 12;
  /// v(x) is evaluated every grid_step pixels and interpolated bilinearly in between where it is
  /// flat (cells that hold a training point, or whose second differences predict an error above
  /// 0.2% of the map's range, are evaluated at every pixel; 1: every pixel everywhere). The
  /// default 4 evaluates about 1/16 of the pixels on a learned walk; the map differs from the
  /// per-pixel one by under 1% of its range (test LatentPlot.CoarseGridMatchesEveryPixel).
  int grid_step = 4;
  bool all_pairs = false;
  bool draw_points = true;
  bool draw_links = true;
  double jump_factor = 5.0;

  bool IsValid(std::string* error) const;
};

/// The background of one panel: v(x) on a panel_height x panel_width grid (row 0 at the top)
/// and the latent rectangle it covers.
struct LatentMap {
  Eigen::MatrixXd value;
  int axis_u = 0, axis_v = 1;   ///< latent axes along image x and image y
  double u_min = 0, u_max = 1;  ///< latent range of the columns (left to right)
  double v_min = 0, v_max = 1;  ///< latent range of the rows (bottom to top)
  /// Pixel (column, row) of a latent point, as drawn.
  Eigen::Vector2d pixel(const Eigen::Ref<const Eigen::VectorXd>& x) const;
};

/// v(x) for the plane of latent axes (axis_u, axis_v), framed around `X` (the training
/// latent positions).
LatentMap latent_map(const PosePrior& prior, const Eigen::Ref<const Eigen::MatrixXd>& X, int axis_u, int axis_v,
                     const LatentPlotOptions& options = {});

/// Writes a PNG (atomically). `X` holds all training latent positions (N x d), `lengths`
/// their sequences (empty = one), `active` the rows in the prior's active set (empty = all).
/// Throws InvalidArgument for d < 2 or bad options, IoError when the file cannot be written.
void write_latent_plot(const std::filesystem::path& path, const PosePrior& prior, const Eigen::Ref<const Eigen::MatrixXd>& X,
                       const std::vector<int>& lengths, const std::vector<int>& active,
                       const LatentPlotOptions& options = {});
void write_latent_plot(const std::filesystem::path& path, const Sgplvm& model, const LatentPlotOptions& options = {});
void write_latent_plot(const std::filesystem::path& path, const Gpdm& model, const LatentPlotOptions& options = {});

}  // namespace priortrack::gp
