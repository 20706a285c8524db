// Tracking with the PCA motion model (pca/pca_tracker.h): residual Jacobians by the chain rule
// of eq. 4.9 against central differences (EXPECT_COST_JACOBIANS), phase initialisation, sliding-window tracking and the
// ch. 4.4.3 sequence fit on synthetic walkers (no bundled data needed).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "pca/pca_costs.h"
#include "pca_test_data.h"
#include "support/cost_jacobians.h"
#include "support/volume_images.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "priortrack/pca/pca_tracker.h"
#include "priortrack/pca/phase_init.h"
#include "priortrack/track/evaluation.h"
#include "priortrack/track/silhouettes.h"
#include "priortrack/track/synth.h"
#include "priortrack/body/volume.h"
#include "priortrack/motion/root_statistics.h"

namespace priortrack::pca {
namespace {

using namespace priortrack::testing;

const MotionPca& synthetic_model() {
  static const MotionPca m = [] {
    MotionDatabaseOptions o;
    o.samples = 33;
    return MotionPca::learn(build_motion_database(synthetic_sources(), o), {});
  }();
  return m;
}

// A trial of subject B at 1100 mm/s (between the training speeds) on a treadmill, seen from the
// side; its truth, observations with `noise` px.
struct Scene {
  Motion truth;
  ObservationSequence obs;
};
Scene scene(double noise, const std::string& joints = "all", unsigned seed = 77) {
  SyntheticSubject b = synthetic_subjects()[1];
  WalkSpec w = synthetic_spec(b, 1100, seed);
  w.duration_s = 1.6 * b.period;
  w.phase0 = 1.0;
  Scene s;
  SynthOptions so;
  so.noise_px = noise;
  so.joints = joints;
  so.no_global_motion = true;
  so.seed = seed;
  s.obs = synthesize_observations(synthetic_walk(w), so, &s.truth);
  s.obs.source = "synthetic subject B";
  return s;
}

// The true silhouettes and textured grey frames of the scene's truth (the volumetric body of its
// skeleton through the observations' camera, drawn by `draw` per frame).
template <class Sequence, class Draw>
Sequence rendered_truth(const Scene& s, Draw draw) {
  VolumeKinematics vk(s.truth.skeleton, default_body_volume(s.truth.skeleton));
  Sequence out;
  out.source = "rendered synthetic subject B";
  for (int f = 0; f < s.truth.num_frames(); ++f) out.frames.push_back(draw(vk.update(s.truth.frame(f)), s.obs.camera));
  return out;
}
SilhouetteSequence true_masks(const Scene& s) { return rendered_truth<SilhouetteSequence>(s, silhouette_mask); }
GreyFrames true_frames(const Scene& s) { return rendered_truth<GreyFrames>(s, textured_image); }

// ---- residual Jacobians ----------------------------------------------------------------

TEST(PcaCosts, JointObservationJacobianIsTheChainRuleOfEq49) {
  const MotionPca& model = synthetic_model();
  PinholeCamera cam;
  cam.fx = cam.fy = 900;
  cam.camera_R_world = axis_rotation(1, 0.4);
  cam.camera_t_world = Eigen::Vector3d(100, -200, 5000);
  const priortrack::costs::BodyModel body(model.layout(), Eigen::VectorXd::Zero(model.skeleton().num_dofs()), cam, nullptr);
  const std::vector<int> joints = {3, 8, 12};  // left ankle, right ankle, neck of the walker
  const Eigen::Matrix3d Q = axis_rotation(1, 0.7) * axis_rotation(0, 0.1);
  priortrack::costs::FrameKinematics fk(body, joints, &Q);
  detail::FramePose pose(model);
  for (int k = 0; k < 3; ++k) {
    detail::PcaJointObservationCost cost(&pose, &fk, k, Eigen::Vector2d(300, 200), 0.7);
    const Eigen::VectorXd x = 0.8 * model.training_coefficients().row(k).transpose();
    const Eigen::VectorXd mu = Eigen::VectorXd::Constant(1, 0.37 + 0.2 * k);
    const Eigen::VectorXd z = Eigen::Vector3d(30, 950, -40), phi = Eigen::Vector3d(0.05, -0.1, 0.02);
    EXPECT_COST_JACOBIANS(cost, {x, mu, z, phi}, 1e-6) << "blocks (x, mu, z, phi) of joint " << joints[k];
  }
}

TEST(PcaCosts, CoefficientCostJacobian) {
  const Eigen::VectorXd target = Eigen::Vector3d(0.1, -0.2, 0.3), lambda = Eigen::Vector3d(4.0, 1.0, 0.25);
  detail::CoefficientCost cost(target, lambda, 0.5);
  const Eigen::VectorXd x = Eigen::Vector3d(1.0, 2.0, -1.0);
  const double* p[1] = {x.data()};
  Eigen::Vector3d r;
  ASSERT_TRUE(cost.Evaluate(p, r.data(), nullptr));
  EXPECT_NEAR(r[0], (1.0 - 0.1) / (0.5 * 2.0), 1e-15);
  EXPECT_COST_JACOBIANS(cost, {x}, 1e-8) << "coefficient cost";
}

TEST(PcaCosts, PhaseRateCostJacobian) {
  detail::PhaseRateCost cost(0.01, 0.002);
  const double a = 0.31, b = 0.325;
  const double* params[2] = {&a, &b};
  double r = 0;
  ASSERT_TRUE(cost.Evaluate(params, &r, nullptr));
  EXPECT_NEAR(r, (0.325 - 0.31 - 0.01) / 0.002, 1e-12);
  EXPECT_COST_JACOBIANS(cost, {Eigen::VectorXd::Constant(1, a), Eigen::VectorXd::Constant(1, b)}, 1e-8) << "phase-rate cost";
}

// ---- phase initialisation ----------------------------------------------------------------

TEST(PhaseInit, LinearCandidatesAndGivenRange) {
  const MotionPca& model = synthetic_model();
  const Scene s = scene(0.0);
  PhaseInitOptions o;
  const auto c = phase_candidates(model, s.obs, o);
  ASSERT_EQ(c.size(), 8u);
  const double period = model.mean_duration_s() * s.obs.fps;
  EXPECT_NEAR(c[3][10] - c[3][0], 10 / period, 1e-12);
  EXPECT_NEAR(c[3][0], 3.0 / 8.0, 1e-15);
  o.start_phase = 0;
  o.end_phase = 1;
  const auto one = phase_candidates(model, s.obs, o);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].front(), 0.0);
  EXPECT_NEAR(one[0].back(), 1.0, 1e-12) << "the thesis's 0 -> 1 over the sequence (ch. 7.2.1.2)";
}

TEST(PhaseInit, SplineThroughKeysContinuesLinearly) {
  const std::vector<double> mu = spline_phases({10, 30, 50}, {0.25, 0.75, 1.25}, 61);
  EXPECT_NEAR(mu[10], 0.25, 1e-12);
  EXPECT_NEAR(mu[30], 0.75, 1e-12);
  EXPECT_NEAR(mu[50], 1.25, 1e-12);
  EXPECT_NEAR(mu[0], 0.0, 1e-12) << "equally spaced keys give a straight line";
  EXPECT_NEAR(mu[60], 1.5, 1e-12);
  EXPECT_THROW(spline_phases({10}, {0.2}, 20), InvalidArgument);
  EXPECT_THROW(spline_phases({10, 5}, {0.2, 0.7}, 20), InvalidArgument);
}

TEST(PhaseInit, LegsTogetherFramesFromTheImageAnkles) {
  const Scene s = scene(0.5);
  const MotionPca& model = synthetic_model();
  const double period = synthetic_subjects()[1].period * s.obs.fps;
  const std::vector<double> keys = legs_together_frames(s.obs, period);
  // Truth: frames where the two ankles of the truth have the same forward coordinate.
  const Kinematics fk(s.truth.skeleton);
  const int la = s.truth.skeleton.require("LeftFoot"), ra = s.truth.skeleton.require("RightFoot");
  std::vector<double> truth;
  double prev = 0;
  for (int f = 0; f < s.truth.num_frames(); ++f) {
    const Eigen::Matrix3Xd p = fk.positions(s.truth.frame(f));
    const double sep = p(2, la) - p(2, ra);
    if (f > 0 && (sep > 0) != (prev > 0)) truth.push_back(f - 1 + prev / (prev - sep));
    prev = sep;
  }
  ASSERT_GE(truth.size(), 2u);
  ASSERT_EQ(keys.size(), truth.size()) << "one detection per crossing";
  for (size_t i = 0; i < keys.size(); ++i) EXPECT_NEAR(keys[i], truth[i], 0.06 * period) << "crossing " << i;
  PhaseInitOptions o;
  o.method = PhaseInitMethod::KeyPostures;
  const auto c = phase_candidates(model, s.obs, o);
  ASSERT_EQ(c.size(), 2u) << "both left/right assignments";
  const double together = model.legs_together_phases()[0];
  EXPECT_NEAR(c[0][static_cast<size_t>(std::lround(keys[0]))], together, 0.02);
}

TEST(PhaseInit, LegsTogetherFramesFromTheSilhouettesWidth) {
  // Thesis 4.3.4.1 / fig. 4.14: the times of minimal mask width are the legs-together postures.
  // Masks of the volumetric body of the truth through the observations' camera.
  const Scene s = scene(0.5);
  const MotionPca& model = synthetic_model();
  const double period = synthetic_subjects()[1].period * s.obs.fps;
  SilhouetteSequence masks = true_masks(s);
  const std::vector<double> widths = silhouette_leg_widths(masks);
  ASSERT_EQ(static_cast<int>(widths.size()), s.obs.num_frames());
  const std::vector<double> from_masks = legs_together_frames(widths, period);
  const std::vector<double> from_ankles = legs_together_frames(s.obs, period);
  ASSERT_GE(from_masks.size(), 2u);
  ASSERT_EQ(from_masks.size(), from_ankles.size()) << "one detection per crossing from either cue";
  for (size_t i = 0; i < from_masks.size(); ++i)
    EXPECT_NEAR(from_masks[i], from_ankles[i], 0.06 * period) << "crossing " << i << ": mask width vs ankle distance";
  PhaseInitOptions o;
  o.method = PhaseInitMethod::KeyPostures;
  o.leg_spread = widths;
  EXPECT_EQ(phase_candidates(model, s.obs, o).size(), 2u) << "both left/right assignments";
  o.leg_spread.pop_back();
  EXPECT_THROW(phase_candidates(model, s.obs, o), InvalidArgument) << "one value per frame";
  // An empty mask is unknown, not zero.
  masks.frames[3].pixels.assign(masks.frames[3].pixels.size(), 0);
  EXPECT_TRUE(std::isnan(silhouette_leg_widths(masks)[3]));
}

// ---- tracking ------------------------------------------------------------------------------

TEST(PcaTracker, TracksAnUnseenSpeedOfATrainingSubject) {
  const MotionPca& model = synthetic_model();
  const Scene s = scene(1.0);
  PcaTrackerOptions o;
  o.sigma_e = 1.0;
  o.window = 3;
  // Tracked with the subject's own bone lengths (the model's skeleton is subject A's; with it
  // the 3D error is ~60 mm from the 3 cm shorter bones alone).
  const PcaTrackResult r = track_pca(model_on_skeleton(model, s.truth.skeleton), s.obs, o);
  ASSERT_EQ(r.motion.num_frames(), s.obs.num_frames());
  EXPECT_TRUE(r.motion.frames.allFinite());
  EXPECT_TRUE(r.coefficients.allFinite());
  EXPECT_EQ(r.failed_frames, 0);
  const Evaluation e = evaluate_motion(s.truth, r.motion);
  EXPECT_LT(e.mpjpe_mm, 10.0) << "mean 3D error, root-aligned";
  double reproj = 0;
  for (const auto& f : r.frames) reproj += f.reprojection_px;
  EXPECT_LT(reproj / r.frames.size(), 3.0) << "px, with 1 px noise";
  EXPECT_LE(r.mean_iterations(), o.max_iterations);
  // The phase advances about one cycle per subject-B period.
  const double cycles = r.phase.back() - r.phase.front();
  EXPECT_NEAR(cycles, (s.obs.num_frames() - 1) / (synthetic_subjects()[1].period * s.obs.fps), 0.15);
  const nlohmann::json j = nlohmann::json::parse(pca_track_report_json(r, o));
  EXPECT_EQ(j["frames"], s.obs.num_frames());
  ASSERT_GT(j["seconds"].get<double>(), 0.0);
  EXPECT_NEAR(j["fps"].get<double>(), s.obs.num_frames() / j["seconds"].get<double>(), 1e-9 * j["fps"].get<double>())
      << "frames per second of the reported tracking time";
  EXPECT_EQ(j["phase"].size(), static_cast<size_t>(s.obs.num_frames()));
}

TEST(PcaTracker, WindowFiveAndRobustLossAndMissingJoints) {
  const MotionPca& model = synthetic_model();
  Scene s = scene(1.0, "thesis9");
  // Knock out a few points: missing joints have no residual.
  for (int t = 20; t < 30; ++t) s.obs.confidence(t, 0) = 0.0;
  s.obs.u(40, 1) += 80;  // one outlier
  PcaTrackerOptions o;
  o.sigma_e = 1.0;
  o.window = 5;
  o.robust = RobustLoss::Huber;
  const PcaTrackResult r = track_pca(model_on_skeleton(model, s.truth.skeleton), s.obs, o);
  EXPECT_EQ(r.failed_frames, 0);
  EXPECT_TRUE(r.motion.frames.allFinite());
  const Evaluation e = evaluate_motion(s.truth, r.motion);
  EXPECT_LT(e.mpjpe_mm, 15.0) << "thesis9 joints, window 5, Huber";
}

TEST(PcaTracker, APersonWhoWalksInIsTrackedFromTheFirstFrameThatSeesThem) {
  // Nobody in the first 7 frames: tracking starts at frame 7, the frames before hold its state.
  const MotionPca& model = synthetic_model();
  Scene s = scene(1.0);
  const int lead = 7, n = s.obs.num_frames();
  s.obs.confidence.topRows(lead).setZero();
  PcaTrackerOptions o;
  o.sigma_e = 1.0;
  const PcaTrackResult r = track_pca(model_on_skeleton(model, s.truth.skeleton), s.obs, o);
  EXPECT_EQ(r.leading_frames, lead);
  ASSERT_EQ(r.motion.num_frames(), n);
  ASSERT_EQ(static_cast<int>(r.frames.size()), n);
  ASSERT_EQ(static_cast<int>(r.phase.size()), n);
  ASSERT_EQ(r.coefficients.rows(), n);
  for (int f = 0; f < lead; ++f) EXPECT_EQ(r.motion.frames.row(f), r.motion.frames.row(lead)) << "frame " << f;
  EvaluationOptions eo;
  eo.first_frame = lead;
  EXPECT_LT(evaluate_motion(s.truth, r.motion, eo).mpjpe_mm, 15.0) << "frames " << lead << ".." << n;
  EXPECT_EQ(nlohmann::json::parse(pca_track_report_json(r, o))["leading_unobserved_frames"], lead);
  s.obs.confidence.setZero();
  s.obs.source = "nobody.json";
  try {
    track_pca(model, s.obs, o);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("nobody.json: no frame"), std::string::npos) << e.what();
  }
}

TEST(PcaTracker, RootTermsComeWithTheModelAndHoldItsLean) {
  // As the GP tracker's (tests/track/test_tracker_run.cpp UprightTermHoldsTheLeanThePriorLearned):
  // one side view, thesis9, 3 px noise, so a lean of the body towards the camera barely changes
  // the image. A model whose up statistics say the pelvis leans 20 degrees about its forward
  // (+Z) axis pulls the track that way; a model without statistics (files learned before)
  // runs no root term.
  const MotionPca& model = synthetic_model();
  const Scene s = scene(3.0, "thesis9");
  const auto learned = parse_root_statistics(model.root_statistics(), "root_up", "model");
  ASSERT_TRUE(learned && learned->directed()) << model.root_statistics();
  auto with_statistics = [&](const std::string& json) {
    MotionPca::Parts p = model.parts();
    p.root_statistics = json;
    return model_on_skeleton(MotionPca(model.layout(), p), s.truth.skeleton);
  };
  nlohmann::json lean = nlohmann::json::parse(model.root_statistics());
  const Eigen::Vector3d leaning = Eigen::AngleAxisd(20.0 * kPi / 180.0, Eigen::Vector3d::UnitZ()) * learned->mean;
  lean["root_up"]["mean"] = {leaning.x(), leaning.y(), leaning.z()};
  ASSERT_TRUE(lean.contains("root_up_given_pose")) << "the model predicts the up vector from the pose";
  lean.erase("root_up_given_pose");  // its mean, not the one mean, would set the lean
  auto mean_up = [&](const Motion& m) {
    const auto g = root_up_statistics({m}, model.up());
    return Eigen::Vector3d(g ? g->mean.normalized() : Eigen::Vector3d::Zero());
  };
  auto angle_deg = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / kPi;
  };
  PcaTrackerOptions o;
  o.sigma_e = 3.0;
  const PcaTrackResult with = track_pca(with_statistics(lean.dump()), s.obs, o);
  const PcaTrackResult without = track_pca(with_statistics("{}"), s.obs, o);
  PcaTrackerOptions off = o;
  off.root_up_weight = off.root_turn_weight = 0;
  const PcaTrackResult switched_off = track_pca(with_statistics(lean.dump()), s.obs, off);
  ASSERT_TRUE(with.motion.frames.allFinite() && without.motion.frames.allFinite());
  EXPECT_TRUE(with.root_up_term && with.root_turn_term);
  EXPECT_FALSE(without.root_up_term || without.root_turn_term) << "a model without statistics";
  EXPECT_FALSE(switched_off.root_up_term || switched_off.root_turn_term) << "weights 0";
  EXPECT_EQ(switched_off.motion.frames, without.motion.frames) << "weights 0 must be the model without statistics";
  const double off_with = angle_deg(mean_up(with.motion), leaning), off_without = angle_deg(mean_up(without.motion), leaning);
  // Hand-measured: 19.7 degrees from the lean without the term, 5.2 with it.
  EXPECT_LT(off_with, off_without - 5.0) << "with the term " << off_with << " deg from the model's lean, without " << off_without;
  const nlohmann::json j = nlohmann::json::parse(pca_track_report_json(with, o));
  EXPECT_EQ(j["root_up_term"], true);
  EXPECT_EQ(j["root_turn_term"], true);
  PcaTrackerOptions bad = o;
  bad.root_up_weight = -1;
  EXPECT_THROW(track_pca(model, s.obs, bad), InvalidArgument);
}

TEST(PcaTracker, SilhouetteAndFlowTermsJoinTheJoints) {
  // Fig. 4.19's setting on the synthetic subject (a body of legs, torso and head): five tracked
  // points (knees, ankles, head) with 2 px noise, the true silhouettes and a textured video of the body. Each image
  // term enters the energy (its cost and points are reported per frame), changes the track,
  // and does not make it worse than the joints alone.
  const MotionPca& model = synthetic_model();
  const Scene s = scene(2.0, "left_knee,right_knee,left_ankle,right_ankle,head");
  const SilhouetteSequence masks = true_masks(s);
  const GreyFrames frames = true_frames(s);
  const MotionPca body = model_on_skeleton(model, s.truth.skeleton);
  PcaTrackerOptions o;
  o.sigma_e = 2.0;
  auto run = [&](bool with_masks, bool with_frames) {
    ImageCues cues;
    if (with_masks) cues.silhouettes = std::span<const SilhouetteSequence>(&masks, 1);
    if (with_frames) cues.frames = std::span<const GreyFrames>(&frames, 1);
    return track_pca(body, s.obs, cues, o);
  };
  const PcaTrackResult joints = run(false, false), sil = run(true, false), flow = run(false, true), both = run(true, true);
  const double e_joints = evaluate_motion(s.truth, joints.motion).mpjpe_mm;
  const double e_sil = evaluate_motion(s.truth, sil.motion).mpjpe_mm;
  const double e_flow = evaluate_motion(s.truth, flow.motion).mpjpe_mm;
  const double e_both = evaluate_motion(s.truth, both.motion).mpjpe_mm;
  std::cout << "pca-motion, 5 points: joints " << e_joints << " mm, + silhouette " << e_sil << ", + flow " << e_flow
            << ", + both " << e_both << "\n";
  for (const PcaTrackResult* r : {&joints, &sil, &flow, &both}) {
    EXPECT_EQ(r->failed_frames, 0);
    EXPECT_TRUE(r->motion.frames.allFinite());
  }
  int sil_frames = 0, flow_frames = 0;
  for (size_t t = 0; t < both.frames.size(); ++t) {
    sil_frames += both.frames[t].silhouette_cost > 0;
    flow_frames += both.frames[t].flow_points > 0;
    EXPECT_EQ(joints.frames[t].silhouette_cost, 0.0) << "frame " << t << ": no masks, no term";
    EXPECT_EQ(joints.frames[t].flow_points, 0) << "frame " << t;
    EXPECT_GT(both.frames[t].joint_cost, 0.0) << "frame " << t;
  }
  EXPECT_GE(sil_frames, static_cast<int>(both.frames.size()) / 2) << "frames whose silhouette term costs something";
  EXPECT_GE(flow_frames, static_cast<int>(both.frames.size()) - 2) << "frames with correspondences (all but the first)";
  EXPECT_EQ(both.frames.front().flow_points, 0) << "frame 0 has no previous frame";
  EXPECT_NE(sil.motion.frames, joints.motion.frames) << "the silhouette term changes the track";
  EXPECT_NE(flow.motion.frames, joints.motion.frames) << "the flow term changes the track";
  EXPECT_LT(e_sil, 1.05 * e_joints + 1.0) << "mm: + silhouette vs joints only";
  EXPECT_LT(e_flow, 1.05 * e_joints + 1.0) << "mm: + flow vs joints only";
  EXPECT_LT(e_both, 1.05 * e_joints + 1.0) << "mm: + both vs joints only";
  const nlohmann::json j = nlohmann::json::parse(pca_track_report_json(both, o));
  EXPECT_GT(j["cost_terms_per_frame"]["silhouette"].get<double>(), 0.0);
  EXPECT_GT(j["cost_terms_per_frame"]["flow"].get<double>(), 0.0);
  EXPECT_EQ(j["flow_points"].size(), both.frames.size());
  // sigma_s automatic: the first pass at 20 mm, the final one at the RMS of its residuals (the
  // true masks: under 20 mm); a given sigma_s is kept.
  EXPECT_DOUBLE_EQ(both.silhouette_sigma_first_mm, 20.0);
  EXPECT_LT(both.silhouette_sigma_mm, 20.0) << "mm, true masks: explained better than the first guess";
  EXPECT_GE(both.silhouette_sigma_mm, o.silhouette_sigma_min_mm);
  EXPECT_TRUE(j["silhouette_sigma_automatic"].get<bool>());
  EXPECT_DOUBLE_EQ(j["silhouette_sigma_mm"].get<double>(), both.silhouette_sigma_mm);
  EXPECT_GT(j["silhouette_rms_mm"].get<double>(), 0.0);
  PcaTrackerOptions fixed = o;
  fixed.silhouette_sigma_mm = 12.0;
  ImageCues mask_cues;
  mask_cues.silhouettes = std::span<const SilhouetteSequence>(&masks, 1);
  const PcaTrackResult given = track_pca(body, s.obs, mask_cues, fixed);
  EXPECT_DOUBLE_EQ(given.silhouette_sigma_mm, 12.0);
  EXPECT_DOUBLE_EQ(given.silhouette_sigma_first_mm, 12.0);
  EXPECT_EQ(joints.silhouette_sigma_mm, 0.0) << "no masks";
  // Bad input names the source: a second view, masks of another size, too few frames.
  const SilhouetteSequence two[2] = {masks, masks};
  ImageCues bad;
  bad.silhouettes = two;
  EXPECT_THROW(track_pca(body, s.obs, bad, o), InvalidArgument) << "one view";
  SilhouetteSequence small = masks;
  small.frames[0].width = 10;
  small.frames[0].height = 10;
  small.frames[0].pixels.assign(100, 255);
  ImageCues wrong;
  wrong.silhouettes = std::span<const SilhouetteSequence>(&small, 1);
  try {
    track_pca(body, s.obs, wrong, o);
    ADD_FAILURE() << "a mask of another size than the camera's";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("synthetic subject B"), std::string::npos) << e.what();
  }
  GreyFrames short_video = frames;
  short_video.frames.resize(3);
  ImageCues few;
  few.frames = std::span<const GreyFrames>(&short_video, 1);
  EXPECT_THROW(track_pca(body, s.obs, few, o), InvalidArgument) << "fewer video frames than observation frames";
  PcaTrackerOptions bad_options = o;
  bad_options.flow_window_px = 4;
  EXPECT_THROW(track_pca(body, s.obs, ImageCues{}, bad_options), InvalidArgument) << "an even LK window";
}

TEST(PcaTracker, KeyPosturePhaseInitialisation) {
  const MotionPca& model = synthetic_model();
  const Scene s = scene(1.0);
  PcaTrackerOptions o;
  o.sigma_e = 1.0;
  o.phase.method = PhaseInitMethod::KeyPostures;
  const PcaTrackResult r = track_pca(model_on_skeleton(model, s.truth.skeleton), s.obs, o);
  EXPECT_EQ(r.failed_frames, 0);
  EXPECT_LT(evaluate_motion(s.truth, r.motion).mpjpe_mm, 10.0);
  // The chosen initial phases pass through a legs-together phase at the first detected key.
  const double period = synthetic_subjects()[1].period * s.obs.fps;
  const double key = legs_together_frames(s.obs, period).front();
  const double mu = r.initial_phase[static_cast<size_t>(std::lround(key))];
  const double frac = mu - std::floor(mu);
  const auto& together = model.legs_together_phases();
  EXPECT_LT(std::min(std::abs(frac - together[0]), std::abs(frac - together[1])), 0.03);
}

TEST(PcaTracker, SequenceFitRecognisesTheSubject) {
  const MotionPca& model = synthetic_model();
  const Scene s = scene(1.0);
  PcaTrackerOptions o;
  o.sigma_e = 1.0;
  const SequenceFit fit = fit_sequence(model_on_skeleton(model, s.truth.skeleton), s.obs, o);
  ASSERT_EQ(fit.coefficients.size(), model.dims());
  EXPECT_TRUE(fit.coefficients.allFinite());
  // Nearest training class mean by d_m (eq. 4.18) is subject B.
  std::map<std::string, std::pair<Eigen::VectorXd, int>> sums;
  for (size_t i = 0; i < model.training_info().size(); ++i) {
    auto& e = sums[model.training_info()[i].label];
    if (e.second == 0) e.first = Eigen::VectorXd::Zero(model.dims());
    e.first += model.training_coefficients().row(static_cast<Eigen::Index>(i)).transpose();
    ++e.second;
  }
  std::string best;
  double best_d = 1e300;
  for (const auto& [label, e] : sums) {
    const double dist = model.distance(fit.coefficients, e.first / e.second);
    if (dist < best_d) best_d = dist, best = label;
  }
  EXPECT_EQ(best, "B");
  const Evaluation mean_only = evaluate_motion(s.truth, fit.mean_track.motion);
  const Evaluation global = evaluate_motion(s.truth, fit.track.motion);
  EXPECT_LT(global.mpjpe_mm, mean_only.mpjpe_mm) << "the fitted style explains the walk better than the mean";
}

TEST(PcaTracker, RejectsBadOptionsAndForeignJoints) {
  const MotionPca& model = synthetic_model();
  const Scene s = scene(0.0);
  PcaTrackerOptions o;
  o.window = 0;
  EXPECT_THROW(track_pca(model, s.obs, o), InvalidArgument);
  o = {};
  o.initial_coefficients = Eigen::VectorXd::Zero(model.dims() + 2);
  EXPECT_THROW(track_pca(model, s.obs, o), InvalidArgument);
  ObservationSequence none = s.obs;
  none.joint_set = "common";
  none.joint_names.assign(none.joint_names.size(), "left_eye");
  EXPECT_THROW(track_pca(model, none, {}), InvalidArgument);
}

}  // namespace
}  // namespace priortrack::pca
