// src/track/cost_support.h — private helpers of the tracker's residual blocks (the public costs
// of include/priortrack/track/*_cost.h): the finiteness check of parameter blocks, and what the
// image terms on the body volume share (silhouette, stereo and flow): the robust
// residual psi and the chain from a VolumeGradient (d e / d world twist of each joint frame) to
// the frame's parameters (z, phi, pose).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "priortrack/body/volume.h"
#include "priortrack/core/error.h"
#include "priortrack/track/body_model.h"

namespace priortrack::detail {

/// The checks every robust image term's options share: weight >= 0, sigma > 0, cauchy_scale > 0
/// (all finite); `sigma_name` names the sigma field in the message.
inline bool valid_robust_term(double weight, double sigma, double cauchy_scale, const char* sigma_name, std::string* error) {
  if (!(weight >= 0) || !std::isfinite(weight)) return invalid_option(error, "weight must be >= 0, found " + number_text(weight));
  if (!(sigma > 0) || !std::isfinite(sigma))
    return invalid_option(error, std::string(sigma_name) + " must be > 0, found " + number_text(sigma));
  if (!(cauchy_scale > 0) || !std::isfinite(cauchy_scale))
    return invalid_option(error, "cauchy_scale must be > 0, found " + number_text(cauchy_scale));
  return true;
}

/// True when the n values are finite.
inline bool all_finite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

/// psi(s) = c sqrt(ln(1 + s^2 / c^2)) with the sign of s (so psi^2 = the Cauchy rho), and
/// d psi / d s in *d.
inline double cauchy_psi(double s, double c, double* d) {
  const double q = s / c;
  if (std::abs(q) < 1e-6) {
    *d = 1.0;
    return s;
  }
  const double psi = std::copysign(c * std::sqrt(std::log1p(q * q)), s);
  *d = s / ((1.0 + q * q) * psi);
  return psi;
}

/// Zeroes the Jacobians of a frame block (z: 3, phi: 3, pose: n columns) of `rows` residuals.
inline void zero_frame_jacobians(double** jacobians, int rows, int n) {
  if (!jacobians) return;
  for (int b = 0; b < 3; ++b)
    if (jacobians[b]) std::fill(jacobians[b], jacobians[b] + static_cast<long>(rows) * (b < 2 ? 3 : n), 0.0);
}

/// row += f * d e / d (z, phi, pose) for a gradient of e computed on the volume posed with the
/// frames of `ws`; `twists` from FrameKinematics::joint_twists. For a twist column (g_w, g_v)
/// (points move by omega x x + v) and a frame moving with angular velocity omega and origin
/// velocity v_j: d e = (g_w - p_j x g_v) . omega + g_v . v_j.
inline void add_volume_row(const VolumeGradient& gradient, const FkWorkspace& ws, const Eigen::MatrixXd& twists,
                           double f, Eigen::RowVectorXd* row) {
  if (f == 0.0) return;
  for (int j : ws.evaluated) {
    const auto g = gradient.twist.col(j);
    if (g.isZero(0.0)) continue;
    const Eigen::Vector3d gw = g.head<3>(), gv = g.tail<3>();
    const Eigen::Vector3d& pj = ws.world_p_joint[static_cast<size_t>(j)];
    const Eigen::Vector3d cw = gw - pj.cross(gv);
    row->noalias() += f * (cw.transpose() * twists.middleRows(6 * j, 3) + gv.transpose() * twists.middleRows(6 * j + 3, 3));
  }
}

}  // namespace priortrack::detail
