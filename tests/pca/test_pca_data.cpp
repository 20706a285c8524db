// The PCA motion model on the bundled CMU data (skipped when PRIORTRACK_DATA is absent):
// Q(d) of the subject-07 walks, recognition distances of a known and an unknown subject, the
// iClone family with both root layouts in one database, and tracking the held-out walk.
#include <gtest/gtest.h>

#include "pca_test_data.h"
#include "priortrack/core/error.h"
#include "priortrack/pca/motion_sources.h"
#include "priortrack/pca/pca_tracker.h"
#include "priortrack/pca/recognition.h"
#include "priortrack/track/evaluation.h"
#include "priortrack/track/synth.h"

namespace priortrack::pca {
namespace {

using namespace priortrack::testing;

std::vector<MotionSource> walks_07(const std::vector<std::string>& trials) {
  std::vector<std::string> files;
  for (const auto& t : trials) {
    const auto f = data_file("cmu/07/" + t + ".amc");
    if (!f) return {};
    files.push_back(f->string());
  }
  return load_motion_sources(files, {});
}

TEST(PcaData, SubjectSevenWalksNeedFewEigenMotions) {
  PRIORTRACK_DATA_OR_SKIP(asf, "cmu/07/07.asf");
  const auto sources = walks_07({"07_01", "07_02", "07_09", "07_10", "07_11"});
  const MotionDatabase db = build_motion_database(sources, {});
  EXPECT_EQ(db.num_vectors(), 8) << "1 + 1 + 2 + 2 + 2 detected cycles";
  EXPECT_EQ(db.options.samples, 33);
  const MotionPca m = MotionPca::learn(db, {});
  EXPECT_LE(m.dims(), 5) << "thesis ch. 4.1.2: five eigen-motions capture more than 90 %";
  EXPECT_GE(m.q_of_d(5), 0.9);
  EXPECT_EQ(m.training_info()[0].label, "07");
  // Legs pass each other about a quarter cycle after each heel strike (ch. 4.3.4.1).
  ASSERT_EQ(m.legs_together_phases().size(), 2u);
  EXPECT_NEAR(m.legs_together_phases()[0], 0.25, 0.08);
  EXPECT_NEAR(m.legs_together_phases()[1], 0.75, 0.08);
}

TEST(PcaData, UnknownSubjectIsFartherThanAHeldOutWalk) {
  PRIORTRACK_DATA_OR_SKIP(asf35, "cmu/35/35_01.amc");
  const auto train = walks_07({"07_01", "07_02", "07_09", "07_10"});
  ASSERT_FALSE(train.empty());
  const MotionPca m = MotionPca::learn(build_motion_database(train, {}), {});
  const Recognizer r(m);
  const Prediction known = r.classify(motion_coefficients(m, walks_07({"07_11"}).front()));
  const Prediction unknown = r.classify(motion_coefficients(m, bundled_source(asf35)));
  EXPECT_EQ(known.label, "07");
  EXPECT_GT(unknown.distance, 1.2 * known.distance) << "35_01 " << unknown.distance << " vs 07_11 " << known.distance;
}

TEST(PcaData, ICloneWalksOfBothRootLayoutsShareOneDatabase) {
  PRIORTRACK_DATA_OR_SKIP(a, "cmu-bvh-iclone/02/002_01.bvh");
  PRIORTRACK_DATA_OR_SKIP(b, "cmu-bvh-iclone/05/005_01.bvh");
  // 002_01 hangs CC_Base_Hip below RL_BoneRoot, 005_01 has it as the root; frame 0 is a T-pose.
  const auto sources = load_motion_sources({a.string() + ":1:", b.string() + ":1:"}, {});
  ASSERT_EQ(sources[0].motion.skeleton.num_dofs(), sources[1].motion.skeleton.num_dofs());
  MotionDatabaseOptions o;
  o.samples = 21;
  const MotionDatabase db = build_motion_database(sources, o);
  const size_t cycles = find_segments(sources[0], MotionKind::Cyclic).size() + find_segments(sources[1], MotionKind::Cyclic).size();
  EXPECT_GE(cycles, 4u);
  EXPECT_EQ(db.num_vectors(), static_cast<int>(cycles));
  EXPECT_GT(db.pose_size(), 20);
  const MotionPca m = MotionPca::learn(db, {});
  EXPECT_EQ(Recognizer(m).classes().size(), 2u);
}

TEST(PcaData, TracksTheHeldOutWalkFromThesisNinePoints) {
  PRIORTRACK_DATA_OR_SKIP(test, "cmu/07/07_11.amc");
  const MotionPca m = MotionPca::learn(build_motion_database(walks_07({"07_01", "07_02", "07_09", "07_10"}), {}), {});
  SynthOptions so;
  so.joints = "thesis9";
  so.noise_px = 1.0;
  so.no_global_motion = true;
  Motion truth;
  const ObservationSequence obs = synthesize_observations(load_motion(test.string()), so, &truth);
  PcaTrackerOptions o;
  o.sigma_e = 1.0;
  const PcaTrackResult r = track_pca(m, obs, o);
  EXPECT_EQ(r.failed_frames, 0);
  const Evaluation e = evaluate_motion(truth, r.motion);
  // Thesis fig. 7.30: 24.65 mm for PCA on its unseen test walk; ours measured 24.5 mm.
  EXPECT_LT(e.mpjpe_mm, 35.0);
  EXPECT_LT(r.mean_iterations(), 15.0);
}

TEST(PcaData, AcyclicBalanceSegmentsLearnAndTrack) {
  PRIORTRACK_DATA_OR_SKIP(b18, "cmu/49/49_18.amc");
  PRIORTRACK_DATA_OR_SKIP(b19, "cmu/49/49_19.amc");
  PRIORTRACK_DATA_OR_SKIP(b20, "cmu/49/49_20.amc");
  // The balance sequences have no gait cycles: each FILE:START:END range is one segment.
  const auto sources = load_motion_sources({b18.string() + ":100:400", b19.string() + ":100:400", b20.string() + ":100:400"}, {});
  ASSERT_EQ(infer_motion_kind(sources), MotionKind::Acyclic);
  MotionDatabaseOptions o;
  o.kind = MotionKind::Acyclic;
  o.samples = 40;
  const MotionPca m = MotionPca::learn(build_motion_database(sources, o), {});
  EXPECT_EQ(m.kind(), MotionKind::Acyclic);
  EXPECT_EQ(m.training_info()[0].key_frames, (std::vector<double>{0, 299}));
  // A cyclic walk cannot join them.
  std::vector<MotionSource> mixed = sources;
  mixed.push_back(walks_07({"07_01"}).front());
  EXPECT_THROW(infer_motion_kind(mixed), InvalidArgument);
  // Tracking a training segment: phase 0 -> 1 over the sequence.
  SynthOptions so;
  so.noise_px = 1.0;
  so.no_global_motion = true;
  Motion truth;
  const ObservationSequence obs = synthesize_observations(sources[0].motion, so, &truth);
  PcaTrackerOptions to;
  to.sigma_e = 1.0;
  const PcaTrackResult r = track_pca(m, obs, to);
  EXPECT_NEAR(r.initial_phase.front(), 0.0, 1e-12);
  EXPECT_NEAR(r.initial_phase.back(), 1.0, 1e-12);
  EXPECT_LT(evaluate_motion(truth, r.motion).mpjpe_mm, 10.0);
}

}  // namespace
}  // namespace priortrack::pca
