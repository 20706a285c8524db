// IsValid of the gp area's Options structs (tests/support/option_checks.h), and that their
// consumers refuse invalid options.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include "priortrack/core/error.h"
#include "priortrack/gp/latent_init.h"
#include "priortrack/gp/pose_prior.h"
#include "priortrack/gp/training_data.h"
#include "support/option_checks.h"

namespace priortrack::gp {
namespace {

using testing::kInf;
using testing::kNaN;

TEST(OptionValidators, LatentInitOptions) {
  testing::expect_option_checks<LatentInitOptions>("LatentInitOptions", {
      {"neighbours", [](auto& o) { o.neighbours = 0; }},
      {"lle_regularization", [](auto& o) { o.lle_regularization = -1e-3; }},
      {"lle_regularization", [](auto& o) { o.lle_regularization = kNaN; }},
      {"heat_kernel_width", [](auto& o) { o.heat_kernel_width = kInf; }},
  });
  LatentInitOptions bad;
  bad.neighbours = 0;
  const Eigen::MatrixXd Y = Eigen::MatrixXd::Random(12, 4);
  EXPECT_THROW(initial_latent_positions(Y, 2, LatentInit::kPca, {12}, bad), InvalidArgument);
}

TEST(OptionValidators, FitLatentOptions) {
  testing::expect_option_checks<FitLatentOptions>("FitLatentOptions", {
      {"max_iterations", [](auto& o) { o.max_iterations = 0; }},
      {"gradient_tolerance", [](auto& o) { o.gradient_tolerance = -1; }},
      {"function_tolerance", [](auto& o) { o.function_tolerance = kNaN; }},
  });
}

TEST(OptionValidators, TrainingDataOptions) {
  testing::expect_option_checks<TrainingDataOptions>("TrainingDataOptions", {
      {"subsample", [](auto& o) { o.subsample = 0; }},
  });
}

}  // namespace
}  // namespace priortrack::gp
