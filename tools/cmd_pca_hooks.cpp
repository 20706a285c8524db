// Placeholder until the PCA motion model lands: every entry point reports it clearly.
#include "command_registry.h"
#include "model_commands.h"

namespace priortrack::cli {
namespace {
[[noreturn]] void not_yet() { throw CliFailure{"the pca-motion model is not available in this build yet", 2}; }
}  // namespace
void learn_pca_motion(const LearnArgs&) { not_yet(); }
void sample_pca_motion(const SampleArgs&) { not_yet(); }
void eval_prior_pca_motion(const EvalPriorArgs&) { not_yet(); }
void track_pca_motion(const TrackArgs&) { not_yet(); }
}  // namespace priortrack::cli
