// priortrack/core/statistics.h — order statistics of samples (medians, percentiles of errors,
// of step lengths, of signal amplitudes).
#pragma once

#include <vector>

namespace priortrack {

/// The q-quantile (q in [0, 1]) of `values` with linear interpolation between order statistics
/// (q = 0.5: the median, the mean of the two middle values for an even count); 0 when empty.
double percentile(std::vector<double> values, double q);

}  // namespace priortrack
