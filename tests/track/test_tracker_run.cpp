// The tracker end to end on real mocap, kept small: a Balanced GPDM learned from two subject-07
// walks at 15 Hz (~40 poses, 60 learning iterations), synthetic observations of a third walk.
// Checks what the tracker promises: it beats the `none` baseline with few joints, never
// returns NaN, predicts through a total occlusion, interpolates between tracked frames when
// the observations are faster than the prior, honours mean-pose mode, and the synthetic data
// round-trips through the observation file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>

#include <Eigen/Geometry>

#include "priortrack/core/error.h"

#include "priortrack/gp/gpdm.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/io/model_context.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/track/evaluation.h"
#include "priortrack/track/multi_prior.h"
#include "priortrack/track/prior_file.h"
#include "priortrack/track/synth.h"
#include "priortrack/track/tracker.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

struct Shared {
  TrackingPrior bgpdm;
  Motion truth_source;  ///< 07_09 at 15 Hz
  bool ok = false;
};

const Shared& shared() {
  static const std::unique_ptr<Shared> s = [] {
    auto s = std::make_unique<Shared>();
    const auto a = testing::data_file("cmu/07/07_01.amc"), b = testing::data_file("cmu/07/07_02.amc"),
               c = testing::data_file("cmu/07/07_09.amc");
    if (!a || !b || !c) return s;
    std::vector<Motion> train = {subsample_motion(load_motion(a->string()), 8), subsample_motion(load_motion(b->string()), 8)};
    const TrainingPoses training = encode_training_motions(train, Parameterization::ExpMap);
    gp::GpdmOptions go;
    go.balanced = true;
    go.optimizer.max_iterations = 60;
    const gp::Gpdm model = gp::Gpdm::learn(training.poses, training.context.sequence_lengths, go);
    s->bgpdm = make_tracking_prior(training.context, model);
    s->truth_source = subsample_motion(load_motion(c->string()), 8);
    s->ok = true;
    return s;
  }();
  return *s;
}

#define SHARED_OR_SKIP()                                                                                   \
  const Shared& S = shared();                                                                              \
  if (!S.ok) GTEST_SKIP() << "bundled mocap cmu/07 not found: set PRIORTRACK_DATA to the folder holding cmu/"

ObservationSequence make_obs(const Motion& m, const std::string& joints, double noise, Motion* truth,
                             std::vector<Occlusion> occlusions = {}) {
  SynthOptions so;
  so.joints = joints;
  so.noise_px = noise;
  so.no_global_motion = true;
  so.occlusions = std::move(occlusions);
  so.seed = 5;
  return synthesize_observations(m, so, truth);
}

bool finite(const TrackResult& r) { return r.motion.frames.allFinite() && (r.latent.size() == 0 || r.latent.allFinite()); }

TEST(TrackerRun, PriorBeatsTheBaselineOnThesisNine) {
  SHARED_OR_SKIP();
  Motion truth;
  const ObservationSequence obs = make_obs(S.truth_source, "thesis9", 1.0, &truth);
  TrackerOptions o;
  o.sigma_e = 1.0;
  const TrackResult with = track(S.bgpdm, obs, o);
  const TrackResult without = track(make_none_prior(S.bgpdm.skeleton(), S.bgpdm.template_dofs), obs, o);
  ASSERT_TRUE(finite(with));
  ASSERT_TRUE(finite(without));
  EXPECT_EQ(with.failed_frames, 0);
  EvaluationOptions eo;
  eo.observations = &obs;
  const Evaluation ew = evaluate_motion(truth, with.motion, eo), en = evaluate_motion(truth, without.motion, eo);
  EXPECT_LT(ew.mpjpe_mm, 60.0) << "B-GPDM on thesis9, 1 px";
  EXPECT_LT(ew.mpjpe_mm * 2.0, en.mpjpe_mm) << "prior " << ew.mpjpe_mm << " mm vs none " << en.mpjpe_mm << " mm";
  ASSERT_TRUE(ew.reproj_px.has_value());
  EXPECT_LT(*ew.reproj_px, 3.0);
  EXPECT_EQ(with.motion.num_frames(), obs.num_frames());
  EXPECT_EQ(with.latent.rows(), obs.num_frames());
}

TEST(TrackerRun, TotalOcclusionIsPredictedByThePrior) {
  SHARED_OR_SKIP();
  Motion truth;
  const int n = S.truth_source.num_frames();
  const ObservationSequence obs = make_obs(S.truth_source, "thesis9", 1.0, &truth, {{n / 3, n / 3 + 8, {}}});
  TrackerOptions o;
  o.sigma_e = 1.0;
  const TrackResult r = track(S.bgpdm, obs, o);
  ASSERT_TRUE(finite(r));
  for (int f = n / 3; f < n / 3 + 8; ++f) EXPECT_EQ(r.frames[static_cast<size_t>(f)].observed, 0) << f;
  EvaluationOptions eo;
  eo.first_frame = n / 3;
  eo.last_frame = n / 3 + 8;
  const Evaluation during = evaluate_motion(truth, r.motion, eo);
  EXPECT_LT(during.mpjpe_mm, 150.0) << "the motion stays plausible through the gap";
  // The pose keeps changing during the gap (prediction, not a frozen frame).
  EXPECT_GT((r.motion.frames.row(n / 3 + 6) - r.motion.frames.row(n / 3 + 1)).norm(), 1e-3);
}

TEST(TrackerRun, APersonWhoWalksInIsTrackedFromTheFirstFrameThatSeesThem) {
  SHARED_OR_SKIP();
  // Nobody in the picture for the first 6 frames (a person walking into view): tracking starts
  // at frame 6, the frames before hold its state, and the rest tracks as usual.
  Motion truth;
  const int n = S.truth_source.num_frames(), lead = 6;
  const ObservationSequence obs = make_obs(S.truth_source, "thesis9", 1.0, &truth, {{0, lead, {}}});
  TrackerOptions o;
  o.sigma_e = 1.0;
  const TrackResult r = track(S.bgpdm, obs, o);
  ASSERT_TRUE(finite(r));
  EXPECT_EQ(r.leading_frames, lead);
  ASSERT_EQ(r.motion.num_frames(), n);
  ASSERT_EQ(static_cast<int>(r.frames.size()), n);
  ASSERT_EQ(r.latent.rows(), n);
  for (int f = 0; f < lead; ++f) {
    EXPECT_FALSE(r.frames[static_cast<size_t>(f)].tracked) << "frame " << f;
    EXPECT_EQ(r.motion.frames.row(f), r.motion.frames.row(lead)) << "frame " << f << " holds the first tracked state";
  }
  EXPECT_TRUE(r.frames[static_cast<size_t>(lead)].tracked);
  EvaluationOptions eo;
  eo.first_frame = lead;
  EXPECT_LT(evaluate_motion(truth, r.motion, eo).mpjpe_mm, 60.0) << "frames " << lead << ".." << n;
  // Nobody in any frame: TrackerRun.RejectsBadInputClearly.
}

TEST(TrackerRun, FasterObservationsAreInterpolated) {
  SHARED_OR_SKIP();
  // 30 Hz observations against the 15 Hz prior: every 2nd frame is tracked.
  const auto c = testing::data_file("cmu/07/07_09.amc");
  Motion truth;
  const Motion fast = subsample_motion(load_motion(c->string()).slice(0, 160), 4);
  const ObservationSequence obs = make_obs(fast, "all", 0.5, &truth);
  TrackerOptions o;
  o.sigma_e = 1.0;
  const TrackResult r = track(S.bgpdm, obs, o);
  ASSERT_TRUE(finite(r));
  EXPECT_EQ(r.frame_step, 2);
  EXPECT_EQ(r.motion.num_frames(), obs.num_frames());
  EXPECT_TRUE(r.frames[0].tracked);
  EXPECT_FALSE(r.frames[1].tracked);
  EvaluationOptions eo;
  eo.observations = &obs;
  EXPECT_LT(evaluate_motion(truth, r.motion, eo).mpjpe_mm, 60.0);
}

TEST(TrackerRun, PosePiecesGiveTheWholeBlockSolution) {
  SHARED_OR_SKIP();
  // One block per joint (the default) and y as one block (the Schur solver) solve the same
  // problems: the tracks agree to well under a millimetre, with the defaults (automatic
  // sigma_e, proportions) and with thesis9 points, on the Gaussian pose prior (the robust one
  // exists on the pieces only).
  Motion truth;
  const ObservationSequence obs = make_obs(S.truth_source, "thesis9", 1.0, &truth);
  TrackerOptions pieces;
  pieces.robust_prior_scale = 0;
  TrackerOptions whole = pieces;
  whole.pose_pieces = false;
  const TrackResult a = track(S.bgpdm, obs, pieces), b = track(S.bgpdm, obs, whole);
  ASSERT_TRUE(finite(a));
  ASSERT_TRUE(finite(b));
  EvaluationOptions eo;
  const Evaluation ea = evaluate_motion(truth, a.motion, eo), eb = evaluate_motion(truth, b.motion, eo);
  EXPECT_NEAR(ea.mpjpe_mm, eb.mpjpe_mm, 0.5) << "pieces " << ea.mpjpe_mm << " mm, whole block " << eb.mpjpe_mm << " mm";
  const Evaluation between = evaluate_motion(b.motion, a.motion, eo);
  EXPECT_LT(between.mpjpe_mm, 1.0) << "mean distance between the two tracks";
  EXPECT_NEAR(a.mean_iterations(), b.mean_iterations(), 0.5);
  // The `none` prior (joint limits as bounds on the pieces, the pose smoothness per piece), on
  // every keypoint of a 30 Hz walk, one pass at the noise level: a well-determined problem (at
  // 15 Hz the prior-free tracker loses the walk either way, and the two lose it differently).
  const auto c = testing::data_file("cmu/07/07_09.amc");
  Motion none_truth;
  const ObservationSequence all = make_obs(subsample_motion(load_motion(c->string()).slice(0, 200), 4), "all", 1.0, &none_truth);
  const TrackingPrior none = make_none_prior(S.bgpdm.skeleton(), S.bgpdm.template_dofs);
  pieces.sigma_e = whole.sigma_e = 1.0;
  pieces.estimate_proportions = whole.estimate_proportions = false;
  const TrackResult na = track(none, all, pieces), nb = track(none, all, whole);
  ASSERT_TRUE(finite(na));
  ASSERT_TRUE(finite(nb));
  EXPECT_LT(evaluate_motion(nb.motion, na.motion, eo).mpjpe_mm, 1.0)
      << "none prior: distance between the two tracks (errors " << evaluate_motion(none_truth, na.motion, eo).mpjpe_mm
      << " and " << evaluate_motion(none_truth, nb.motion, eo).mpjpe_mm << " mm)";
}

TEST(TrackerRun, OneFullSolveKeepsTheAlternationResult) {
  SHARED_OR_SKIP();
  // The default (one solve of the whole window state per frame) against Algorithm 1's
  // alternation (latents-only, full, latents-only solves): the same errors within 1 mm
  // (0.2 mm measured), with fewer solver iterations.
  Motion truth;
  const ObservationSequence obs = make_obs(S.truth_source, "thesis9", 1.0, &truth);
  TrackerOptions fast;
  TrackerOptions thesis;
  thesis.alternations = 1;
  const TrackResult a = track(S.bgpdm, obs, fast), b = track(S.bgpdm, obs, thesis);
  ASSERT_TRUE(finite(a));
  ASSERT_TRUE(finite(b));
  EvaluationOptions eo;
  const Evaluation ea = evaluate_motion(truth, a.motion, eo), eb = evaluate_motion(truth, b.motion, eo);
  EXPECT_NEAR(ea.mpjpe_mm, eb.mpjpe_mm, 1.0) << "one solve " << ea.mpjpe_mm << " mm, alternation " << eb.mpjpe_mm << " mm";
  EXPECT_LT(a.mean_iterations(), b.mean_iterations()) << "final-pass iterations per frame";
}

TEST(TrackerRun, MeanPoseModeStaysOnTheModel) {
  SHARED_OR_SKIP();
  Motion truth;
  const ObservationSequence obs = make_obs(S.truth_source.slice(0, 12), "all", 0.0, &truth);
  TrackerOptions o;
  o.sigma_e = 10.0;
  o.mode = TrackMode::MeanPose;
  const TrackResult r = track(S.bgpdm, obs, o);
  ASSERT_TRUE(finite(r));
  // Every pose is mu_Y of its latent position: decoding mu_Y(x) gives the frame's joint angles
  // (the root's channels are the global pose, not part of y).
  gp::PosePrior::Workspace ws(*S.bgpdm.pose);
  Eigen::VectorXd mu(S.bgpdm.pose_dim());
  const int root_dofs = S.bgpdm.skeleton().joint(0).num_dofs();
  for (int f = 0; f < r.motion.num_frames(); f += 3) {
    S.bgpdm.pose->mean(r.latent.row(f).transpose(), ws, mu);
    const Eigen::VectorXd frame = r.motion.frame(f);
    const Eigen::VectorXd decoded = S.bgpdm.layout->decode(mu, frame);
    const Eigen::Index n = frame.size() - root_dofs;
    EXPECT_LT((decoded.tail(n) - frame.tail(n)).cwiseAbs().maxCoeff(), 1e-9) << "frame " << f;
  }
}

TEST(TrackerRun, RejectsBadInputClearly) {
  SHARED_OR_SKIP();
  Motion truth;
  ObservationSequence obs = make_obs(S.truth_source.slice(0, 5), "thesis9", 0.0, &truth);
  TrackerOptions o;
  o.window = 0;
  EXPECT_THROW(track(S.bgpdm, obs, o), InvalidArgument);
  o = TrackerOptions{};
  // Nobody in any frame: an error naming the observations.
  ObservationSequence none = obs;
  none.source = "empty_obs.json";
  none.confidence.setZero();
  try {
    track(S.bgpdm, none, o);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("empty_obs.json: no frame of the 5 has 3 observed joints"), std::string::npos)
        << e.what();
  }
  o.mode = TrackMode::MeanPose;
  EXPECT_THROW(track(make_none_prior(S.bgpdm.skeleton()), obs, o), InvalidArgument);
}

TEST(TrackerRun, ObservationFileRoundTrip) {
  SHARED_OR_SKIP();
  Motion truth;
  const ObservationSequence obs = make_obs(S.truth_source.slice(0, 6), "thesis9", 2.0, &truth, {{2, 4, {"left_knee"}}});
  const auto path = testing::temp_dir("obs") / "o.json";
  write_observations(path, obs);
  const ObservationSequence back = read_observations(path);
  EXPECT_EQ(back.joint_names, obs.joint_names);
  EXPECT_EQ(back.joint_set, "thesis9");
  EXPECT_LT((back.u - obs.u).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(back.confidence, obs.confidence);
  const int knee = obs.joint_names[2] == "left_knee" ? 2 : -1;
  ASSERT_GE(knee, 0);
  EXPECT_FALSE(back.observed(2, knee));
  EXPECT_TRUE(back.observed(1, knee));
  EXPECT_NEAR(back.camera.fx, obs.camera.fx, 1e-9);
}

TEST(TrackerRun, MalformedObservationFilesNameTheProblem) {
  const auto dir = testing::temp_dir("badobs");
  auto expect_error = [&](const std::string& text, const std::string& needle, const std::string& what) {
    const auto p = dir / "bad.json";
    std::ofstream(p) << text;
    try {
      read_observations(p);
      ADD_FAILURE() << what << ": expected ParseError";
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << what << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << what << ": " << e.what();
    }
  };
  const std::string camera =
      R"("camera": {"width": 640, "height": 480, "fx": 500, "fy": 500, "cx": 320, "cy": 240,
         "camera_R_world": [[1,0,0],[0,1,0],[0,0,1]], "camera_t_world": [0,0,3000]})";
  expect_error("{ not json", "valid JSON", "syntax");
  expect_error(R"({"format": "other", "version": 1})", "priortrack-observations", "format");
  expect_error(R"({"format": "priortrack-observations", "version": 1, )" + camera +
                   R"(, "fps": 30, "joint_set": "thesis9", "joints": ["left_knee"], "frames": [[[1, 2, 1]], [[1, "x", 1]]]})",
               "number", "bad number");
  expect_error(R"({"format": "priortrack-observations", "version": 1, )" + camera +
                   R"(, "fps": 30, "joint_set": "thesis9", "joints": ["left_knee"], "frames": [[[1, 2, 1], [3, 4, 1]]]})",
               "1 [u, v, confidence] entries", "wrong joint count");
  expect_error(R"({"format": "priortrack-observations", "version": 1, )" + camera +
                   R"(, "fps": 30, "joint_set": "thesis9", "joints": ["left_knee"], "frames": [[[1, 2, 7]]]})",
               "confidence", "confidence out of range");
  expect_error(R"({"format": "priortrack-observations", "version": 1, )" + camera +
                   R"(, "fps": 30, "joint_set": "thesis9", "joints": ["left_pinky"], "frames": [[[1, 2, 1]]]})",
               "left_pinky", "unknown joint");
}

// ---- defaults that fit the data (issue 9) -------------------------------------------------------

TEST(TrackerDefaults, AutomaticSigmaFollowsTheNoise) {
  SHARED_OR_SKIP();
  // The estimate must rise with the noise: 0.5 px and 4 px observations of the same walk.
  double estimate[2] = {0, 0};
  const double noise[2] = {0.5, 4.0};
  for (int i = 0; i < 2; ++i) {
    Motion truth;
    const ObservationSequence obs = make_obs(S.truth_source, "all", noise[i], &truth);
    TrackerOptions o;  // sigma_e = 0: automatic
    ASSERT_EQ(o.sigma_e, 0.0);
    const TrackResult r = track(S.bgpdm, obs, o);
    ASSERT_TRUE(finite(r));
    EXPECT_EQ(r.passes, 2);
    estimate[i] = r.sigma_e;
  }
  EXPECT_GT(estimate[0], 0.2) << "0.5 px noise";
  EXPECT_LT(estimate[0], 2.0) << "0.5 px noise";
  EXPECT_GT(estimate[1], 2.0) << "4 px noise";
  EXPECT_LT(estimate[1], 8.0) << "4 px noise";
  EXPECT_GT(estimate[1], 2.5 * estimate[0]) << "the estimate follows the noise";
}

TEST(TrackerDefaults, ProportionsOfARescaledBodyAreRecovered) {
  SHARED_OR_SKIP();
  // The walk on a body with 15% shorter shins and 10% longer upper arms, seen with every joint.
  BodyProportions truth_p;
  truth_p.factor[static_cast<size_t>(BodySegment::Shin)] = 0.85;
  truth_p.factor[static_cast<size_t>(BodySegment::UpperArm)] = 1.10;
  Motion other = S.truth_source;
  other.skeleton = apply_proportions(other.skeleton, truth_p);
  Motion truth;
  const ObservationSequence obs = make_obs(other, "all", 0.5, &truth);
  TrackerOptions o;
  const TrackResult r = track(S.bgpdm, obs, o);
  ASSERT_TRUE(finite(r));
  const double shin = r.proportions.scale * r.proportions.factor[static_cast<size_t>(BodySegment::Shin)];
  const double arm = r.proportions.scale * r.proportions.factor[static_cast<size_t>(BodySegment::UpperArm)];
  EXPECT_NEAR(shin, 0.85, 0.05) << "shin factor";
  EXPECT_NEAR(arm, 1.10, 0.05) << "upper-arm factor";
  // The output skeleton carries them.
  const auto lengths = segment_lengths(r.motion.skeleton), truth_lengths = segment_lengths(truth.skeleton);
  EXPECT_NEAR(lengths[static_cast<size_t>(BodySegment::Shin)], truth_lengths[static_cast<size_t>(BodySegment::Shin)],
              0.05 * truth_lengths[static_cast<size_t>(BodySegment::Shin)]);
  // And they help: the same run on the prior's proportions is worse.
  TrackerOptions fixed = o;
  fixed.estimate_proportions = false;
  const TrackResult rf = track(S.bgpdm, obs, fixed);
  EvaluationOptions eo;
  const double e_est = evaluate_motion(truth, r.motion, eo).mpjpe_mm, e_fix = evaluate_motion(truth, rf.motion, eo).mpjpe_mm;
  EXPECT_LT(e_est, e_fix) << "estimated " << e_est << " mm vs fixed " << e_fix << " mm";
  EXPECT_TRUE(rf.proportions.is_identity());
}

TEST(TrackerDefaults, OneViewHoldsEachSegmentFactorWithinItsBound) {
  SHARED_OR_SKIP();
  // Shins at 0.6x, past what people differ by: from one view the batch may not follow them
  // past 1 / 1.25 (proportion_fit.h max_segment_factor_one_view), and it goes as far as that.
  BodyProportions truth_p;
  truth_p.factor[static_cast<size_t>(BodySegment::Shin)] = 0.6;
  Motion other = S.truth_source;
  other.skeleton = apply_proportions(other.skeleton, truth_p);
  Motion truth;
  const ObservationSequence obs = make_obs(other, "all", 0.5, &truth);
  const TrackResult r = track(S.bgpdm, obs, TrackerOptions{});
  ASSERT_TRUE(finite(r));
  for (int s = 0; s < kNumBodySegments; ++s) {
    const double f = r.proportions.factor[static_cast<size_t>(s)];
    EXPECT_GE(f, 1 / 1.25 - 1e-9) << segment_name(static_cast<BodySegment>(s));
    EXPECT_LE(f, 1.25 + 1e-9) << segment_name(static_cast<BodySegment>(s));
  }
  EXPECT_LT(r.proportions.factor[static_cast<size_t>(BodySegment::Shin)], 0.82) << "the shin goes to its bound";
}

// The upright-term tests: one side view at 3 px, proportions and style held, the up term on.
TrackerOptions lean_test_options() {
  TrackerOptions o;
  o.sigma_e = 3.0;
  o.estimate_proportions = false;
  o.estimate_style = false;
  o.root_up_weight = 1.0;
  return o;
}

// The learned up statistics with the mean turned by 20 degrees about the root's forward (+Z)
// axis: a lean towards the side camera.
RootFrameStatistics leaning_by_20_degrees(const RootFrameStatistics& learned) {
  RootFrameStatistics lean = learned;
  lean.mean = Eigen::AngleAxisd(20.0 * testing::kPi / 180.0, Eigen::Vector3d::UnitZ()) * learned.mean;
  return lean;
}

TEST(TrackerDefaults, UprightTermHoldsTheLeanThePriorLearned) {
  SHARED_OR_SKIP();
  // One side view, thesis9, 3 px noise: a lean of the body towards or away from the camera
  // (about its own forward axis) barely changes the image. Give the prior up statistics that say the pelvis
  // leans 20 degrees that way: with the term the tracked body follows, without it it does not;
  // with the training walk's own statistics the body stays as upright as without the term.
  Motion truth;
  const ObservationSequence obs = make_obs(S.truth_source, "thesis9", 3.0, &truth);
  const auto learned = root_up_statistics({S.truth_source}, Eigen::Vector3d::UnitY());
  ASSERT_TRUE(learned);
  auto mean_up = [](const Motion& m) {  // mean of R_t^T up over the frames
    const auto g = root_up_statistics({m}, Eigen::Vector3d::UnitY());
    return Eigen::Vector3d(g ? g->mean.normalized() : Eigen::Vector3d::Zero());
  };
  auto angle_deg = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / testing::kPi;
  };
  const RootFrameStatistics lean = leaning_by_20_degrees(*learned);
  const TrackerOptions o = lean_test_options();
  TrackingPrior leaning = S.bgpdm, plain = S.bgpdm, own = S.bgpdm;
  leaning.root_up = lean;
  own.root_up = learned;
  plain.root_up.reset();
  const TrackResult with = track(leaning, obs, o), without = track(plain, obs, o), with_own = track(own, obs, o);
  ASSERT_TRUE(finite(with) && finite(without) && finite(with_own));
  const double off_with = angle_deg(mean_up(with.motion), lean.mean), off_without = angle_deg(mean_up(without.motion), lean.mean);
  // 3 px noise: the data leave the lean loose; hand-measured 18.6 -> 11.6 degrees (7 of the 20).
  EXPECT_LT(off_with, off_without - 5.0) << "with the term " << off_with << " deg from the prior's lean, without " << off_without;
  const double tilt_own = angle_deg(mean_up(with_own.motion), mean_up(truth)),
               tilt_plain = angle_deg(mean_up(without.motion), mean_up(truth));
  EXPECT_LT(tilt_own, tilt_plain + 2.0) << "own statistics: " << tilt_own << " deg off the truth's lean, no term: " << tilt_plain;
  // The report says whether the term ran; several views turn it off by default.
  EXPECT_NE(track_report_json(with, leaning, o).find("\"root_up_term\": true"), std::string::npos);
  TrackerOptions automatic = o;
  automatic.root_up_weight = -1.0;
  EXPECT_DOUBLE_EQ(automatic.root_up_weight_for(1), 1.0);
  EXPECT_DOUBLE_EQ(automatic.root_up_weight_for(2), 0.0);
  automatic.root_turn_weight = -1.0;
  EXPECT_DOUBLE_EQ(automatic.root_turn_weight_for(1), 1.0);
  EXPECT_DOUBLE_EQ(automatic.root_turn_weight_for(3), 0.0);
}

TEST(TrackerDefaults, UprightTermTakesItsMeanFromThePoseRegression) {
  SHARED_OR_SKIP();
  // The up term's mean comes from the prior's pose regression when it has one: a regression
  // that predicts the 20-degree lean of the test above for every pose gives the track of that
  // lean as the one mean, to the bit; with root_up_given_pose off the regression is ignored.
  const ObservationSequence obs = make_obs(S.truth_source, "thesis9", 3.0, nullptr);
  const auto learned = root_up_statistics({S.truth_source}, Eigen::Vector3d::UnitY());
  ASSERT_TRUE(learned);
  const RootFrameStatistics lean = leaning_by_20_degrees(*learned);
  RootUpGivenPose regression;
  regression.pose_mean = Eigen::VectorXd::Zero(S.bgpdm.pose_dim());
  regression.gain = Eigen::MatrixXd::Zero(3, S.bgpdm.pose_dim());
  regression.mean = lean.mean;
  regression.residual_covariance = lean.covariance;
  regression.samples = lean.samples;
  regression.components = 1;
  const TrackerOptions o = lean_test_options();
  TrackingPrior one_mean = S.bgpdm, given_pose = S.bgpdm, plain = S.bgpdm;
  one_mean.root_up = lean;
  one_mean.root_up_given_pose.reset();
  given_pose.root_up = learned;
  given_pose.root_up_given_pose = regression;
  plain.root_up = learned;
  plain.root_up_given_pose.reset();
  const TrackResult a = track(one_mean, obs, o), b = track(given_pose, obs, o);
  ASSERT_TRUE(finite(a) && finite(b));
  EXPECT_EQ(a.motion.frames, b.motion.frames) << "the regression's mean must replace the one mean";
  TrackerOptions off = o;
  off.root_up_given_pose = false;
  const TrackResult c = track(given_pose, obs, off), d = track(plain, obs, o);
  EXPECT_EQ(c.motion.frames, d.motion.frames) << "root_up_given_pose off: the one training mean";
  EXPECT_NE(b.motion.frames, d.motion.frames) << "the regression's lean must change the track";
  // A track that explains its images is not rerun; one that does not (here: any, with a ratio
  // of 1e-6 sigma_e) is tracked again with the one mean, and the lower mean reprojection wins.
  EXPECT_FALSE(b.root_up_retried) << "3 px noise, fitted: no retry at the default ratio";
  auto mean_reprojection = [](const TrackResult& r) {
    double sum = 0;
    int n = 0;
    for (const FrameReport& f : r.frames)
      if (f.observed > 0 && !f.failed) sum += f.reprojection_px, ++n;
    return sum / n;
  };
  TrackerOptions eager = o;
  eager.root_up_retry_ratio = 1e-6;
  const TrackResult retried = track(given_pose, obs, eager);
  const TrackResult with_one_mean = track(given_pose, obs, off);
  EXPECT_TRUE(retried.root_up_retried);
  const bool one_mean_better = mean_reprojection(with_one_mean) < mean_reprojection(b);
  EXPECT_EQ(retried.root_up_one_mean, one_mean_better);
  EXPECT_EQ(retried.motion.frames, one_mean_better ? with_one_mean.motion.frames : b.motion.frames)
      << "the kept run is the one with the lower mean reprojection";
  EXPECT_NE(track_report_json(retried, given_pose, eager).find("\"root_up_retried\": true"), std::string::npos);
  TrackerOptions never = eager;
  never.root_up_retry_ratio = 0;
  EXPECT_FALSE(track(given_pose, obs, never).root_up_retried) << "ratio 0: never";
  TrackerOptions bad = o;
  bad.root_up_retry_ratio = -1;
  EXPECT_THROW(track(given_pose, obs, bad), InvalidArgument);
}

TEST(TrackerDefaults, RefinedFocalLengthMovesTowardTheTrueCamera) {
  SHARED_OR_SKIP();
  // The walk seen by the synthetic camera, tracked with a camera whose focal length is 25% too
  // long, then 20% too short (a wrong field-of-view guess). refine_focal must bring it at least
  // half way back toward the truth (in log), and the refined camera must be the one the final
  // pass tracks with: its error no worse than with the wrong camera.
  Motion truth;
  const ObservationSequence exact = make_obs(S.truth_source, "all", 0.5, &truth);
  const double true_f = exact.camera.fx;
  EvaluationOptions eo;
  for (const double wrong : {1.25, 0.8}) {
    const std::string name = "focal x" + std::to_string(wrong);
    ObservationSequence obs = exact;
    obs.camera.fx *= wrong;
    obs.camera.fy *= wrong;
    TrackerOptions o;
    o.refine_focal = true;
    const TrackResult r = track(S.bgpdm, obs, o);
    ASSERT_TRUE(finite(r)) << name;
    ASSERT_EQ(r.focal_scale.size(), 1u) << name;
    EXPECT_EQ(r.passes, 3) << name;
    const double refined_f = obs.camera.fx * r.focal_scale[0];
    const double before = std::abs(std::log(obs.camera.fx / true_f)), after = std::abs(std::log(refined_f / true_f));
    EXPECT_LT(after, 0.5 * before) << name << ": " << obs.camera.fx << " px refined to " << refined_f << " px, truth " << true_f;
    // Off by default, and then not reported.
    TrackerOptions plain;
    EXPECT_FALSE(plain.refine_focal);
    const TrackResult rp = track(S.bgpdm, obs, plain);
    EXPECT_TRUE(rp.focal_scale.empty()) << name;
    const double e_refined = evaluate_motion(truth, r.motion, eo).mpjpe_mm, e_wrong = evaluate_motion(truth, rp.motion, eo).mpjpe_mm;
    EXPECT_LT(e_refined, e_wrong + 1.0) << name << ": refined " << e_refined << " mm vs the wrong camera " << e_wrong << " mm";
  }
}

TEST(TrackerDefaults, SeveralPriorsKeepTheRightOneAndRejectOtherSkeletons) {
  SHARED_OR_SKIP();
  Motion truth;
  const ObservationSequence obs = make_obs(S.truth_source, "thesis9", 1.0, &truth);
  TrackerOptions o;
  MultiPriorOptions mo;
  mo.segment_frames = 10;
  // Two copies of one prior explain every segment alike (up to the tracker's rounding, which
  // is not bit-reproducible between runs): the track is as good as with one prior, and every
  // segment reports both scores, close to each other.
  const MultiPriorResult r = track_multi({S.bgpdm, S.bgpdm}, obs, o, mo);
  ASSERT_TRUE(r.result.motion.frames.allFinite());
  ASSERT_EQ(r.model_of_frame.size(), static_cast<size_t>(obs.num_frames()));
  for (int m : r.model_of_frame) EXPECT_TRUE(m == 0 || m == 1) << m;
  ASSERT_EQ(r.segments.size(), static_cast<size_t>((obs.num_frames() + 9) / 10));
  for (const MultiPriorSegment& seg : r.segments) {
    ASSERT_EQ(seg.scores_px.size(), 2u);
    EXPECT_TRUE(std::isfinite(seg.scores_px[0]) && std::isfinite(seg.scores_px[1])) << "segment " << seg.start;
    EXPECT_LT(seg.scores_px[static_cast<size_t>(seg.model)], 5.0) << "segment " << seg.start;
  }
  EXPECT_LT(evaluate_motion(truth, r.result.motion).mpjpe_mm, 80.0);
  // A prior on another skeleton structure cannot share the track.
  const TrackingPrior tiny = make_none_prior(read_asf(testing::fixture("asf/tiny.asf")));
  try {
    track_multi({S.bgpdm, tiny}, obs.num_frames() > 12 ? slice_observations(obs, 0, 12) : obs, o, mo);
    ADD_FAILURE() << "expected InvalidArgument for a prior on another skeleton";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("skeleton structure"), std::string::npos) << e.what();
  }
  EXPECT_THROW(slice_observations(obs, 5, 2), InvalidArgument);
  MultiPriorOptions invalid;
  invalid.segment_frames = 1;
  EXPECT_THROW(track_multi({S.bgpdm}, obs, o, invalid), InvalidArgument);
  EXPECT_THROW(track_multi({}, obs, o), InvalidArgument);
}

}  // namespace
}  // namespace priortrack
