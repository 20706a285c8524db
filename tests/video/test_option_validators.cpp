// IsValid of the video area's Options structs (tests/support/option_checks.h), and that the
// detector and the point tracker refuse invalid options.
#include <gtest/gtest.h>

#include "priortrack/core/error.h"
#include "priortrack/video/point_tracker.h"
#include "priortrack/video/pose_detector.h"
#include "support/option_checks.h"

namespace priortrack::video {
namespace {

using testing::kNaN;

TEST(OptionValidators, MoveNetOptions) {
  testing::expect_option_checks<MoveNetOptions>("MoveNetOptions", {
      {"model", [](auto& o) { o.model = "heavy"; }},
      {"node", [](auto& o) { o.node.clear(); }},
      {"crop_scale", [](auto& o) { o.crop_scale = 0; }},
      {"weak_crop_confidence", [](auto& o) { o.weak_crop_confidence = kNaN; }},
      {"multipose_min_score", [](auto& o) { o.multipose_min_score = -0.1; }},
  });
  MoveNetOptions bad;
  bad.model = "heavy";
  EXPECT_THROW(make_movenet_detector(bad), InvalidArgument);
}

TEST(OptionValidators, PointTrackerOptions) {
  testing::expect_option_checks<PointTrackerOptions>("PointTrackerOptions", {
      {"window_px", [](auto& o) { o.window_px = 2; }},
      {"pyramid_levels", [](auto& o) { o.pyramid_levels = -1; }},
      {"max_forward_backward_px", [](auto& o) { o.max_forward_backward_px = 0; }},
      {"redetect_correlation", [](auto& o) { o.redetect_correlation = 1.5; }},
      {"min_template_correlation", [](auto& o) { o.min_template_correlation = kNaN; }},
      {"template_px", [](auto& o) { o.template_px = 1; }},
      {"search_px", [](auto& o) { o.search_px = 10; }},
  });
  PointTrackerOptions bad;
  bad.window_px = 0;
  EXPECT_THROW(PointTracker(PointClicks{}, bad), InvalidArgument);
}

}  // namespace
}  // namespace priortrack::video
