// src/track/image_terms.h — the image terms' settings (track/image_term_options.h) as the costs'
// and the matcher's own option structs, and each mask's pixel samples with its fixed seed; shared
// by the GP tracker (tracker.cpp) and the PCA motion tracker (src/pca/pca_tracker.cpp).
#pragma once

#include <nlohmann/json.hpp>
#include <span>

#include "priortrack/track/flow_cost.h"
#include "priortrack/track/flow_matching.h"
#include "priortrack/track/frames.h"
#include "priortrack/track/image_term_options.h"
#include "priortrack/track/silhouette_cost.h"
#include "priortrack/track/silhouettes.h"
#include "priortrack/track/stereo_cost.h"

namespace priortrack::detail {

costs::SilhouetteCostOptions silhouette_cost_options(const ImageTermOptions& options);
costs::StereoCostOptions stereo_cost_options(const ImageTermOptions& options);
costs::FlowCostOptions flow_cost_options(const ImageTermOptions& options);
FlowMatchOptions flow_match_options(const ImageTermOptions& options);
/// The pixel samples of `mask`, observation frame `frame` of view `view`: sample_silhouette with
/// the options' counts and sampling and a seed fixed by (silhouette_seed, frame, view).
SilhouetteSamples silhouette_samples_of(const SilhouetteMask& mask, const ImageTermOptions& options, int frame, int view);
/// Whether the foreground/background term runs: some view has masks and the weight is positive.
bool silhouette_term_runs(std::span<const SilhouetteSequence> silhouettes, const ImageTermOptions& options);
/// Whether the correspondence term runs: some view has frames, the weight is positive and
/// points are followed.
bool flow_term_runs(std::span<const GreyFrames> frames, const ImageTermOptions& options);
/// REPORT.json's sigma_s keys (both trackers): the final and first passes' sigma_s, whether it
/// was estimated, and the final pass's RMS residual; nothing when no silhouette term ran (sigma 0).
void write_silhouette_sigma(nlohmann::json* report, double sigma_mm, double first_pass_mm, bool automatic, double rms_mm);

}  // namespace priortrack::detail
