#include "priortrack/motion/cycles.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "priortrack/body/kinematics.h"
#include "priortrack/core/error.h"
#include "priortrack/core/statistics.h"
#include "priortrack/motion/normalize.h"
#include "motion/motion_messages.h"

namespace priortrack {

namespace {

Eigen::Vector3d horizontal(const Eigen::Vector3d& v, const Eigen::Vector3d& up) { return v - up * up.dot(v); }

// Gaussian smoothing with weights renormalised at the ends (no padding artefacts).
Eigen::VectorXd gaussian_smooth(const Eigen::VectorXd& x, double sigma) {
  const Eigen::Index n = x.size();
  if (sigma < 0.5 || n < 3) return x;
  const int half = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<double> w(static_cast<size_t>(2 * half + 1));
  for (int k = -half; k <= half; ++k) w[static_cast<size_t>(k + half)] = std::exp(-0.5 * k * k / (sigma * sigma));
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    double sum = 0, wsum = 0;
    for (int k = -half; k <= half; ++k) {
      const Eigen::Index j = i + k;
      if (j < 0 || j >= n) continue;
      sum += w[static_cast<size_t>(k + half)] * x[j];
      wsum += w[static_cast<size_t>(k + half)];
    }
    y[i] = sum / wsum;
  }
  return y;
}

// Moving average of unit vectors over +-half frames, renormalised; falls back to the raw
// vector where the average vanishes.
Eigen::Matrix3Xd smooth_directions(const Eigen::Matrix3Xd& d, int half) {
  const Eigen::Index n = d.cols();
  Eigen::Matrix3Xd out(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (Eigen::Index j = std::max<Eigen::Index>(0, i - half); j <= std::min<Eigen::Index>(n - 1, i + half); ++j) sum += d.col(j);
    out.col(i) = sum.norm() > 1e-9 ? Eigen::Vector3d(sum.normalized()) : Eigen::Vector3d(d.col(i));
  }
  return out;
}

// Normalised autocorrelation over the overlap of x with itself shifted by `lag`.
double autocorrelation(const Eigen::VectorXd& x, int lag) {
  const Eigen::Index n = x.size() - lag;
  if (n < 2) return 0;
  const auto a = x.head(n), b = x.segment(lag, n);
  const double den = std::sqrt(a.squaredNorm() * b.squaredNorm());
  return den > 0 ? a.dot(b) / den : 0.0;
}

// Offset in [-0.5, 0.5] of the vertex of the parabola through (-1, ym), (0, y0), (1, yp).
double parabola_vertex(double ym, double y0, double yp) {
  const double den = ym - 2 * y0 + yp;
  if (!(std::abs(den) > 1e-15)) return 0;
  return std::clamp(0.5 * (ym - yp) / den, -0.5, 0.5);
}

// Prominent local maxima of x (see the header): the largest value within +-window, at least
// `min_height`, with a drop of at least `prominence` within `lookaround` samples on both sides.
// A side cut short by the beginning or end of x only needs to show that x turned (a strict
// drop): the peak is then observed, its surroundings are not.
std::vector<double> prominent_maxima(const Eigen::VectorXd& x, int window, int lookaround, double prominence,
                                     double min_height) {
  std::vector<double> peaks;
  const int n = static_cast<int>(x.size());
  const double turned = 1e-3 * prominence;
  for (int t = 2; t + 2 < n; ++t) {
    if (x[t] < min_height) continue;
    bool is_max = true;
    for (int j = std::max(0, t - window); j <= std::min(n - 1, t + window) && is_max; ++j) {
      if (j < t && x[j] >= x[t]) is_max = false;  // plateaus: keep the first sample
      if (j > t && x[j] > x[t]) is_max = false;
    }
    if (!is_max) continue;
    double left_min = x[t], right_min = x[t];
    for (int j = std::max(0, t - lookaround); j < t; ++j) left_min = std::min(left_min, x[j]);
    for (int j = t + 1; j <= std::min(n - 1, t + lookaround); ++j) right_min = std::min(right_min, x[j]);
    const bool left_cut = t - lookaround < 0, right_cut = t + lookaround > n - 1;
    if (x[t] - left_min < (left_cut ? turned : prominence)) continue;
    if (x[t] - right_min < (right_cut ? turned : prominence)) continue;
    peaks.push_back(t + parabola_vertex(x[t - 1], x[t], x[t + 1]));
  }
  return peaks;
}

// Refined position of the peak of the unsmoothed x near `fallback` (a peak of the smoothed
// signal): the vertex of the least-squares parabola through x over +-fit_half samples around
// `fallback`, fitted once more around that vertex. Smoothing flattens peaks, merges a nearby
// bump into them and shifts them near the ends of a recording; the local fit does not, while
// still averaging out per-frame noise. The previous estimate is kept when a fit is no maximum
// inside its window or moves further than search_half from `fallback`.
double refine_peak(const Eigen::VectorXd& x, double fallback, int search_half, int fit_half) {
  const int n = static_cast<int>(x.size());
  double centre = fallback;
  for (int iteration = 0; iteration < 2; ++iteration) {
    const int t0 = static_cast<int>(std::lround(centre));
    const int lo = std::max(0, t0 - fit_half), hi = std::min(n - 1, t0 + fit_half);
    if (hi - lo < 2) return centre;
    Eigen::MatrixXd a(hi - lo + 1, 3);
    Eigen::VectorXd b(hi - lo + 1);
    for (int j = lo; j <= hi; ++j) {
      const double u = j - t0;
      a.row(j - lo) << 1.0, u, u * u;
      b[j - lo] = x[j];
    }
    const Eigen::Vector3d c = a.colPivHouseholderQr().solve(b);
    if (!(c[2] < 0)) return centre;
    const double vertex = t0 - c[1] / (2 * c[2]);
    if (!(vertex >= lo && vertex <= hi) || std::abs(vertex - fallback) > search_half) return centre;
    centre = vertex;
  }
  return centre;
}

// Frames cut from the beginning and the end because they jump away from their neighbour by far
// more than the motion moves per frame (an added T-pose, a glitch), at most two each side.
std::pair<int, int> discontinuous_ends(const GaitSignals& g) {
  const Eigen::Index n = g.separation_mm.size();
  if (n < 8) return {0, 0};
  std::vector<double> step(static_cast<size_t>(n - 1));
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    step[static_cast<size_t>(i)] = std::abs(g.separation_mm[i + 1] - g.separation_mm[i]) +
                                   std::abs(g.left_ankle_height_mm[i + 1] - g.left_ankle_height_mm[i]) +
                                   std::abs(g.right_ankle_height_mm[i + 1] - g.right_ankle_height_mm[i]);
  }
  const double typical = percentile(step, 0.5);
  auto jump = [&](size_t i) { return step[i] > 8.0 * typical && step[i] > 0.1 * g.leg_length_mm; };
  int head = 0, tail = 0;
  while (head < 2 && jump(static_cast<size_t>(head))) ++head;
  while (tail < 2 && jump(step.size() - 1 - static_cast<size_t>(tail))) ++tail;
  return {head, tail};
}

}  // namespace

std::string_view gait_event_name(GaitEvent event) noexcept {
  switch (event) {
    case GaitEvent::LeftHeelStrike: return "left heel strike";
    case GaitEvent::RightHeelStrike: return "right heel strike";
  }
  return "?";
}

bool CycleOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (first_frame < 0) return fail("first_frame must be >= 0, found " + std::to_string(first_frame));
  if (end_frame >= 0 && end_frame <= first_frame)
    return fail("end_frame must be > first_frame (or < 0 for the end), found " + std::to_string(end_frame));
  if (!(min_period_s > 0) || !(max_period_s > min_period_s))
    return fail("expected 0 < min_period_s < max_period_s, found " + number_text(min_period_s) + ", " + number_text(max_period_s));
  if (!(smoothing_s >= 0) || !std::isfinite(smoothing_s)) return fail("smoothing_s must be >= 0, found " + number_text(smoothing_s));
  if (!(min_cycle_ratio > 0) || !(max_cycle_ratio > min_cycle_ratio))
    return fail("expected 0 < min_cycle_ratio < max_cycle_ratio, found " + number_text(min_cycle_ratio) + ", " + number_text(max_cycle_ratio));
  return true;
}

GaitSignals gait_signals(const Motion& motion, int first_frame, int end_frame) {
  const Skeleton& s = motion.skeleton;
  if (end_frame < 0 || end_frame > motion.num_frames()) end_frame = motion.num_frames();
  first_frame = std::max(first_frame, 0);
  const int n = end_frame - first_frame;
  if (n < 3) {
    throw InvalidArgument(detail::motion_name(motion) + ": expected at least 3 frames to analyse gait, found " + std::to_string(std::max(n, 0)) +
                          " in [" + std::to_string(first_frame) + ", " + std::to_string(end_frame) + ")");
  }
  motion.validate();
  const SkeletonKeypoints k = resolve_keypoints(s);
  const int la = require_keypoint(k, Keypoint::LeftAnkle, s), ra = require_keypoint(k, Keypoint::RightAnkle, s);
  const int lh = require_keypoint(k, Keypoint::LeftHip, s), rh = require_keypoint(k, Keypoint::RightHip, s);
  const int pelvis = k.has(Keypoint::Pelvis) ? k[Keypoint::Pelvis] : 0;
  const int lt = k[Keypoint::LeftToe], rt = k[Keypoint::RightToe];

  GaitSignals out;
  out.naming = k.naming;
  out.leg_length_mm = leg_length(s).mean_mm;
  out.up = detect_up_axis(motion, first_frame, end_frame);
  const Eigen::Vector3d& up = out.up;

  const Kinematics fk(s);
  Eigen::Matrix3Xd left_ankle(3, n), right_ankle(3, n), facing(3, n), pelvis_p(3, n);
  Eigen::VectorXd toe_ahead = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix3Xd p = fk.positions(motion.frame(first_frame + i));
    left_ankle.col(i) = p.col(la);
    right_ankle.col(i) = p.col(ra);
    pelvis_p.col(i) = p.col(pelvis);
    const Eigen::Vector3d f = horizontal((p.col(lh) - p.col(rh)).cross(up), up);
    facing.col(i) = f.norm() > 1e-9 ? Eigen::Vector3d(f.normalized()) : Eigen::Vector3d::Zero();
    if (lt >= 0 && rt >= 0) {
      const Eigen::Vector3d toes = horizontal(p.col(lt) - p.col(la) + p.col(rt) - p.col(ra), up);
      toe_ahead[i] = toes.dot(facing.col(i));
    }
  }
  // About one second of averaging removes the pelvis yaw oscillation of each stride.
  const int half = std::max(1, static_cast<int>(std::lround(0.5 / motion.frame_time)));
  out.forward = smooth_directions(facing, half);
  // The toes point forward whatever the handedness of the file's frame: if they point
  // backwards along d on average, the frame is left-handed (or left and right are swapped).
  if (lt >= 0 && rt >= 0 && toe_ahead.sum() < 0) out.forward = -out.forward;

  out.separation_mm.resize(n);
  out.left_ankle_height_mm.resize(n);
  out.right_ankle_height_mm.resize(n);
  for (int i = 0; i < n; ++i) {
    out.separation_mm[i] = (left_ankle.col(i) - right_ankle.col(i)).dot(out.forward.col(i));
    out.left_ankle_height_mm[i] = up.dot(left_ankle.col(i));
    out.right_ankle_height_mm[i] = up.dot(right_ankle.col(i));
  }
  const double floor = std::min(out.left_ankle_height_mm.minCoeff(), out.right_ankle_height_mm.minCoeff());
  out.left_ankle_height_mm.array() -= floor;
  out.right_ankle_height_mm.array() -= floor;
  out.travel_mm = horizontal(pelvis_p.col(n - 1) - pelvis_p.col(0), up).norm();
  return out;
}

CycleDetection detect_cycles(const Motion& motion, const CycleOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InvalidArgument(detail::motion_name(motion) + ": invalid cycle options: " + why);
  const std::string event(gait_event_name(options.event));
  CycleDetection out;
  out.event_definition = "start = " + event + " (max " + (options.event == GaitEvent::LeftHeelStrike ? "left" : "right") +
                         "-ahead ankle separation); end = next " + event + " (exclusive)";
  out.first_frame = std::max(options.first_frame, 0);
  out.end_frame = options.end_frame < 0 ? motion.num_frames() : std::min(options.end_frame, motion.num_frames());
  out.signals = gait_signals(motion, out.first_frame, out.end_frame);
  if (options.trim_discontinuous_ends) {
    const auto [head, tail] = discontinuous_ends(out.signals);
    if (head > 0 || tail > 0) {
      out.first_frame += head;
      out.end_frame -= tail;
      out.signals = gait_signals(motion, out.first_frame, out.end_frame);
    }
  }
  const double fps = 1.0 / motion.frame_time;
  const double sign = options.event == GaitEvent::LeftHeelStrike ? 1.0 : -1.0;

  Eigen::VectorXd x = gaussian_smooth(sign * out.signals.separation_mm, options.smoothing_s * fps);
  x.array() -= x.mean();
  const int n = static_cast<int>(x.size());
  const std::vector<double> values(x.data(), x.data() + n);
  const double amplitude = 0.5 * (percentile(values, 0.95) - percentile(values, 0.05));
  if (!(amplitude > 1e-6)) return out;

  // Period: first autocorrelation maximum within 85 % of the best one.
  const int min_lag = std::max(2, static_cast<int>(std::ceil(options.min_period_s * fps)));
  const int max_lag = std::min(static_cast<int>(std::floor(options.max_period_s * fps)), (3 * n) / 4);
  double period = 0, r_at_period = 0;
  if (max_lag > min_lag) {
    std::vector<double> r(static_cast<size_t>(max_lag + 2), 0.0);
    for (int lag = min_lag - 1; lag <= max_lag + 1 && lag < n - 1; ++lag) r[static_cast<size_t>(lag)] = autocorrelation(x, lag);
    std::vector<int> maxima;
    double best = -1;
    for (int lag = min_lag; lag <= max_lag; ++lag) {
      const double v = r[static_cast<size_t>(lag)];
      if (v >= r[static_cast<size_t>(lag - 1)] && v > r[static_cast<size_t>(lag + 1)]) {
        maxima.push_back(lag);
        best = std::max(best, v);
      }
    }
    if (best > 0.2) {
      for (int lag : maxima) {
        if (r[static_cast<size_t>(lag)] >= 0.85 * best) {
          const auto l = static_cast<size_t>(lag);
          period = lag + parabola_vertex(r[l - 1], r[l], r[l + 1]);
          r_at_period = r[l];
          break;
        }
      }
    }
  }
  if (period == 0) {
    // Less than about 1.3 cycles: twice the distance between the interior extrema of s.
    Eigen::Index imax = 0, imin = 0;
    x.maxCoeff(&imax);
    x.minCoeff(&imin);
    const double half_period = std::abs(static_cast<double>(imax - imin));
    const bool interior = imax > 1 && imax < n - 2 && imin > 1 && imin < n - 2;
    if (interior && 2 * half_period >= options.min_period_s * fps && 2 * half_period <= options.max_period_s * fps)
      period = 2 * half_period;
  }
  if (period == 0) return out;
  out.period_frames = period;
  out.period_s = period / fps;
  out.autocorrelation = r_at_period;

  const int window = std::max(1, static_cast<int>(std::lround(0.35 * period)));
  const int lookaround = std::max(1, static_cast<int>(std::lround(0.5 * period)));
  const Eigen::VectorXd raw = sign * out.signals.separation_mm;
  const int search_half = std::max(1, static_cast<int>(std::lround(0.1 * period)));
  const int fit_half = std::max(2, static_cast<int>(std::lround(0.08 * period)));
  for (double p : prominent_maxima(x, window, lookaround, 0.4 * amplitude, 0.5 * amplitude))
    out.events.push_back(out.first_frame + refine_peak(raw, p, search_half, fit_half));

  std::vector<double> lengths;
  for (size_t i = 0; i + 1 < out.events.size(); ++i) {
    const double gap = out.events[i + 1] - out.events[i];
    if (gap < options.min_cycle_ratio * period || gap > options.max_cycle_ratio * period) continue;
    GaitCycle c;
    c.start_position = out.events[i];
    c.end_position = out.events[i + 1];
    c.start = static_cast<int>(std::lround(c.start_position));
    c.end = static_cast<int>(std::lround(c.end_position));
    out.cycles.push_back(c);
    lengths.push_back(gap);
  }
  if (out.cycles.empty()) return out;
  double regularity = 1;
  if (lengths.size() >= 2) {
    double mean = 0, var = 0;
    for (double l : lengths) mean += l;
    mean /= static_cast<double>(lengths.size());
    for (double l : lengths) var += (l - mean) * (l - mean);
    const double cv = std::sqrt(var / static_cast<double>(lengths.size())) / mean;
    regularity = std::exp(-(cv / 0.15) * (cv / 0.15));
  }
  const double stride = std::min(1.0, amplitude / (0.15 * out.signals.leg_length_mm));
  // A period read from a single stride (no autocorrelation maximum) is worth half.
  const double periodicity = r_at_period > 0 ? std::clamp(r_at_period, 0.0, 1.0) : 0.5;
  out.confidence = periodicity * regularity * stride;
  return out;
}

std::vector<GaitCycle> cycles_from_key_frames(const std::vector<double>& key_frames, int num_frames) {
  if (key_frames.size() < 2)
    throw InvalidArgument("cycles from key frames: expected at least 2 key frames, found " + std::to_string(key_frames.size()));
  std::vector<GaitCycle> out;
  for (size_t i = 0; i < key_frames.size(); ++i) {
    const double k = key_frames[i];
    if (!(k >= 0 && k <= num_frames - 1)) {
      throw InvalidArgument("cycles from key frames: expected key frame " + std::to_string(i) + " in [0, " +
                            std::to_string(num_frames - 1) + "], found " + number_text(k));
    }
    if (i > 0 && !(k > key_frames[i - 1])) {
      throw InvalidArgument("cycles from key frames: expected strictly increasing key frames, found " + number_text(k) + " after " +
                            number_text(key_frames[i - 1]));
    }
    if (i == 0) continue;
    GaitCycle c;
    c.start_position = key_frames[i - 1];
    c.end_position = k;
    c.start = static_cast<int>(std::lround(c.start_position));
    c.end = static_cast<int>(std::lround(c.end_position));
    out.push_back(c);
  }
  return out;
}

}  // namespace priortrack
