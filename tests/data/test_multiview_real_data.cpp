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

TEST(MultiViewRealData, ProportionBatchReachesItsMinimumWithGivenPerViewNoise) {
  PRIORTRACK_DATA_OR_SKIP(calibration, "real/pose2sim-balance/calibration/Calib_qualisys.toml");
  PRIORTRACK_DATA_OR_SKIP(first_view, "real/pose2sim-balance/pose/cam01");
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/49/49_18.amc");
  const std::vector<CalibratedCamera> cameras = read_calibration(calibration);
  std::vector<ObservationSequence> views;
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
    views.push_back(import_openpose(openpose_frame_files(folder), io));
  }
  const Motion start = canonicalize_root(load_motion(amc.string()));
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

}  // namespace
}  // namespace priortrack
