// io/training_set.h: the training sequences of a GP prior (subsampling, skeleton transfer,
// frame-rate and length checks, gait cycles, root velocity).
#include <gtest/gtest.h>

#include "priortrack/core/error.h"
#include "priortrack/io/bvh.h"
#include "priortrack/io/convert.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/io/training_set.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

using testing::fixture;

Motion bvh_fixture(const std::string& name) { return read_bvh(fixture("bvh/" + name)); }

void expect_message_has(const std::function<void()>& call, const std::string& needle, const std::string& what) {
  try {
    call();
    ADD_FAILURE() << what << ": expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << what << ": " << e.what();
  }
}

TEST(TrainingSet, SubsamplesEachMotionIntoOneSequence) {
  const Motion a = bvh_fixture("cmu_motionbuilder_style.bvh");
  ASSERT_GE(a.num_frames(), 4);
  TrainingSetOptions o;
  o.subsample = 2;
  const TrainingSet t = make_training_set({a, a}, {"first.bvh", "second.bvh"}, o);
  ASSERT_EQ(t.sequences.size(), 2u);
  EXPECT_DOUBLE_EQ(t.source_fps, a.fps());
  const int expected = (a.num_frames() + 1) / 2;  // frames 0, 2, 4, ...
  for (size_t s = 0; s < 2; ++s) {
    const TrainingSequence& seq = t.sequences[s];
    EXPECT_EQ(seq.file, s == 0 ? "first.bvh" : "second.bvh");
    EXPECT_EQ(seq.start, 0);
    EXPECT_EQ(seq.end, a.num_frames());
    EXPECT_EQ(seq.motion.num_frames(), expected) << "sequence " << s;
    EXPECT_NEAR(seq.motion.fps(), a.fps() / 2, 1e-9) << "sequence " << s;
  }
  EXPECT_TRUE(t.transferred_files.empty()) << "the same skeleton needs no transfer";
  // The kept frames are the canonicalised source frames 0, 2, 4, ...
  const Motion canonical = canonicalize_root(a);
  EXPECT_TRUE(same_skeleton(t.skeleton, canonical.skeleton));
  for (int i = 0; i < expected; ++i)
    EXPECT_LT((t.sequences[0].motion.frame(i) - canonical.frame(2 * i)).norm(), 1e-12) << "frame " << 2 * i;
  EXPECT_EQ(t.motions().size(), 2u);
}

TEST(TrainingSet, TransfersAnotherSkeletonOntoTheFirst) {
  const Motion a = bvh_fixture("cmu_motionbuilder_style.bvh");
  // Another subject: the same joints with a longer shin (the last joint with DOFs whose
  // offset is not zero), so the skeletons differ and the second motion is transferred.
  Motion b = a;
  int changed = -1;
  for (int j = b.skeleton.num_joints() - 1; j > 0 && changed < 0; --j)
    if (b.skeleton.joint(j).num_dofs() > 0 && b.skeleton.joint(j).offset.norm() > 0) changed = j;
  ASSERT_GE(changed, 0);
  b.skeleton.mutable_joint(changed).offset *= 1.2;
  ASSERT_FALSE(same_skeleton(canonicalize_root(a).skeleton, canonicalize_root(b).skeleton)) << "the case must need a transfer";
  const TrainingSet t = make_training_set({a, b}, {"a.bvh", "b.bvh"}, {});
  ASSERT_EQ(t.transferred_files, std::vector<std::string>{"b.bvh"});
  EXPECT_TRUE(same_skeleton(t.sequences[1].motion.skeleton, t.skeleton));
  // Only an offset changed: the joint angles carry over (almost) exactly.
  EXPECT_LT(t.max_transfer_residual_rad, 1e-6);
}

TEST(TrainingSet, RejectsMismatchedRatesShortSequencesAndNothing) {
  const Motion a = bvh_fixture("cmu_motionbuilder_style.bvh");
  Motion faster = a;
  faster.frame_time = a.frame_time / 2;
  expect_message_has([&] { make_training_set({a, faster}, {"a.bvh", "fast.bvh"}, {}); }, "fast.bvh", "frame rate");
  TrainingSetOptions o;
  o.subsample = a.num_frames();  // keeps frame 0 only
  expect_message_has([&] { make_training_set({a}, {"short.bvh"}, o); }, "expected at least 2", "too few poses");
  expect_message_has([&] { make_training_set({}, {}, {}); }, "found none", "no motions");
  o.subsample = 0;
  expect_message_has([&] { make_training_set({a}, {}, o); }, "subsample", "subsample 0");
  expect_message_has([&] { make_training_set({a}, {"x", "y"}, {}); }, "one per motion", "name count");
}

TEST(TrainingSet, LoadsFilesWithFrameRangesAndNamesThem) {
  const std::string file = fixture("bvh/cmu_motionbuilder_style.bvh").string();
  const Motion whole = load_motion(file);
  ASSERT_GE(whole.num_frames(), 3);
  const std::string ranged = file + ":1:3";
  const TrainingSet t = load_training_set({ranged}, {});
  ASSERT_EQ(t.sequences.size(), 1u);
  EXPECT_EQ(t.sequences[0].file, ranged);
  EXPECT_EQ(t.sequences[0].motion.num_frames(), 2);
  expect_message_has([&] { load_training_set({}, {}); }, "found none", "no files");
  EXPECT_THROW(load_training_set({file + ".missing"}, {}), Error);
}

TEST(TrainingSet, CyclesOnlyAndRootVelocityOfAWalk) {
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_01.amc");
  TrainingSetOptions o;
  o.subsample = 4;
  const TrainingSet whole = load_training_set({amc.string()}, o);
  o.cycles_only = true;
  const TrainingSet cycles = load_training_set({amc.string()}, o);
  ASSERT_FALSE(cycles.sequences.empty());
  int kept = 0;
  for (const TrainingSequence& s : cycles.sequences) {
    EXPECT_LT(s.start, s.end);
    EXPECT_LE(s.end, whole.sequences[0].end);
    kept += s.end - s.start;
  }
  EXPECT_LE(kept, whole.sequences[0].end) << "complete cycles are a part of the walk";
  // The walk moves forward: about 1.3 m/s at 30 model frames per second is ~40 mm per frame.
  const Eigen::Vector3d v = training_root_velocity(whole, Eigen::Vector3d::UnitY());
  EXPECT_NEAR(v.y(), 0.0, 1e-9) << "horizontal velocity only";
  EXPECT_GT(v.norm(), 10.0);
  EXPECT_LT(v.norm(), 100.0);
}

}  // namespace
}  // namespace priortrack
