#include "priortrack/track/noise_estimate.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "priortrack/core/error.h"
#include "priortrack/core/statistics.h"
#include "priortrack/track/triangulation.h"

namespace priortrack {

double track_noise_px(const ObservationSequence& obs) {
  std::vector<double> samples;
  const int F = obs.num_frames(), J = obs.num_joints();
  for (int j = 0; j < J; ++j)
    for (int f = 1; f + 2 < F; ++f) {
      if (!obs.observed(f - 1, j) || !obs.observed(f, j) || !obs.observed(f + 1, j) || !obs.observed(f + 2, j)) continue;
      const double c = std::min({obs.confidence(f - 1, j), obs.confidence(f, j), obs.confidence(f + 1, j),
                                 obs.confidence(f + 2, j)});
      const double du = obs.u(f + 2, j) - 3 * obs.u(f + 1, j) + 3 * obs.u(f, j) - obs.u(f - 1, j);
      const double dv = obs.v(f + 2, j) - 3 * obs.v(f + 1, j) + 3 * obs.v(f, j) - obs.v(f - 1, j);
      const double w = std::sqrt(c);
      samples.push_back(std::abs(du) * w);
      samples.push_back(std::abs(dv) * w);
    }
  if (samples.size() < 16) return 0.0;
  return percentile(samples, 0.5) / 0.6745 / std::sqrt(20.0);
}

double residual_noise_px(std::vector<double> distances) {
  if (distances.empty()) return 0.0;
  return percentile(distances, 0.5) / std::sqrt(2.0 * std::log(2.0));
}

std::vector<double> triangulation_noise_px(std::span<const ObservationSequence> views) {
  std::vector<double> out(views.size(), 0.0);
  if (views.size() < 2) return out;
  Triangulation t;
  try {
    t = triangulate(views);
  } catch (const InvalidArgument&) {
    return out;  // no keypoint in two views: nothing to compare
  }
  std::map<Keypoint, int> point_of;
  for (size_t i = 0; i < t.keypoints.size(); ++i) point_of[t.keypoints[i]] = static_cast<int>(i);
  std::vector<std::vector<std::optional<Keypoint>>> keys;
  for (const ObservationSequence& o : views) keys.push_back(o.keypoints());
  std::vector<std::vector<double>> samples(views.size());
  for (int f = 0; f < t.num_frames(); ++f)
    for (const auto& [keypoint, i] : point_of) {
      const Eigen::Vector3d X = t.points[static_cast<size_t>(f)].col(i);
      if (!X.allFinite()) continue;
      // The views that observe the keypoint in this frame, with their column.
      std::vector<std::pair<size_t, int>> seen;
      for (size_t v = 0; v < views.size(); ++v)
        for (size_t c = 0; c < keys[v].size(); ++c)
          if (keys[v][c] == keypoint && views[v].observed(f, static_cast<int>(c))) seen.emplace_back(v, static_cast<int>(c));
      const double n = static_cast<double>(seen.size());
      if (n < 2) continue;
      const double unshrink = std::sqrt(2 * n / (2 * n - 3));  // 2n measurements, 3 fitted
      for (const auto& [v, c] : seen) {
        const ObservationSequence& o = views[v];
        const double r = (o.camera.project(X) - Eigen::Vector2d(o.u(f, c), o.v(f, c))).norm();
        if (std::isfinite(r)) samples[v].push_back(r * std::sqrt(o.confidence(f, c)) * unshrink);
      }
    }
  constexpr size_t kMinSamples = 20;  // as the tracker's per-view residual estimate
  for (size_t v = 0; v < views.size(); ++v)
    if (samples[v].size() >= kMinSamples) out[v] = residual_noise_px(std::move(samples[v]));
  return out;
}

double silhouette_noise_mm(std::span<const double> gaps) {
  double sum = 0;
  size_t n = 0;
  for (double e : gaps)
    if (std::isfinite(e)) sum += e * e, ++n;
  return n ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

}  // namespace priortrack
