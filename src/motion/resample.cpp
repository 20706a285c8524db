#include "priortrack/motion/resample.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <span>
#include <string>

#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "motion/motion_messages.h"

namespace priortrack {

Motion subsample_motion(const Motion& motion, int k) {
  if (k < 1) throw InvalidArgument("subsample factor must be >= 1, found " + std::to_string(k));
  if (k == 1) return motion;
  Motion out = motion;
  const int n = (motion.num_frames() + k - 1) / k;
  out.frames.resize(n, motion.frames.cols());
  for (int i = 0; i < n; ++i) out.frames.row(i) = motion.frames.row(i * k);
  out.frame_time = motion.frame_time * k;
  return out;
}

namespace {

// Interpolates one joint's channels between frames a and b (t in (0, 1)) into `out`.
void interpolate_joint(const Joint& joint, const double* qa, const double* qb, double t, double* out,
                       double* residual) {
  const int n = joint.num_dofs();
  for (int c = 0; c < n; ++c)
    if (!is_rotation(joint.channels[static_cast<size_t>(c)])) out[c] = (1 - t) * qa[c] + t * qb[c];

  const size_t nrot = joint.composition.size();
  if (nrot == 0) return;
  if (nrot == 1) {
    // Rotation about one fixed axis: slerp is the angle moving along the shorter arc. Written
    // from the nearer frame so the output stays continuous with it across the +-pi wrap.
    const int c = joint.composition[0];
    const double d = wrap_angle(qb[c] - qa[c]);
    out[c] = t < 0.5 ? qa[c] + t * d : qb[c] - (1 - t) * d;
    return;
  }
  const Eigen::Quaterniond ra(joint_dof_rotation(joint, qa));
  const Eigen::Quaterniond rb(joint_dof_rotation(joint, qb));
  const Eigen::Matrix3d r = ra.slerp(t, rb).toRotationMatrix();
  std::array<int, 3> axes{};
  std::array<double, 3> reference{}, angles{};
  const double* near = t < 0.5 ? qa : qb;
  for (size_t i = 0; i < nrot; ++i) {
    const int c = joint.composition[i];
    axes[i] = channel_axis(joint.channels[static_cast<size_t>(c)]);
    reference[i] = near[c];
  }
  double res = 0;
  fit_axis_angles(r, std::span<const int>(axes.data(), nrot), std::span<double>(angles.data(), nrot),
                  std::span<const double>(reference.data(), nrot), nrot == 2 ? &res : nullptr);
  for (size_t i = 0; i < nrot; ++i) out[joint.composition[i]] = angles[i];
  if (residual) *residual = std::max(*residual, res);
}

}  // namespace

std::vector<double> sample_phases(int num_samples) {
  if (num_samples < 2) throw InvalidArgument("sample_phases: expected at least 2 samples, found " + std::to_string(num_samples));
  std::vector<double> mu(static_cast<size_t>(num_samples));
  for (int n = 0; n < num_samples; ++n) mu[static_cast<size_t>(n)] = static_cast<double>(n) / (num_samples - 1);
  mu.back() = 1.0;
  return mu;
}

TimeWarp::TimeWarp(std::vector<double> key_frames, std::vector<double> key_phases)
    : key_frames_(std::move(key_frames)), key_phases_(std::move(key_phases)) {
  const size_t k = key_frames_.size();
  if (k < 2) throw InvalidArgument("time warp: expected at least 2 key frames, found " + std::to_string(k));
  for (size_t i = 0; i < k; ++i) {
    if (!std::isfinite(key_frames_[i])) throw InvalidArgument("time warp: key frame " + std::to_string(i) + " is not finite");
    if (i > 0 && !(key_frames_[i] > key_frames_[i - 1])) {
      throw InvalidArgument("time warp: expected strictly increasing key frames, found key " + std::to_string(i) + " = " +
                            number_text(key_frames_[i]) + " after " + number_text(key_frames_[i - 1]));
    }
  }
  if (key_phases_.empty()) {
    key_phases_.resize(k);
    for (size_t i = 0; i < k; ++i) key_phases_[i] = static_cast<double>(i) / static_cast<double>(k - 1);
    key_phases_.back() = 1.0;
    return;
  }
  if (key_phases_.size() != k) {
    throw InvalidArgument("time warp: expected " + std::to_string(k) + " key phases (one per key frame), found " +
                          std::to_string(key_phases_.size()));
  }
  if (key_phases_.front() != 0.0 || key_phases_.back() != 1.0) {
    throw InvalidArgument("time warp: expected key phases from 0 to 1, found " + number_text(key_phases_.front()) + " .. " +
                          number_text(key_phases_.back()));
  }
  for (size_t i = 1; i < k; ++i) {
    if (!(key_phases_[i] > key_phases_[i - 1])) {
      throw InvalidArgument("time warp: expected strictly increasing key phases, found phase " + std::to_string(i) + " = " +
                            number_text(key_phases_[i]) + " after " + number_text(key_phases_[i - 1]));
    }
  }
}

double TimeWarp::frame_at(double mu) const {
  if (!(mu >= 0.0 && mu <= 1.0)) throw InvalidArgument("time warp: expected a phase in [0, 1], found " + number_text(mu));
  size_t i = 0;
  while (i + 2 < key_phases_.size() && mu > key_phases_[i + 1]) ++i;
  const double s = (mu - key_phases_[i]) / (key_phases_[i + 1] - key_phases_[i]);
  if (s >= 1.0) return key_frames_[i + 1];  // exact at the key, no rounding drift
  return key_frames_[i] + s * (key_frames_[i + 1] - key_frames_[i]);
}

double TimeWarp::phase_at(double frame) const {
  if (frame <= key_frames_.front()) return 0.0;
  if (frame >= key_frames_.back()) return 1.0;
  size_t i = 0;
  while (i + 2 < key_frames_.size() && frame > key_frames_[i + 1]) ++i;
  const double s = (frame - key_frames_[i]) / (key_frames_[i + 1] - key_frames_[i]);
  return key_phases_[i] + s * (key_phases_[i + 1] - key_phases_[i]);
}

Eigen::VectorXd interpolate_frame_residual(const Motion& motion, double frame, double* max_residual) {
  const int n = motion.num_frames();
  if (motion.frames.cols() != motion.skeleton.num_dofs()) {
    throw InvalidArgument(detail::motion_name(motion) + ": frames have " + std::to_string(motion.frames.cols()) + " values, expected " +
                          std::to_string(motion.skeleton.num_dofs()));
  }
  if (!(frame >= 0.0 && frame <= n - 1)) {
    throw InvalidArgument(detail::motion_name(motion) + ": expected a frame position in [0, " + std::to_string(n - 1) + "], found " + number_text(frame));
  }
  if (max_residual) *max_residual = 0;
  // Positions within 1e-9 frames of a frame are that frame, so that warps whose phases are
  // not exactly representable still reproduce the source frames bit for bit.
  const double nearest = std::round(frame);
  if (std::abs(frame - nearest) < 1e-9) return motion.frame(static_cast<int>(nearest));
  const int a = static_cast<int>(std::floor(frame));
  const double t = frame - a;
  const Eigen::VectorXd qa = motion.frame(a), qb = motion.frame(a + 1);
  Eigen::VectorXd out(qa.size());
  for (const Joint& joint : motion.skeleton.joints()) {
    if (joint.num_dofs() == 0) continue;
    interpolate_joint(joint, qa.data() + joint.first_dof, qb.data() + joint.first_dof, t, out.data() + joint.first_dof,
                      max_residual);
  }
  return out;
}

Eigen::VectorXd interpolate_frame(const Motion& motion, double frame) {
  return interpolate_frame_residual(motion, frame, nullptr);
}

ResampledMotion resample(const Motion& motion, const TimeWarp& warp, int num_samples) {
  const int n = motion.num_frames();
  if (!(warp.first_frame() >= 0.0 && warp.last_frame() <= n - 1)) {
    throw InvalidArgument(detail::motion_name(motion) + ": expected key frames within [0, " + std::to_string(n - 1) + "], found [" +
                          number_text(warp.first_frame()) + ", " + number_text(warp.last_frame()) + "]");
  }
  ResampledMotion out;
  out.phase = sample_phases(num_samples);
  out.source_frame.resize(out.phase.size());
  out.motion.skeleton = motion.skeleton;
  out.motion.source = motion.source;
  out.motion.frame_time = (warp.last_frame() - warp.first_frame()) * motion.frame_time / (num_samples - 1);
  out.motion.frames.resize(num_samples, motion.skeleton.num_dofs());
  for (int s = 0; s < num_samples; ++s) {
    const double f = warp.frame_at(out.phase[static_cast<size_t>(s)]);
    out.source_frame[static_cast<size_t>(s)] = f;
    double residual = 0;
    out.motion.frames.row(s) = interpolate_frame_residual(motion, f, &residual).transpose();
    out.max_fit_residual = std::max(out.max_fit_residual, residual);
  }
  return out;
}

ResampledMotion resample(const Motion& motion, double start_frame, double end_frame, int num_samples) {
  return resample(motion, TimeWarp({start_frame, end_frame}), num_samples);
}

ResampledMotion resample(const Motion& motion, const std::vector<double>& key_frames, int num_samples) {
  return resample(motion, TimeWarp(key_frames), num_samples);
}

}  // namespace priortrack
