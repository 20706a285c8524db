// IsValid of the track area's Options structs (tests/support/option_checks.h): batches,
// evaluation, overlays, OpenPose import and the image terms' options; and that their consumers
// refuse invalid options.
#include <gtest/gtest.h>

#include "priortrack/core/error.h"
#include "priortrack/track/batch.h"
#include "priortrack/track/evaluation.h"
#include "priortrack/track/flow_cost.h"
#include "priortrack/track/image_term_options.h"
#include "priortrack/track/openpose.h"
#include "priortrack/track/silhouette_cost.h"
#include "priortrack/track/stereo_cost.h"
#include "priortrack/track/visualize.h"
#include "support/option_checks.h"

namespace priortrack {
namespace {

using testing::kInf;
using testing::kNaN;

TEST(OptionValidators, BatchOptions) {
  testing::expect_option_checks<BatchOptions>("BatchOptions", {{"threads", [](auto& o) { o.threads = -1; }}});
  BatchOptions bad;
  bad.threads = -2;
  EXPECT_THROW(track_many(BatchManifest{}, bad), InvalidArgument);
}

TEST(OptionValidators, EvaluationOptions) {
  testing::expect_option_checks<EvaluationOptions>("EvaluationOptions", {
      {"first_frame", [](auto& o) { o.first_frame = -1; }},
      {"last_frame", [](auto& o) { o.first_frame = 5, o.last_frame = 3; }},
  });
  EvaluationOptions o;
  o.first_frame = 4, o.last_frame = -3;  // any negative last frame means the end
  EXPECT_TRUE(o.IsValid());
}

TEST(OptionValidators, OverlayOptions) {
  testing::expect_option_checks<OverlayOptions>("OverlayOptions", {
      {"panel_scale", [](auto& o) { o.panel_scale = 0; }},
      {"panel_scale", [](auto& o) { o.panel_scale = kInf; }},
      {"frames", [](auto& o) { o.frames = {0, -1}; }},
  });
}

TEST(OptionValidators, OpenPoseImportOptions) {
  testing::expect_option_checks<OpenPoseImportOptions>("OpenPoseImportOptions", {
      {"fps", [](auto& o) { o.fps = 0; }},
      {"fps", [](auto& o) { o.fps = kNaN; }},
      {"min_confidence", [](auto& o) { o.min_confidence = 1.5; }},
  });
  OpenPoseImportOptions bad;
  bad.fps = -30;
  EXPECT_THROW(import_openpose({}, bad), InvalidArgument);
}

template <class Options>
void expect_robust_term_checks(const std::string& name, double Options::*sigma, const std::string& sigma_name) {
  testing::expect_option_checks<Options>(name, {
      {"weight", [](auto& o) { o.weight = -1; }},
      {"weight", [](auto& o) { o.weight = kNaN; }},
      {sigma_name, [sigma](auto& o) { o.*sigma = 0; }},
      {sigma_name, [sigma](auto& o) { o.*sigma = kInf; }},
      {"cauchy_scale", [](auto& o) { o.cauchy_scale = 0; }},
  });
}

TEST(OptionValidators, ImageTermOptions) {
  expect_robust_term_checks<costs::FlowCostOptions>("FlowCostOptions", &costs::FlowCostOptions::sigma_px, "sigma_px");
  expect_robust_term_checks<costs::StereoCostOptions>("StereoCostOptions", &costs::StereoCostOptions::sigma, "sigma");
  expect_robust_term_checks<costs::SilhouetteCostOptions>("SilhouetteCostOptions", &costs::SilhouetteCostOptions::sigma_mm,
                                                          "sigma_mm");
  testing::expect_option_checks<ImageTermOptions>("ImageTermOptions", {
      {"silhouette_sigma_mm", [](auto& o) { o.silhouette_sigma_mm = -1; }},
      {"silhouette_sigma_mm", [](auto& o) { o.silhouette_sigma_mm = kNaN; }},
      {"silhouette_sigma_first_mm", [](auto& o) { o.silhouette_sigma_first_mm = 0; }},
      {"silhouette_sigma_min_mm", [](auto& o) { o.silhouette_sigma_min_mm = 0; }},
      {"silhouette_sigma_min_mm", [](auto& o) { o.silhouette_sigma_min_mm = 50, o.silhouette_sigma_max_mm = 10; }},
      {"silhouette_weight", [](auto& o) { o.silhouette_weight = kInf; }},
      {"flow_window_px", [](auto& o) { o.flow_window_px = 4; }},
  });
  ImageTermOptions automatic;  // sigma_s 0: automatic, the first pass at silhouette_sigma_first_mm
  EXPECT_TRUE(automatic.automatic_silhouette_sigma());
  EXPECT_EQ(automatic.silhouette_sigma_of_pass(), automatic.silhouette_sigma_first_mm);
  automatic.silhouette_sigma_mm = 7;
  EXPECT_FALSE(automatic.automatic_silhouette_sigma());
  EXPECT_EQ(automatic.silhouette_sigma_of_pass(), 7.0);
}

}  // namespace
}  // namespace priortrack
