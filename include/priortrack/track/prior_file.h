// priortrack/track/prior_file.h — tracking priors from learned model files.
//
// A model file (gp/model_file.h) of type sgplvm, gpdm or bgpdm whose metadata hold a model
// context (io/model_context.h: skeleton, pose layout, template, rate) becomes a TrackingPrior.
#pragma once

#include <filesystem>

#include "priortrack/gp/gpdm.h"
#include "priortrack/gp/sgplvm.h"
#include "priortrack/io/model_context.h"
#include "priortrack/track/tracking_prior.h"

namespace priortrack {

TrackingPrior make_tracking_prior(const ModelContext& context, const gp::Gpdm& model);
TrackingPrior make_tracking_prior(const ModelContext& context, const gp::Sgplvm& model);

/// Loads an sgplvm / gpdm / bgpdm model file. Throws ParseError for other types or files
/// without a skeleton and pose layout (e.g. learned from a plain matrix).
TrackingPrior load_tracking_prior(const std::filesystem::path& path);

}  // namespace priortrack
