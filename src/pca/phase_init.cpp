#include "priortrack/pca/phase_init.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "priortrack/body/joint_sets.h"
#include "priortrack/core/error.h"

namespace priortrack::pca {

namespace {

double frames_per_cycle_of(const MotionPca& model, const ObservationSequence& obs, const PhaseInitOptions& o) {
  if (o.frames_per_cycle > 0) return o.frames_per_cycle;
  return model.mean_duration_s() * obs.fps;
}

int column_of(const ObservationSequence& obs, Keypoint k) {
  const auto keys = obs.keypoints();
  for (size_t i = 0; i < keys.size(); ++i)
    if (keys[i] && *keys[i] == k) return static_cast<int>(i);
  return -1;
}

}  // namespace

bool PhaseInitOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (!(frames_per_cycle >= 0)) return fail("frames_per_cycle must be >= 0 (0 = from the model)");
  if (start_candidates < 1) return fail("start_candidates must be >= 1");
  if (!std::isnan(end_phase) && std::isnan(start_phase)) return fail("end_phase needs start_phase");
  if (!std::isnan(start_phase) && !std::isfinite(start_phase)) return fail("start_phase must be finite");
  return true;
}

std::vector<double> linear_phases(int frames, double start, double step) {
  std::vector<double> mu(static_cast<size_t>(std::max(frames, 0)));
  for (int t = 0; t < frames; ++t) mu[static_cast<size_t>(t)] = start + t * step;
  return mu;
}

std::vector<double> spline_phases(const std::vector<double>& kf, const std::vector<double>& kp, int frames) {
  const int n = static_cast<int>(kf.size());
  if (n < 2 || kp.size() != kf.size())
    throw InvalidArgument("phase spline: expected >= 2 key frames with one phase each, found " + std::to_string(n) +
                          " frames and " + std::to_string(kp.size()) + " phases");
  for (int i = 1; i < n; ++i)
    if (!(kf[static_cast<size_t>(i)] > kf[static_cast<size_t>(i - 1)]))
      throw InvalidArgument("phase spline: key frames must increase strictly, found " + std::to_string(kf[static_cast<size_t>(i - 1)]) +
                            " then " + std::to_string(kf[static_cast<size_t>(i)]));
  // Natural cubic spline on a non-uniform grid: second derivatives from the tridiagonal system.
  Eigen::VectorXd s = Eigen::VectorXd::Zero(n);
  if (n > 2) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n - 2, n - 2);
    Eigen::VectorXd r(n - 2);
    for (int i = 1; i < n - 1; ++i) {
      const double h0 = kf[static_cast<size_t>(i)] - kf[static_cast<size_t>(i - 1)];
      const double h1 = kf[static_cast<size_t>(i + 1)] - kf[static_cast<size_t>(i)];
      a(i - 1, i - 1) = (h0 + h1) / 3.0;
      if (i > 1) a(i - 1, i - 2) = h0 / 6.0;
      if (i < n - 2) a(i - 1, i) = h1 / 6.0;
      r[i - 1] = (kp[static_cast<size_t>(i + 1)] - kp[static_cast<size_t>(i)]) / h1 -
                 (kp[static_cast<size_t>(i)] - kp[static_cast<size_t>(i - 1)]) / h0;
    }
    s.segment(1, n - 2) = a.partialPivLu().solve(r);
  }
  auto slope = [&](int i, bool at_end) {  // derivative at the start (or end) of interval i
    const double h = kf[static_cast<size_t>(i + 1)] - kf[static_cast<size_t>(i)];
    const double lin = (kp[static_cast<size_t>(i + 1)] - kp[static_cast<size_t>(i)]) / h;
    return at_end ? lin + h * (s[i] + 2 * s[i + 1]) / 6.0 : lin - h * (2 * s[i] + s[i + 1]) / 6.0;
  };
  std::vector<double> mu(static_cast<size_t>(frames));
  for (int t = 0; t < frames; ++t) {
    const double f = t;
    if (f <= kf.front()) {
      mu[static_cast<size_t>(t)] = kp.front() + (f - kf.front()) * slope(0, false);
      continue;
    }
    if (f >= kf.back()) {
      mu[static_cast<size_t>(t)] = kp.back() + (f - kf.back()) * slope(n - 2, true);
      continue;
    }
    int i = static_cast<int>(std::upper_bound(kf.begin(), kf.end(), f) - kf.begin()) - 1;
    i = std::clamp(i, 0, n - 2);
    const double h = kf[static_cast<size_t>(i + 1)] - kf[static_cast<size_t>(i)];
    const double b = (f - kf[static_cast<size_t>(i)]) / h, a = 1 - b;
    mu[static_cast<size_t>(t)] = a * kp[static_cast<size_t>(i)] + b * kp[static_cast<size_t>(i + 1)] +
                                 ((a * a * a - a) * s[i] + (b * b * b - b) * s[i + 1]) * h * h / 6.0;
  }
  return mu;
}

std::vector<double> legs_together_frames(const ObservationSequence& obs, double frames_per_cycle) {
  const int la = column_of(obs, Keypoint::LeftAnkle), ra = column_of(obs, Keypoint::RightAnkle);
  const int n = obs.num_frames();
  if (la < 0 || ra < 0) return {};
  // Ankle distance per frame (NaN where either ankle is missing).
  std::vector<double> spread(static_cast<size_t>(n), std::numeric_limits<double>::quiet_NaN());
  for (int t = 0; t < n; ++t)
    if (obs.observed(t, la) && obs.observed(t, ra))
      spread[static_cast<size_t>(t)] = std::hypot(obs.u(t, la) - obs.u(t, ra), obs.v(t, la) - obs.v(t, ra));
  return legs_together_frames(spread, frames_per_cycle);
}

std::vector<double> legs_together_frames(const std::vector<double>& spread, double frames_per_cycle) {
  const int n = static_cast<int>(spread.size());
  if (n < 5 || !(frames_per_cycle > 4)) return {};
  // Missing frames filled linearly from their known neighbours.
  std::vector<std::optional<double>> raw(static_cast<size_t>(n));
  for (int t = 0; t < n; ++t)
    if (std::isfinite(spread[static_cast<size_t>(t)])) raw[static_cast<size_t>(t)] = spread[static_cast<size_t>(t)];
  Eigen::VectorXd s(n);
  int last = -1;
  for (int t = 0; t < n; ++t) {
    if (!raw[static_cast<size_t>(t)]) continue;
    const double v = *raw[static_cast<size_t>(t)];
    if (last < 0)
      for (int k = 0; k < t; ++k) s[k] = v;
    else
      for (int k = last + 1; k < t; ++k) s[k] = *raw[static_cast<size_t>(last)] + (v - *raw[static_cast<size_t>(last)]) * (k - last) / double(t - last);
    s[t] = v;
    last = t;
  }
  if (last < 0) return {};
  for (int k = last + 1; k < n; ++k) s[k] = s[last];
  // Gaussian smoothing over ~1/20 cycle.
  const double sigma = std::max(1.0, frames_per_cycle / 20.0);
  const int half = static_cast<int>(std::ceil(3 * sigma));
  Eigen::VectorXd g(n);
  for (int t = 0; t < n; ++t) {
    double acc = 0, wsum = 0;
    for (int k = std::max(0, t - half); k <= std::min(n - 1, t + half); ++k) {
      const double w = std::exp(-0.5 * (k - t) * (k - t) / (sigma * sigma));
      acc += w * s[k];
      wsum += w;
    }
    g[t] = acc / wsum;
  }
  const double range = g.maxCoeff() - g.minCoeff();
  if (!(range > 1e-9)) return {};
  const int spacing = std::max(2, static_cast<int>(0.3 * frames_per_cycle));
  std::vector<double> out;
  for (int t = 1; t + 1 < n; ++t) {
    if (!(g[t] <= g[t - 1] && g[t] < g[t + 1])) continue;
    // Smallest within +-spacing, and clearly below the maxima on both sides within a half cycle.
    bool smallest = true;
    for (int k = std::max(0, t - spacing); k <= std::min(n - 1, t + spacing); ++k) smallest = smallest && g[k] >= g[t];
    if (!smallest) continue;
    const int reach = static_cast<int>(0.5 * frames_per_cycle);
    double left = g[t], right = g[t];
    for (int k = std::max(0, t - reach); k < t; ++k) left = std::max(left, g[k]);
    for (int k = t + 1; k <= std::min(n - 1, t + reach); ++k) right = std::max(right, g[k]);
    const bool left_open = t - reach < 0, right_open = t + reach > n - 1;
    const double need = 0.25 * range;
    if ((left - g[t] < need && !left_open) || (right - g[t] < need && !right_open)) continue;
    if (left - g[t] < need && right - g[t] < need) continue;
    const double denom = g[t - 1] - 2 * g[t] + g[t + 1];
    const double offset = denom > 1e-12 ? std::clamp(0.5 * (g[t - 1] - g[t + 1]) / denom, -0.5, 0.5) : 0.0;
    out.push_back(t + offset);
  }
  return out;
}

std::vector<std::vector<double>> phase_candidates(const MotionPca& model, const ObservationSequence& obs,
                                                  const PhaseInitOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw InvalidArgument("phase initialisation: " + why);
  const int n = obs.num_frames();
  const double period = frames_per_cycle_of(model, obs, o);
  if (!(period > 0)) throw InvalidArgument("phase initialisation: frames per cycle must be > 0");
  const bool cyclic = model.kind() == MotionKind::Cyclic;
  std::vector<std::vector<double>> out;
  if (o.method == PhaseInitMethod::KeyPostures && cyclic) {
    if (!o.leg_spread.empty() && static_cast<int>(o.leg_spread.size()) != n)
      throw InvalidArgument("phase initialisation: leg_spread has " + std::to_string(o.leg_spread.size()) +
                            " values, the observations '" + obs.source + "' " + std::to_string(n) + " frames");
    const std::vector<double> keys =
        o.leg_spread.empty() ? legs_together_frames(obs, period) : legs_together_frames(o.leg_spread, period);
    if (keys.size() >= 2) {
      std::vector<double> together = model.legs_together_phases();
      if (together.size() != 2) together = {0.25, 0.75};
      for (int first = 0; first < 2; ++first) {
        std::vector<double> phases;
        double base = together[static_cast<size_t>(first)];
        int which = first;
        for (size_t i = 0; i < keys.size(); ++i) {
          phases.push_back(base);
          const int next = 1 - which;
          double nb = together[static_cast<size_t>(next)];
          while (nb <= base) nb += 1.0;
          base = nb;
          which = next;
        }
        out.push_back(spline_phases(keys, phases, n));
      }
      return out;
    }
  }
  const double step = cyclic ? 1.0 / period : 1.0 / std::max(1, n - 1);
  if (!std::isnan(o.start_phase)) {
    if (!std::isnan(o.end_phase)) {
      out.push_back(linear_phases(n, o.start_phase, n > 1 ? (o.end_phase - o.start_phase) / (n - 1) : 0.0));
    } else {
      out.push_back(linear_phases(n, o.start_phase, step));
    }
    return out;
  }
  if (!cyclic) {
    out.push_back(linear_phases(n, 0.0, step));  // an acyclic segment starts at its beginning
    return out;
  }
  for (int k = 0; k < o.start_candidates; ++k)
    out.push_back(linear_phases(n, static_cast<double>(k) / o.start_candidates, step));
  return out;
}

}  // namespace priortrack::pca
