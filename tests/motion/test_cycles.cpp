// Gait-cycle segmentation on synthetic walkers with known heel strikes: translating and
// treadmill walks, y-up and z-up worlds, headings and curved paths, noise, runs, stylised
// slow walks, generic joint names, mirrored (left-handed) skeletons, a prepended T-pose frame,
// standing still, and the manual key-frame override.
#include <gtest/gtest.h>

#include <numbers>
#include <sstream>

#include "priortrack/core/error.h"
#include "priortrack/motion/cycles.h"
#include "test_cycles_walk.h"

namespace priortrack {
namespace {

using testing::synthetic_heel_strikes;
using testing::synthetic_walk;
using testing::WalkSpec;

std::string describe(const CycleDetection& d) {
  std::ostringstream os;
  os << "period " << d.period_frames << " frames, r " << d.autocorrelation << ", confidence " << d.confidence << ", events:";
  for (double e : d.events) os << ' ' << e;
  os << ", cycles:";
  for (const GaitCycle& c : d.cycles) os << " [" << c.start << ", " << c.end << ")";
  return os.str();
}

// Every true heel strike is found within `tol` frames, nothing else is, and the cycles are the
// consecutive pairs. Noise-free walkers use tol = 1 frame: the separation peak is slightly
// asymmetric (the knees flex 20 degrees of phase away from it), which biases the refined
// position by up to 0.6 frames.
void expect_events(const std::string& name, const CycleDetection& d, const std::vector<double>& truth, double tol) {
  ASSERT_EQ(d.events.size(), truth.size()) << name << ": " << describe(d);
  for (size_t i = 0; i < truth.size(); ++i)
    EXPECT_NEAR(d.events[i], truth[i], tol) << name << ": event " << i << "; " << describe(d);
  ASSERT_EQ(d.cycles.size(), truth.size() - 1) << name << ": " << describe(d);
  for (size_t i = 0; i + 1 < truth.size(); ++i) {
    EXPECT_NEAR(d.cycles[i].start, truth[i], tol + 0.5) << name << ": cycle " << i;
    EXPECT_NEAR(d.cycles[i].end, truth[i + 1], tol + 0.5) << name << ": cycle " << i;
    EXPECT_EQ(d.cycles[i].start, static_cast<int>(std::lround(d.cycles[i].start_position))) << name;
  }
}

TEST(Cycles, TranslatingWalkFindsEveryCompleteCycle) {
  WalkSpec w;  // 1.1 s period, 3.6 s at 120 Hz, first left heel strike at frame ~34
  const Motion m = synthetic_walk(w);
  const std::vector<double> truth = synthetic_heel_strikes(w);
  ASSERT_EQ(truth.size(), 4u);
  const CycleDetection d = detect_cycles(m);
  expect_events("translating", d, truth, 1.0);
  EXPECT_NEAR(d.period_s, w.period_s, 0.01) << describe(d);
  EXPECT_GT(d.confidence, 0.9) << describe(d);
  EXPECT_GT(d.signals.travel_mm, 0.9 * w.speed_mm_s * w.duration_s);
  EXPECT_EQ(d.signals.naming, SkeletonNaming::CmuBvhMotionBuilder);
  EXPECT_NE(d.event_definition.find("left heel strike"), std::string::npos) << d.event_definition;
}

TEST(Cycles, TreadmillWalkWithoutRootTranslation) {
  WalkSpec w;
  w.speed_mm_s = 0;
  const CycleDetection d = detect_cycles(synthetic_walk(w));
  expect_events("treadmill", d, synthetic_heel_strikes(w), 1.0);
  EXPECT_LT(d.signals.travel_mm, 1.0);
}

TEST(Cycles, ZUpWorldAndArbitraryHeading) {
  WalkSpec w;
  w.world_R_body = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  w.heading = 0.65;
  const CycleDetection d = detect_cycles(synthetic_walk(w));
  EXPECT_TRUE(d.signals.up.isApprox(Eigen::Vector3d::UnitZ())) << d.signals.up.transpose();
  expect_events("z-up, heading 0.65 rad", d, synthetic_heel_strikes(w), 1.0);
}

TEST(Cycles, CurvedWalk) {
  WalkSpec w;
  w.turn_rate = 0.35;  // 20 degrees per second
  w.duration_s = 4.5;
  const CycleDetection d = detect_cycles(synthetic_walk(w));
  expect_events("curved", d, synthetic_heel_strikes(w), 1.0);
}

TEST(Cycles, RobustToJointAngleNoise) {
  for (unsigned seed : {1u, 2u, 3u}) {
    WalkSpec w;
    // 1 degree on every rotation channel: ~20 mm of noise on the ankle separation per frame,
    // several times what optical mocap has. (Over 60 seeds the worst event error is 2.3 frames.)
    w.noise_rad = 1.0 * std::numbers::pi / 180;
    w.seed = seed;
    const CycleDetection d = detect_cycles(synthetic_walk(w));
    expect_events("noise seed " + std::to_string(seed), d, synthetic_heel_strikes(w), 3.0);
    EXPECT_GT(d.confidence, 0.7) << describe(d);
  }
}

TEST(Cycles, RunAtSixtyHertz) {
  WalkSpec w;
  w.fps = 60;
  w.period_s = 0.7;
  w.duration_s = 2.5;
  w.hip_amplitude = 0.6;
  w.knee_amplitude = 1.8;
  w.speed_mm_s = 3200;
  const CycleDetection d = detect_cycles(synthetic_walk(w));
  expect_events("run", d, synthetic_heel_strikes(w), 1.0);
  EXPECT_NEAR(d.period_s, 0.7, 0.02) << describe(d);
}

TEST(Cycles, StylisedSlowWideWalk) {
  WalkSpec w;
  w.period_s = 2.0;  // slow, exaggerated strides
  w.duration_s = 6.5;
  w.hip_amplitude = 0.75;
  w.phase0 = -1.0;
  const CycleDetection d = detect_cycles(synthetic_walk(w));
  expect_events("stylised", d, synthetic_heel_strikes(w), 1.0);
}

TEST(Cycles, GenericNamesAndMirroredSkeleton) {
  WalkSpec w;
  w.names = testing::generic_walk_names();
  CycleDetection d = detect_cycles(synthetic_walk(w));
  EXPECT_EQ(d.signals.naming, SkeletonNaming::Generic);
  expect_events("generic names", d, synthetic_heel_strikes(w), 1.0);
  // Left joints on the -x side: (left hip - right hip) x up points backwards; the toes fix it.
  w.mirrored = true;
  d = detect_cycles(synthetic_walk(w));
  expect_events("mirrored", d, synthetic_heel_strikes(w), 1.0);
}

TEST(Cycles, RightHeelStrikeEvent) {
  WalkSpec w;
  CycleOptions o;
  o.event = GaitEvent::RightHeelStrike;
  const CycleDetection d = detect_cycles(synthetic_walk(w), o);
  expect_events("right heel strike", d, synthetic_heel_strikes(w, false), 1.0);
  EXPECT_NE(d.event_definition.find("right heel strike"), std::string::npos);
}

TEST(Cycles, EventsAtTheVeryEdgesAreKeptOnlyWhenTheLandingWasRecorded) {
  // First heel strike 4 frames into the recording, last one 5 frames before its end: both
  // landings are recorded, so both cycles they bound are complete.
  WalkSpec w;
  w.fps = 60;
  w.period_s = 1.0;
  const double phase_per_frame = 2 * std::numbers::pi / (w.period_s * w.fps);
  w.phase0 = std::numbers::pi / 2 - 4 * phase_per_frame;
  w.duration_s = (4 + 2 * 60 + 5 + 1) / 60.0;  // 130 frames: strikes at 4, 64, 124
  const std::vector<double> truth = synthetic_heel_strikes(w);
  ASSERT_EQ(truth.size(), 3u);
  expect_events("edges", detect_cycles(synthetic_walk(w)), truth, 1.0);
  // Start the recording just after a heel strike and end it just before one: the separation
  // falls from the first frame and still rises at the last; neither is an event.
  w.phase0 = std::numbers::pi / 2 + 2 * phase_per_frame;
  w.duration_s = 115 / 60.0;  // strikes at -2 (before) and 58; the next at 118 is after the end
  const CycleDetection d = detect_cycles(synthetic_walk(w));
  ASSERT_EQ(d.events.size(), 1u) << describe(d);
  EXPECT_NEAR(d.events[0], 58, 1.0) << describe(d);
  EXPECT_TRUE(d.cycles.empty()) << describe(d);
}

TEST(Cycles, PrependedTPoseFrameIsTrimmed) {
  WalkSpec w;
  Motion m = synthetic_walk(w);
  // Insert a T-pose-like frame 0: legs together, at the first frame's root position.
  FrameMatrix frames(m.num_frames() + 1, m.frames.cols());
  frames.row(0).setZero();
  frames.block(0, 0, 1, 3) = m.frames.block(0, 0, 1, 3);
  frames.bottomRows(m.num_frames()) = m.frames;
  m.frames = frames;
  const CycleDetection d = detect_cycles(m);
  EXPECT_EQ(d.first_frame, 1) << describe(d);
  std::vector<double> truth = synthetic_heel_strikes(w);
  for (double& t : truth) t += 1;
  expect_events("T-pose frame 0", d, truth, 1.0);
  CycleOptions keep;
  keep.trim_discontinuous_ends = false;
  EXPECT_EQ(detect_cycles(m, keep).first_frame, 0);
}

TEST(Cycles, FrameRangeOption) {
  WalkSpec w;
  const Motion m = synthetic_walk(w);
  const std::vector<double> truth = synthetic_heel_strikes(w);
  CycleOptions o;
  o.first_frame = static_cast<int>(truth[1]) - 20;
  const CycleDetection d = detect_cycles(m, o);
  expect_events("range", d, std::vector<double>(truth.begin() + 1, truth.end()), 1.0);
  EXPECT_EQ(d.signals.separation_mm.size(), m.num_frames() - o.first_frame);
}

TEST(Cycles, StandingStillHasNoCycles) {
  WalkSpec w;
  Motion m = synthetic_walk(w);
  for (int f = 1; f < m.num_frames(); ++f) m.frames.row(f) = m.frames.row(0);
  const CycleDetection d = detect_cycles(m);
  EXPECT_TRUE(d.cycles.empty()) << describe(d);
  EXPECT_EQ(d.confidence, 0.0);
}

TEST(Cycles, ShufflingGetsLowConfidence) {
  WalkSpec w;
  w.hip_amplitude = 0.03;  // 2 degree strides: a few cm of separation
  w.knee_amplitude = 0.05;
  const CycleDetection d = detect_cycles(synthetic_walk(w));
  EXPECT_LT(d.confidence, 0.5) << describe(d);
}

TEST(Cycles, GaitSignalsOfTheWalker) {
  WalkSpec w;
  const Motion m = synthetic_walk(w);
  const GaitSignals g = gait_signals(m);
  ASSERT_EQ(g.separation_mm.size(), m.num_frames());
  EXPECT_NEAR(g.leg_length_mm, w.thigh_mm + w.shank_mm, 1e-9);
  // At a heel strike both knees are straight: separation = 2 (thigh + shank) sin(A).
  const double expected = 2 * (w.thigh_mm + w.shank_mm) * std::sin(w.hip_amplitude);
  const int strike = static_cast<int>(std::lround(synthetic_heel_strikes(w)[0]));
  EXPECT_NEAR(g.separation_mm.maxCoeff(), expected, 0.5);
  EXPECT_NEAR(g.separation_mm[strike], expected, 0.5);
  for (int i = 0; i < g.forward.cols(); ++i) ASSERT_NEAR(g.forward.col(i).z(), 1.0, 1e-9) << "frame " << i;
  EXPECT_GE(g.left_ankle_height_mm.minCoeff(), 0.0);
  // The swing foot is lifted by the knee: the left ankle is highest in its mid-swing.
  EXPECT_GT(g.left_ankle_height_mm.maxCoeff(), 50.0);
}

TEST(Cycles, ManualKeyFrames) {
  const std::vector<GaitCycle> c = cycles_from_key_frames({10.0, 130.4, 251.6}, 300);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].start, 10);
  EXPECT_EQ(c[0].end, 130);
  EXPECT_EQ(c[1].start, 130);
  EXPECT_EQ(c[1].end, 252);
  EXPECT_DOUBLE_EQ(c[1].end_position, 251.6);
  EXPECT_THROW(cycles_from_key_frames({10.0}, 300), InvalidArgument);
  EXPECT_THROW(cycles_from_key_frames({10.0, 5.0}, 300), InvalidArgument);
  EXPECT_THROW(cycles_from_key_frames({10.0, 300.0}, 300), InvalidArgument);
}

TEST(Cycles, OptionsValidation) {
  std::string why;
  CycleOptions o;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.min_period_s = 3.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("min_period_s"), std::string::npos) << why;
  EXPECT_THROW(detect_cycles(synthetic_walk(WalkSpec{}), o), InvalidArgument);
  o = CycleOptions{};
  o.first_frame = 50;
  o.end_frame = 40;
  EXPECT_FALSE(o.IsValid(&why));
  o = CycleOptions{};
  o.max_cycle_ratio = 0.5;
  EXPECT_FALSE(o.IsValid(&why));
}

TEST(Cycles, SkeletonWithoutLegsIsRejectedWithItsName) {
  Motion m;
  m.skeleton.name = "torso_only";
  Joint root;
  root.name = "pelvis";
  root.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition};
  m.skeleton.add_joint(root);
  m.frames = FrameMatrix::Zero(20, 3);
  try {
    detect_cycles(m);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("torso_only"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace priortrack
