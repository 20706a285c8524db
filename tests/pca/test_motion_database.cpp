// Motion databases (pca/motion_database.h): segmentation, motion vectors, parameters, root
// trajectory, legs-together phases, skeleton checks and root-layout merging.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "pca_test_data.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/core/error.h"
#include "priortrack/motion/resample.h"
#include "priortrack/pca/motion_database.h"

namespace priortrack::pca {
namespace {

using namespace priortrack::testing;

TEST(MotionDatabase, CyclesBecomeMotionVectorsOfMPoses) {
  const auto sources = synthetic_sources();
  MotionDatabaseOptions o;
  o.samples = 21;
  const MotionDatabase db = build_motion_database(sources, o);
  // Each synthetic trial lasts 3.4 periods: 2 or 3 complete cycles depending on the phase.
  int expected = 0;
  for (const auto& s : sources) expected += static_cast<int>(find_segments(s, MotionKind::Cyclic).size());
  EXPECT_GE(expected, 2 * static_cast<int>(sources.size()));
  ASSERT_EQ(db.num_vectors(), expected);
  EXPECT_EQ(db.vectors.cols(), 21 * db.pose_size());
  // The root is not in the pose vector (ch. 4.1.2); noisy rotation channels all vary.
  for (int i = 0; i < db.layout.size(); ++i) EXPECT_NE(db.layout.entry(i).joint, 0) << db.layout.entry(i).name;
  EXPECT_EQ(db.pose_size(), 3 * (db.layout.skeleton().num_joints() - 1 - 3)) << "13 joints but the root, minus 3 end sites";
  // Pose 0 of a vector is the left heel strike: the left hip flexed forward (x rotation < 0).
  const int lhip = db.layout.find("LeftUpLeg.Xrotation");
  ASSERT_GE(lhip, 0);
  for (int i = 0; i < db.num_vectors(); ++i) EXPECT_LT(db.vectors(i, lhip), -0.25) << "vector " << i;
}

TEST(MotionDatabase, ParametersAreLegNormalisedSpeeds) {
  const auto sources = synthetic_sources();
  const MotionDatabase db = build_motion_database(sources, {});
  for (const MotionVectorInfo& i : db.info) {
    const double v = i.source.ends_with("900") ? 900.0 : 1300.0;
    EXPECT_NEAR(i.speed_mm_per_s, v, 0.02 * v) << i.source;
    EXPECT_NEAR(i.normalized_speed, i.speed_mm_per_s / i.leg_length_mm, 1e-9) << i.source;
    EXPECT_EQ(i.parameter, i.normalized_speed);
    EXPECT_FALSE(i.parameter_given);
    EXPECT_GT(i.duration_s, 0.9);
  }
}

TEST(MotionDatabase, GivenParametersOverrideSpeed) {
  auto sources = synthetic_sources({1000});
  sources[1].parameter = 42.0;
  const MotionDatabase db = build_motion_database(sources, {});
  for (const MotionVectorInfo& i : db.info) {
    if (i.source_index == 1) {
      EXPECT_EQ(i.parameter, 42.0);
      EXPECT_TRUE(i.parameter_given);
    } else {
      EXPECT_NE(i.parameter, 42.0);
    }
  }
}

TEST(MotionDatabase, RootTrajectoryAdvancesOneStrideInLegLengths) {
  const auto sources = synthetic_sources({1200});
  const MotionDatabase db = build_motion_database(sources, {});
  // Mean over subjects of speed * period / leg length, forward along +z (the walker's heading).
  double expected = 0;
  for (const MotionVectorInfo& i : db.info) expected += i.speed_mm_per_s * i.duration_s / i.leg_length_mm;
  expected /= db.num_vectors();
  const Eigen::Vector3d end = db.root.position.bottomRows(1).transpose();
  EXPECT_NEAR(end.norm(), expected, 0.02 * expected);
  EXPECT_NEAR(std::abs(end.dot(Eigen::Vector3d::UnitY())), 0.0, 0.01) << "no net climb over a cycle";
  EXPECT_GT(db.root.start_height, 0.5);
  for (int n = 0; n < db.samples(); ++n) EXPECT_NEAR(db.root.rotation.row(n).norm(), 1.0, 1e-12);
}

TEST(MotionDatabase, LegsTogetherPhasesAreTheAnkleCrossings) {
  const auto sources = synthetic_sources();
  const MotionDatabase db = build_motion_database(sources, {});
  ASSERT_EQ(db.legs_together_phases.size(), 2u);
  // Reference: where the forward (+z) ankle separation of subject A's walk changes sign, at a
  // time step 20x finer than the data, as a fraction of the cycle after the left heel strike.
  const SyntheticSubject a = synthetic_subjects()[0];
  WalkSpec w = synthetic_spec(a, 0, 1);
  w.hip_amplitude += 0.05 * (900 - 1100) / 400.0;
  w.noise_rad = 0;
  w.fps = 1200;
  w.duration_s = a.period;
  const Motion fine = synthetic_walk(w);
  const Kinematics fk(fine.skeleton);
  const int la = fine.skeleton.require("LeftFoot"), ra = fine.skeleton.require("RightFoot");
  const double strike = synthetic_heel_strikes(w).front();
  std::vector<double> crossings;
  double prev = 0;
  for (int f = 0; f < fine.num_frames(); ++f) {
    const Eigen::Matrix3Xd p = fk.positions(fine.frame(f));
    const double s = p(2, la) - p(2, ra);
    if (f > 0 && (s > 0) != (prev > 0)) {
      double phase = (f - strike) / (w.period_s * w.fps);
      crossings.push_back(phase - std::floor(phase));
    }
    prev = s;
  }
  ASSERT_EQ(crossings.size(), 2u);
  std::sort(crossings.begin(), crossings.end());
  // Subjects differ a little in style; the database averages them.
  EXPECT_NEAR(db.legs_together_phases[0], crossings[0], 0.03);
  EXPECT_NEAR(db.legs_together_phases[1], crossings[1], 0.03);
  EXPECT_NEAR(db.legs_together_phases[1] - db.legs_together_phases[0], 0.5, 0.03) << "symmetric gait";
}

TEST(MotionDatabase, AcyclicSegmentsFollowKeyFrames) {
  auto sources = synthetic_sources({1000});
  for (auto& s : sources) s.key_frames = {10, 40, 70};
  MotionDatabaseOptions o;
  o.kind = MotionKind::Acyclic;
  o.samples = 31;
  const MotionDatabase db = build_motion_database(sources, o);
  ASSERT_EQ(db.num_vectors(), static_cast<int>(sources.size()));
  for (const auto& i : db.info) EXPECT_EQ(i.key_frames, (std::vector<double>{10, 40, 70}));
  // Sample 15 of 31 (mu = 0.5) is the middle key frame, exactly (time warp maps key 1 to 0.5).
  const PoseLayout own = layout_for_skeleton(db.layout, sources[0].motion.skeleton);
  const Eigen::VectorXd key = own.encode(sources[0].motion.frame(40), nullptr);
  const int d = db.pose_size();
  EXPECT_LT((db.vectors.row(0).segment(15 * d, d).transpose() - key).norm(), 1e-9);
  sources[0].key_frames = {10, 5};
  EXPECT_THROW(build_motion_database(sources, o), InvalidArgument);
}

TEST(MotionDatabase, RejectsMixedSkeletonsAndEmptyInput) {
  auto sources = synthetic_sources({1000});
  WalkSpec w = synthetic_spec(synthetic_subjects()[0], 1000, 3);
  w.names = generic_walk_names();
  MotionSource other;
  other.motion = synthetic_walk(w);
  other.name = "generic_names";
  sources.push_back(other);
  try {
    build_motion_database(sources, {});
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("generic_names"), std::string::npos) << e.what();
  }
  EXPECT_THROW(build_motion_database({}, {}), InvalidArgument);
  MotionDatabaseOptions bad;
  bad.samples = 2;
  EXPECT_THROW(build_motion_database(synthetic_sources({1000}), bad), InvalidArgument);
  bad = {};
  bad.parameterization = Parameterization::Positions;
  EXPECT_THROW(build_motion_database(synthetic_sources({1000}), bad), InvalidArgument);
  // A standing motion has no cycles.
  MotionSource still = synthetic_sources({1000})[0];
  for (int f = 1; f < still.motion.num_frames(); ++f) still.motion.frames.row(f) = still.motion.frames.row(0);
  EXPECT_THROW(build_motion_database({still}, {}), InvalidArgument);
}

TEST(MotionDatabase, OtherParameterisationsEncodeTheSameSegments) {
  const auto sources = synthetic_sources({1000});
  for (Parameterization p : {Parameterization::ExpMap, Parameterization::Quaternion}) {
    MotionDatabaseOptions o;
    o.parameterization = p;
    o.samples = 11;
    const MotionDatabase db = build_motion_database(sources, o);
    EXPECT_EQ(db.layout.parameterization(), p);
    // Decoding pose 0 of vector 0 gives back the resampled segment start (heel strike frame).
    const Eigen::VectorXd psi = db.vectors.row(0).head(db.pose_size()).transpose();
    const Motion& m = sources[static_cast<size_t>(db.info[0].source_index)].motion;
    const Eigen::VectorXd dofs = db.layout.decode(psi, m.frame(0));
    const Eigen::VectorXd expected = interpolate_frame(m, db.info[0].key_frames.front());
    EXPECT_LT((dofs.tail(dofs.size() - 6) - expected.tail(dofs.size() - 6)).cwiseAbs().maxCoeff(), 1e-6)
        << parameterization_name(p);
  }
}

}  // namespace
}  // namespace priortrack::pca
