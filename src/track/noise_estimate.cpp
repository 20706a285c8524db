#include "priortrack/track/noise_estimate.h"

#include <algorithm>
#include <cmath>

#include "priortrack/core/statistics.h"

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

}  // namespace priortrack
