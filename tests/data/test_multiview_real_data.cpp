// The multi-view tracker (track/tracker.h) on the real four-view capture of the bundled data
// (real/pose2sim-balance: OpenPose BODY_25B, Qualisys calibration): the calibration batch that
// estimates the body's proportions runs to its minimum instead of stopping after one shortened
// step. Under the data label (not the sanitizer pass): it tracks 4 x 100 real frames.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "priortrack/calibration/calibration.h"
#include "priortrack/io/convert.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/track/openpose.h"
#include "priortrack/track/tracker.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

/// The four views of the capture, imported with their calibration (fails the test when absent).
void load_capture(std::vector<ObservationSequence>* views, Motion* start) {
  PRIORTRACK_DATA_OR_SKIP(calibration, "real/pose2sim-balance/calibration/Calib_qualisys.toml");
  PRIORTRACK_DATA_OR_SKIP(first_view, "real/pose2sim-balance/pose/cam01");
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/49/49_18.amc");
  const std::vector<CalibratedCamera> cameras = read_calibration(calibration);
  for (int v = 1; v <= 4; ++v) {
    const std::string name = "cam_0" + std::to_string(v);
    OpenPoseImportOptions io;
    io.model = OpenPoseModel::Body25B;
    io.fps = 60;
    bool found = false;
    for (const CalibratedCamera& c : cameras)
      if (c.name == name) io.camera = c, found = true;
    ASSERT_TRUE(found) << name << " in " << calibration;
    const auto folder = first_view.parent_path() / ("cam0" + std::to_string(v));
    views->push_back(import_openpose(openpose_frame_files(folder), io));
  }
  *start = canonicalize_root(load_motion(amc.string()));
}

/// The capture and CMU 49's first pose (the `none` prior's body), loaded for each test.
class MultiViewRealData : public ::testing::Test {
 protected:
  void SetUp() override { load_capture(&views, &start); }
  std::vector<ObservationSequence> views;
  Motion start;
};

TEST_F(MultiViewRealData, ProportionBatchReachesItsMinimumWithGivenPerViewNoise) {
  if (HasFatalFailure() || IsSkipped()) return;
  const TrackingPrior none = make_none_prior(start.skeleton, start.frame(0));
  // Each camera's detector reports its confidences on its own scale (here the per-view noise
  // of the automatic estimate on this capture, docs/results/multiview.md, 17 / 11.4 / 30 /
  // 15.3 px, folded into the confidences), with one given sigma_e. With the batch's old
  // tolerance (a relative cost decrease of 1e-4) its first step, shortened where the joint
  // limits cut it, lowered the cost by 1e-7 and the batch stopped there (cost 3429 -> 3429):
  // the prior's skeleton unchanged, 65 mm from the peer's triangulation instead of 29.
  const double sigma_per_view[4] = {17.0, 11.4, 30.0, 15.3};
  for (size_t v = 0; v < views.size(); ++v) views[v].confidence *= std::pow(11.4 / sigma_per_view[v], 2);
  TrackerOptions o;
  o.sigma_e = 11.4;
  const TrackResult r = track(none, views, o);
  ASSERT_TRUE(r.motion.frames.allFinite());
  const TrackResult::CalibrationBatch& b = r.proportion_batch;
  EXPECT_EQ(b.frames, 60) << "the batch's frames";
  EXPECT_TRUE(b.converged) << "the batch stopped at its iteration limit (" << b.iterations << " iterations)";
  EXPECT_GT(b.iterations, 5) << "cost " << b.initial_cost << " -> " << b.final_cost;
  EXPECT_LT(b.final_cost, 0.5 * b.initial_cost) << "the batch barely moved: " << b.initial_cost << " -> " << b.final_cost;
  EXPECT_FALSE(r.proportions.is_identity(1e-3)) << "the prior's skeleton was kept (scale " << r.proportions.scale << ")";
  // The estimate is a body: within a few percent of CMU subject 49 overall.
  EXPECT_GT(r.proportions.scale, 0.9);
  EXPECT_LT(r.proportions.scale, 1.1);
  EXPECT_NE(track_report_json(r, none, o).find("\"batch\""), std::string::npos) << "the report names the batch";
}

// With the joint limits as Ceres parameter bounds, a window's step that pushed a pose out of
// its box was projected back and shortened, lowered the cost by less than the solve's function
// tolerance (1 %), and the solve stopped there: on this capture, with some per-view noise
// settings, 1-2 iterations per frame while the window cost grew 51 -> 2792 over 18 frames and
// every frame's reprojection 17 -> 65 px (the body falling 300 mm away); with others, 30
// iterations per frame without converging. As soft walls (TrackerOptions::joint_limit_sigma)
// the same settings track every frame. Each setting is one noise model a user could give.
TEST_F(MultiViewRealData, EveryFrameTracksUnderOtherPerViewNoiseSettings) {
  if (HasFatalFailure() || IsSkipped()) return;
  const TrackingPrior none = make_none_prior(start.skeleton, start.frame(0));
  const std::vector<std::vector<double>> settings = {{17, 11.4, 24, 12}, {17, 11.4, 30, 10}, {15, 10, 25, 10}};
  for (const std::vector<double>& sigmas : settings) {
    std::string name;
    for (double s : sigmas) name += (name.empty() ? "" : " / ") + std::to_string(static_cast<int>(s));
    TrackerOptions o;
    o.sigma_e_per_view = sigmas;
    const TrackResult r = track(none, views, o);
    ASSERT_TRUE(r.motion.frames.allFinite()) << name;
    double worst = 0, sum = 0;
    int worst_frame = -1, n = 0;
    for (size_t f = 0; f < r.frames.size(); ++f) {
      if (!r.frames[f].tracked || r.frames[f].observed == 0) continue;
      sum += r.frames[f].reprojection_px, ++n;
      if (r.frames[f].reprojection_px > worst) worst = r.frames[f].reprojection_px, worst_frame = static_cast<int>(f);
    }
    ASSERT_GT(n, 50) << name;
    // The detections' own consistency: a triangulation reprojects 16 px on average here, at
    // most 30 px in a frame (the tracked frames of the automatic noise model: 15 / 27 px).
    EXPECT_LT(sum / n, 20.0) << "sigma_e per view " << name << " px: mean reprojection";
    EXPECT_LT(worst, 35.0) << "sigma_e per view " << name << " px: frame " << worst_frame;
  }
}

}  // namespace
}  // namespace priortrack
