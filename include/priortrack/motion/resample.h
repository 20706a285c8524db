// priortrack/motion/resample.h — linear time warping between key postures and quaternion
// spherical-interpolation resampling of a motion to M samples with phase mu.
//
// Thesis 4.1 / 4.1.1: a motion vector y = [psi_1^T ... psi_M^T]^T (eq. 4.1, 4.2) is the motion
// sampled at M time steps; instead of the sample index n in [1, M] the normalised time, or
// phase, is used:
//
//     mu_n = (n - 1) / (M - 1),  mu_n in [0, 1]                                      (eq. 4.3)
//
// "we first manually identify a small number of key postures specific to each motion type. We
// then linearly time warp the motions so that the key postures are temporally aligned. The
// resulting motions are then re-sampled at regular time intervals using quaternion spherical
// interpolation." (walking / running: the key postures are consecutive heel strikes of one gait
// cycle, M = 33 for tracking, M = 100 for generation; golf: 4 key postures, M = 200.)
//
// Time warp: key frames k_0 < k_1 < ... < k_K (fractional source frame positions) are mapped
// to key phases 0 = m_0 < m_1 < ... < m_K = 1 (default m_i = i / K) and the map between them is
// piecewise linear:
//
//     frame(mu) = k_i + (mu - m_i) / (m_{i+1} - m_i) * (k_{i+1} - k_i),  mu in [m_i, m_{i+1}].
//
// Interpolation at a fractional source frame f = a + t (a = floor f, 0 <= t < 1), per joint:
//   * t == 0 (|f - round f| < 1e-9): that frame is returned exactly (so resampling at the
//     original times is lossless);
//   * translation channels: linear, (1 - t) q_a + t q_b (mm);
//   * one rotation channel: the angle moves along the shorter arc, which is what slerp does for
//     rotations about one fixed axis — exact, no Euler refit;
//   * two or three rotation channels: R = R(q) (the product of the channel rotations in
//     composition order, body/skeleton.h) at a and b, converted to unit quaternions,
//     slerp(t) along the shorter arc, and converted back to the joint's own channels with
//     fit_axis_angles (body/rotation.h) using the nearer source frame's angles as the
//     continuity reference (2 pi shifts and the Euler alternative solution follow that frame).
//     The conjugation by the joint's dof frame C (parent_T_joint = T * C R(q) C^T) commutes
//     with slerp — slerp(C R_a C^T, C R_b C^T) = C slerp(R_a, R_b) C^T — so R(q) is used directly.
//     With two channels the slerped rotation may leave the two-axis family; fit_axis_angles
//     returns angles that are exact inside the family and leave a residual rotation outside it
//     (reported by interpolate_frame_residual). Between consecutive mocap frames (a few
//     degrees apart) the geodesic leaves the family only to second order (< 2e-3 rad for
//     0.1 rad steps of both channels).
// Angles in radians, translations in mm, frame positions in source frames (0-based).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "priortrack/motion/motion.h"

namespace priortrack {

/// Every k-th frame (frames 0, k, 2k, ...), frame time scaled by k; k >= 1.
Motion subsample_motion(const Motion& motion, int k);

/// mu_n for n = 0 .. M-1 (eq. 4.3 with 0-based n: mu_n = n / (M - 1)); M >= 2.
std::vector<double> sample_phases(int num_samples);

/// Piecewise-linear map between source frame positions and phase (see above).
class TimeWarp {
 public:
  /// `key_frames` strictly increasing, at least two; `key_phases` empty (equally spaced) or
  /// strictly increasing from exactly 0 to exactly 1 with one entry per key frame.
  /// Throws InvalidArgument naming the offending entry.
  explicit TimeWarp(std::vector<double> key_frames, std::vector<double> key_phases = {});

  /// Source frame position of phase mu in [0, 1] (InvalidArgument outside).
  double frame_at(double mu) const;
  /// Phase of a source frame position, clamped to [0, 1] outside [k_0, k_K].
  double phase_at(double frame) const;

  const std::vector<double>& key_frames() const noexcept { return key_frames_; }
  const std::vector<double>& key_phases() const noexcept { return key_phases_; }
  double first_frame() const noexcept { return key_frames_.front(); }
  double last_frame() const noexcept { return key_frames_.back(); }

 private:
  std::vector<double> key_frames_;
  std::vector<double> key_phases_;
};

/// DOF vector of `motion` at the fractional frame position `frame` in [0, num_frames - 1]
/// (InvalidArgument outside), interpolated as described above.
Eigen::VectorXd interpolate_frame(const Motion& motion, double frame);
/// As interpolate_frame; `max_residual` receives the largest rotation angle (radians) that a
/// two-channel joint could not represent after slerp (0 for 1- and 3-channel joints).
Eigen::VectorXd interpolate_frame_residual(const Motion& motion, double frame, double* max_residual);

struct ResampledMotion {
  /// M frames; skeleton and source copied; frame_time = source duration between the first and
  /// last key frame / (M - 1) (nominal: warped samples are not equally spaced in source time).
  Motion motion;
  std::vector<double> phase;         ///< mu_n of each output frame (eq. 4.3)
  std::vector<double> source_frame;  ///< source frame position each output frame came from
  double max_fit_residual = 0;       ///< worst interpolate_frame_residual over the samples (radians)
};

/// Resamples the motion to `num_samples` (M >= 2) samples at mu_n = n / (M - 1) through `warp`.
/// The warp's key frames must lie in [0, num_frames - 1].
ResampledMotion resample(const Motion& motion, const TimeWarp& warp, int num_samples);
/// One segment (e.g. a gait cycle from one heel strike to the next): key frames {start, end}.
ResampledMotion resample(const Motion& motion, double start_frame, double end_frame, int num_samples);
/// Several key postures mapped to equally spaced phases.
ResampledMotion resample(const Motion& motion, const std::vector<double>& key_frames, int num_samples);

}  // namespace priortrack
