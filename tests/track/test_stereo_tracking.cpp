// The stereo term in the tracker (track/tracker.h, ImageCues::stereo): on a held-out walk whose
// clouds are the true body's visible surface (every 7th silhouette pixel's first hit, 5 mm
// noise), the clouds must improve a monocular joints-only track, and must carry the track on
// their own after a 3-frame initialisation where the prior alone drifts.
#include <gtest/gtest.h>

#include <iostream>
#include <memory>
#include <random>

#include "priortrack/body/volume.h"
#include "priortrack/gp/gpdm.h"
#include "priortrack/io/model_context.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/motion/resample.h"
#include "priortrack/track/evaluation.h"
#include "priortrack/track/prior_file.h"
#include "priortrack/track/synth.h"
#include "priortrack/track/tracker.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

struct StereoWalk {
  TrackingPrior bgpdm;
  Motion truth;
  ObservationSequence obs;
  StereoSequence clouds;
  bool ok = false;
};

const StereoWalk& stereo_walk() {
  static const std::unique_ptr<StereoWalk> w = [] {
    auto w = std::make_unique<StereoWalk>();
    const auto a = testing::data_file("cmu/07/07_01.amc"), b = testing::data_file("cmu/07/07_02.amc"),
               c = testing::data_file("cmu/07/07_09.amc");
    if (!a || !b || !c) return w;
    std::vector<Motion> train = {subsample_motion(load_motion(a->string()), 8), subsample_motion(load_motion(b->string()), 8)};
    const TrainingPoses training = encode_training_motions(train, Parameterization::ExpMap);
    gp::GpdmOptions go;
    go.balanced = true;
    go.optimizer.max_iterations = 60;
    w->bgpdm = make_tracking_prior(training.context, gp::Gpdm::learn(training.poses, training.context.sequence_lengths, go));
    SynthOptions so;
    so.joints = "thesis9";
    so.noise_px = 1.0;
    so.no_global_motion = true;
    so.seed = 5;
    w->obs = synthesize_observations(subsample_motion(load_motion(c->string()), 8), so, &w->truth);
    // The visible surface of the true body from the observations' camera, 5 mm noise.
    const Eigen::VectorXd first = w->truth.frames.row(0).transpose();
    VolumeKinematics vk(w->truth.skeleton, default_body_volume(w->truth.skeleton, {}, &first));
    const PinholeCamera& cam = w->obs.camera;
    const Eigen::Vector3d o = cam.center_world();
    std::mt19937 rng(9);
    std::normal_distribution<double> noise(0.0, 5.0);
    w->clouds.source = "true surface of 07_09";
    for (int f = 0; f < w->truth.num_frames(); ++f) {
      const PosedVolume& posed = vk.update(w->truth.frame(f));
      const VolumeImage im = project_volume(posed, cam);
      StereoCloud cloud;
      int k = 0;
      for (int v = 0; v < im.height; ++v)
        for (int u = 0; u < im.width; ++u) {
          if (!im.foreground(u, v) || (++k % 7) != 0) continue;
          const Eigen::Vector3d d =
              (cam.camera_R_world.transpose() * Eigen::Vector3d((u + 0.5 - cam.cx) / cam.fx, (v + 0.5 - cam.cy) / cam.fy, 1.0))
                  .normalized();
          if (const auto hit = posed.intersect(o, d)) cloud.points.push_back(o + (hit->first + noise(rng)) * d);
        }
      w->clouds.frames.push_back(std::move(cloud));
    }
    w->ok = true;
    return w;
  }();
  return *w;
}

#define WALK_OR_SKIP()                                                                                     \
  const StereoWalk& W = stereo_walk();                                                                                  \
  if (!W.ok) GTEST_SKIP() << "bundled mocap cmu/07 not found: set PRIORTRACK_DATA to the folder holding cmu/"

Evaluation run(const StereoWalk& w, const ObservationSequence& obs, bool stereo, TrackResult* out = nullptr) {
  TrackerOptions o;
  o.sigma_e = 1.0;
  o.estimate_proportions = false;
  ImageCues cues;
  if (stereo) cues.stereo = std::span<const StereoSequence>(&w.clouds, 1);
  const TrackResult r = track(w.bgpdm, std::span<const ObservationSequence>(&obs, 1), cues, o);
  if (out) *out = r;
  return evaluate_motion(w.truth, r.motion, {});
}

TEST(StereoTracking, CloudsImproveAMonocularTrack) {
  WALK_OR_SKIP();
  ASSERT_GT(W.clouds.num_points() / W.clouds.frames.size(), 100u) << "points per frame";
  TrackResult r;
  const Evaluation joints = run(W, W.obs, false), both = run(W, W.obs, true, &r);
  std::cout << "joints: world " << joints.world_mpjpe_mm << " mm, root-aligned " << joints.mpjpe_mm << " mm; joints + stereo: world "
            << both.world_mpjpe_mm << " mm, root-aligned " << both.mpjpe_mm << " mm\n";
  EXPECT_LT(both.world_mpjpe_mm, 0.9 * joints.world_mpjpe_mm)
      << "world error, joints + stereo " << both.world_mpjpe_mm << " mm vs joints " << joints.world_mpjpe_mm << " mm";
  EXPECT_LT(both.mpjpe_mm, 0.9 * joints.mpjpe_mm) << "root-aligned " << both.mpjpe_mm << " vs " << joints.mpjpe_mm;
  int with_points = 0;
  for (const FrameReport& f : r.frames) with_points += f.stereo_points > 0 && f.stereo_cost > 0;
  EXPECT_EQ(with_points, static_cast<int>(r.frames.size())) << "every frame has a stereo term";
}

TEST(StereoTracking, CloudsAloneCarryTheTrackAfterTheInitialisation) {
  WALK_OR_SKIP();
  ObservationSequence init = W.obs;
  init.confidence.bottomRows(init.num_frames() - 3).setZero();
  const Evaluation alone = run(W, init, true), prior_only = run(W, init, false);
  std::cout << "stereo alone: world " << alone.world_mpjpe_mm << " mm, root-aligned " << alone.mpjpe_mm
            << " mm; the prior's prediction alone: world " << prior_only.world_mpjpe_mm << " mm\n";
  EXPECT_LT(alone.world_mpjpe_mm, 60.0) << "stereo alone after 3 frames of joints";
  EXPECT_LT(2.0 * alone.world_mpjpe_mm, prior_only.world_mpjpe_mm)
      << "stereo alone " << alone.world_mpjpe_mm << " mm vs the prior's prediction alone " << prior_only.world_mpjpe_mm << " mm";
}

}  // namespace
}  // namespace priortrack
