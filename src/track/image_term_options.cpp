#include "priortrack/track/image_term_options.h"

#include <cmath>

#include "image_terms.h"

namespace priortrack {

bool ImageTermOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (!(silhouette_weight >= 0) || !std::isfinite(silhouette_weight)) return fail("silhouette_weight must be >= 0");
  if (!(silhouette_sigma_mm >= 0) || !std::isfinite(silhouette_sigma_mm))
    return fail("silhouette_sigma_mm must be positive (mm), or 0 for automatic");
  if (!(silhouette_sigma_first_mm > 0) || !std::isfinite(silhouette_sigma_first_mm))
    return fail("silhouette_sigma_first_mm must be positive");
  if (!(silhouette_sigma_min_mm > 0) || !(silhouette_sigma_max_mm >= silhouette_sigma_min_mm) ||
      !std::isfinite(silhouette_sigma_max_mm))
    return fail("silhouette_sigma_min_mm and silhouette_sigma_max_mm must satisfy 0 < min <= max");
  if (silhouette_samples < 0 || silhouette_background_samples < 0) return fail("silhouette sample counts must be >= 0");
  if (!(stereo_weight >= 0) || !std::isfinite(stereo_weight)) return fail("stereo_weight must be >= 0");
  if (!(stereo_sigma > 0) || !std::isfinite(stereo_sigma)) return fail("stereo_sigma must be positive");
  if (stereo_points < 0) return fail("stereo_points must be >= 0");
  if (!(stereo_gate_mm > 0)) return fail("stereo_gate_mm must be positive");
  if (!(stereo_sharpness >= 0) || !std::isfinite(stereo_sharpness)) return fail("stereo_sharpness must be >= 0 (0: the volume's)");
  if (!(flow_weight >= 0) || !std::isfinite(flow_weight)) return fail("flow_weight must be >= 0");
  if (!(flow_sigma_px > 0) || !std::isfinite(flow_sigma_px)) return fail("flow_sigma_px must be positive");
  if (flow_points < 0) return fail("flow_points must be >= 0");
  if (flow_window_px != 0 && (flow_window_px < 3 || flow_window_px % 2 == 0))
    return fail("flow_window_px must be odd and >= 3, or 0 for automatic");
  if (flow_levels < 1 || flow_levels > 8) return fail("flow_levels must be 1..8");
  if (!(flow_max_forward_backward_px > 0)) return fail("flow_max_forward_backward_px must be positive");
  return true;
}

namespace detail {

costs::SilhouetteCostOptions silhouette_cost_options(const ImageTermOptions& o) {
  costs::SilhouetteCostOptions so;
  so.weight = o.silhouette_weight;
  so.sigma_mm = o.silhouette_sigma_of_pass();
  return so;
}

costs::StereoCostOptions stereo_cost_options(const ImageTermOptions& o) {
  costs::StereoCostOptions so;
  so.weight = o.stereo_weight;
  so.sigma = o.stereo_sigma;
  return so;
}

costs::FlowCostOptions flow_cost_options(const ImageTermOptions& o) {
  costs::FlowCostOptions fo;
  fo.weight = o.flow_weight;
  fo.sigma_px = o.flow_sigma_px;
  return fo;
}

FlowMatchOptions flow_match_options(const ImageTermOptions& o) {
  FlowMatchOptions mo;
  mo.max_points = o.flow_points;
  mo.lk_window_px = o.flow_window_px;
  mo.lk_levels = o.flow_levels;
  mo.max_forward_backward_px = o.flow_max_forward_backward_px;
  return mo;
}

SilhouetteSamples silhouette_samples_of(const SilhouetteMask& mask, const ImageTermOptions& o, int frame, int view) {
  const unsigned seed = o.silhouette_seed * 7919u + static_cast<unsigned>(frame) * 31u + static_cast<unsigned>(view);
  return sample_silhouette(mask, o.silhouette_samples, o.silhouette_background_samples, seed, o.silhouette_sampling);
}

bool silhouette_term_runs(std::span<const SilhouetteSequence> silhouettes, const ImageTermOptions& o) {
  if (!(o.silhouette_weight > 0)) return false;
  for (const SilhouetteSequence& s : silhouettes)
    if (s.num_frames() > 0) return true;
  return false;
}

bool flow_term_runs(std::span<const GreyFrames> frames, const ImageTermOptions& o) {
  if (!(o.flow_weight > 0) || o.flow_points <= 0) return false;
  for (const GreyFrames& g : frames)
    if (g.num_frames() > 0) return true;
  return false;
}

void write_silhouette_sigma(nlohmann::json* j, double sigma_mm, double first_pass_mm, bool automatic, double rms_mm) {
  if (!(sigma_mm > 0)) return;
  (*j)["silhouette_sigma_mm"] = sigma_mm;
  (*j)["silhouette_sigma_first_pass_mm"] = first_pass_mm;
  (*j)["silhouette_sigma_automatic"] = automatic;
  (*j)["silhouette_rms_mm"] = rms_mm;
}

}  // namespace detail
}  // namespace priortrack
