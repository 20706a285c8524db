// Several calibrated cameras: the linear triangulation baseline (track/triangulation.h) and the
// multi-view tracker (track/tracker.h, track(prior, views, ...)). Cameras are placed by hand
// around the scene; points and motions are projected exactly, then noise is added where stated.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "priortrack/body/joint_sets.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/core/error.h"
#include "priortrack/io/convert.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/motion/resample.h"
#include "priortrack/track/evaluation.h"
#include "priortrack/track/synth.h"
#include "priortrack/track/tracker.h"
#include "priortrack/track/triangulation.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

/// A camera at `eye` looking at `target` (world up +Y), focal `f` px, 640 x 480.
PinholeCamera look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, double f = 800.0) {
  PinholeCamera c;
  c.fx = c.fy = f;
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitY()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  c.camera_R_world.row(0) = x.transpose();
  c.camera_R_world.row(1) = y.transpose();
  c.camera_R_world.row(2) = z.transpose();
  c.camera_t_world = -c.camera_R_world * eye;
  return c;
}

/// Cameras on a circle of radius r around `centre`, at 1.5 m height, `n` of them evenly spread.
std::vector<PinholeCamera> ring(const Eigen::Vector3d& centre, double r, int n, double f = 800.0) {
  std::vector<PinholeCamera> out;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n + 0.3;
    out.push_back(look_at(centre + Eigen::Vector3d(r * std::cos(a), 1500.0 - centre.y(), r * std::sin(a)), centre, f));
  }
  return out;
}

/// One-frame views of world points (columns), named by common keypoints in order.
std::vector<ObservationSequence> views_of(const Eigen::Matrix3Xd& points, const std::vector<PinholeCamera>& cams) {
  std::vector<ObservationSequence> views;
  for (size_t v = 0; v < cams.size(); ++v) {
    ObservationSequence o;
    o.camera = cams[v];
    o.fps = 30;
    o.source = "view" + std::to_string(v) + ".json";
    for (Eigen::Index k = 0; k < points.cols(); ++k) o.joint_names.emplace_back(keypoint_name(all_keypoints()[static_cast<size_t>(k)]));
    o.u.resize(1, points.cols());
    o.v.resize(1, points.cols());
    o.confidence = Eigen::MatrixXd::Ones(1, points.cols());
    for (Eigen::Index k = 0; k < points.cols(); ++k) {
      const Eigen::Vector2d px = cams[v].project(points.col(k));
      o.u(0, k) = px.x();
      o.v(0, k) = px.y();
    }
    views.push_back(std::move(o));
  }
  return views;
}

TEST(Triangulation, ExactViewsGiveThePointsBack) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> spread(-800.0, 800.0);
  Eigen::Matrix3Xd points(3, 12);
  for (Eigen::Index k = 0; k < points.cols(); ++k) points.col(k) = Eigen::Vector3d(spread(rng), 1000 + spread(rng), spread(rng));
  const auto cams = ring(Eigen::Vector3d(0, 1000, 0), 5000, 4);
  const Triangulation t = triangulate(views_of(points, cams));
  ASSERT_EQ(t.num_frames(), 1);
  ASSERT_EQ(t.names.size(), 12u);
  EXPECT_DOUBLE_EQ(t.coverage(), 1.0);
  for (Eigen::Index k = 0; k < points.cols(); ++k) {
    EXPECT_LT((t.points[0].col(k) - points.col(k)).norm(), 1e-6) << "point " << k << " (" << t.names[static_cast<size_t>(k)] << ")";
    EXPECT_EQ(t.inlier_views(0, k), 4) << "point " << k;
  }
  for (size_t v = 0; v < cams.size(); ++v) EXPECT_LT(t.view_reprojection_px[v], 1e-6) << "view " << v;
}

TEST(Triangulation, RansacRejectsAWrongView) {
  Eigen::Matrix3Xd points(3, 5);
  points << 0, 300, -300, 100, -50,  //
      900, 1200, 1500, 400, 100,     //
      0, 100, -200, 50, 300;
  const auto cams = ring(Eigen::Vector3d(0, 1000, 0), 5000, 4);
  auto views = views_of(points, cams);
  views[2].u(0, 1) += 150.0;  // a detection on the wrong person in view 2
  views[2].v(0, 1) -= 90.0;
  const Triangulation robust = triangulate(views);
  EXPECT_LT((robust.points[0].col(1) - points.col(1)).norm(), 1e-6) << "RANSAC keeps the three views that agree";
  EXPECT_EQ(robust.inlier_views(0, 1), 3);
  TriangulationOptions plain;
  plain.ransac = false;
  const Triangulation naive = triangulate(views, plain);
  EXPECT_GT((naive.points[0].col(1) - points.col(1)).norm(), 10.0) << "one DLT over every view is pulled off";
  // Confidence 0 is missing: with a single view left the point cannot be had.
  views[0].confidence(0, 3) = views[1].confidence(0, 3) = views[2].confidence(0, 3) = 0.0;
  const Triangulation one = triangulate(views);
  EXPECT_FALSE(one.points[0].col(3).allFinite()) << "a point seen by one view is missing";
}

TEST(Triangulation, NoisyViewsAreAveraged) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  Eigen::Matrix3Xd points(3, 10);
  for (Eigen::Index k = 0; k < points.cols(); ++k) points.col(k) = Eigen::Vector3d(40.0 * k - 200, 200.0 + 120.0 * k, 30.0 * k);
  const auto cams = ring(Eigen::Vector3d(0, 1000, 0), 4000, 6);
  auto views = views_of(points, cams);
  for (auto& v : views)
    for (Eigen::Index k = 0; k < points.cols(); ++k) v.u(0, k) += noise(rng), v.v(0, k) += noise(rng);
  const Triangulation t = triangulate(views);
  double err = 0;
  for (Eigen::Index k = 0; k < points.cols(); ++k) err += (t.points[0].col(k) - points.col(k)).norm() / points.cols();
  // 1 px at 4 m with f = 800 is 5 mm per view; six views average it down.
  EXPECT_LT(err, 5.0) << "mean error of 6 views with 1 px noise";
  EXPECT_GT(err, 0.1) << "the noise is really there";
}

TEST(Triangulation, ViewsThatDoNotFitAreRefusedWithTheirNames) {
  Eigen::Matrix3Xd points = Eigen::Matrix3Xd::Zero(3, 3);
  points.row(1).setConstant(1000);
  points(0, 1) = 200;
  points(2, 2) = 200;
  const auto cams = ring(Eigen::Vector3d(0, 1000, 0), 4000, 2);
  auto views = views_of(points, cams);
  try {
    triangulate(std::span<const ObservationSequence>(views.data(), 1));
    ADD_FAILURE() << "one view accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("at least 2 views"), std::string::npos) << e.what();
  }
  views[1].fps = 25;
  try {
    triangulate(views);
    ADD_FAILURE() << "different rates accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("view1.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("frame rate"), std::string::npos) << e.what();
  }
  views[1].fps = 30;
  views[1].u.conservativeResize(2, Eigen::NoChange);
  views[1].v.conservativeResize(2, Eigen::NoChange);
  views[1].confidence.conservativeResize(2, Eigen::NoChange);
  views[1].u.row(1) = views[1].u.row(0);
  views[1].v.row(1) = views[1].v.row(0);
  views[1].confidence.row(1) = views[1].confidence.row(0);
  try {
    triangulate(views);
    ADD_FAILURE() << "different frame counts accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("same frames"), std::string::npos) << e.what();
  }
}

// ---- the multi-view tracker --------------------------------------------------------------------

struct Walk {
  Motion truth;                        ///< 07_09 at 15 Hz, its own global motion
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  bool ok = false;
};

const Walk& walk() {
  static const Walk w = [] {
    Walk w;
    const auto file = testing::data_file("cmu/07/07_09.amc");
    if (!file) return w;
    w.truth = canonicalize_root(subsample_motion(load_motion(file->string()), 8));
    const Kinematics fk(w.truth.skeleton);
    for (int f = 0; f < w.truth.num_frames(); ++f) w.centre += fk.positions(w.truth.frame(f)).col(0) / w.truth.num_frames();
    w.ok = true;
    return w;
  }();
  return w;
}

/// One view per entry of `noise_px` (its Gaussian noise, px per coordinate), on a ring.
std::vector<ObservationSequence> walk_views(const Walk& w, const std::vector<double>& noise_px,
                                           const std::string& joints = "all") {
  std::vector<ObservationSequence> views;
  int i = 0;
  for (const PinholeCamera& c : ring(w.centre, 6000, static_cast<int>(noise_px.size()), 600)) {
    SynthOptions so;
    so.joints = joints;  // by default every common keypoint: with the `none` prior an unobserved limb is free
    so.noise_px = noise_px[static_cast<size_t>(i)];
    so.camera = c;
    so.camera->width = 4000;  // nothing leaves the image: this test is about the views, not the border
    so.camera->height = 4000;
    so.camera->cx = 2000;
    so.camera->cy = 2000;
    so.seed = 20 + static_cast<std::uint64_t>(i++);
    views.push_back(synthesize_observations(w.truth, so));
  }
  return views;
}

std::vector<ObservationSequence> walk_views(const Walk& w, int n, double noise_px) {
  return walk_views(w, std::vector<double>(static_cast<size_t>(n), noise_px));
}

TEST(MultiViewTracking, ThreeViewsPinTheBodyInTheWorld) {
  const Walk& w = walk();
  if (!w.ok) GTEST_SKIP() << "bundled mocap cmu/07 not found: set PRIORTRACK_DATA to the folder holding cmu/";
  const auto views = walk_views(w, 3, 1.0);
  const TrackingPrior none = make_none_prior(w.truth.skeleton, w.truth.frame(0));
  TrackerOptions o;
  o.sigma_e = 1.0;
  o.estimate_proportions = false;
  const TrackResult mono = track(none, views.front(), o);
  const TrackResult multi = track(none, views, o);
  EXPECT_EQ(multi.views, 3);
  ASSERT_TRUE(multi.motion.frames.allFinite());
  const Evaluation em = evaluate_motion(w.truth, mono.motion), ev = evaluate_motion(w.truth, multi.motion);
  // One view leaves depth to the limits and smoothness terms; three views triangulate it.
  EXPECT_LT(ev.world_mpjpe_mm, 20.0) << "three views, world frame (mono: " << em.world_mpjpe_mm << " mm)";
  EXPECT_LT(ev.world_mpjpe_mm, 0.5 * em.world_mpjpe_mm) << "three views against one";
  EXPECT_LT(ev.mpjpe_mm, 20.0) << "three views, root aligned (mono: " << em.mpjpe_mm << " mm)";
  // The report says how many views were used.
  EXPECT_NE(track_report_json(multi, none, o).find("\"views\": 3"), std::string::npos);
}

TEST(MultiViewTracking, DefaultsWorkWithSeveralViews) {
  const Walk& w = walk();
  if (!w.ok) GTEST_SKIP() << "bundled mocap cmu/07 not found: set PRIORTRACK_DATA to the folder holding cmu/";
  const auto views = walk_views(w, 2, 1.0);
  const TrackingPrior none = make_none_prior(w.truth.skeleton, w.truth.frame(0));
  const TrackResult r = track(none, views, TrackerOptions{});  // automatic sigma_e, proportions
  ASSERT_TRUE(r.motion.frames.allFinite());
  EXPECT_EQ(r.passes, 2);
  EXPECT_GE(r.sigma_e, 0.5);
  EXPECT_LT(r.sigma_e, 4.0) << "1 px noise in both views";
  EXPECT_NEAR(r.proportions.scale, 1.0, 0.1) << "the true body";
  // 1 px at 6 m with f = 600 px is 10 mm per view and coordinate.
  TrackerOptions known;
  known.sigma_e = 1.0;
  known.estimate_proportions = false;
  const double with_defaults = evaluate_motion(w.truth, r.motion).world_mpjpe_mm;
  const double with_truth_settings = evaluate_motion(w.truth, track(none, views, known).motion).world_mpjpe_mm;
  EXPECT_LT(with_defaults, 30.0) << "two views, 1 px, defaults";
  EXPECT_LT(with_defaults, 1.3 * with_truth_settings) << "defaults against the true sigma_e and proportions";
}

TEST(MultiViewTracking, EachViewGetsItsOwnNoise) {
  // Two cameras, one sharp and one four times noisier: the automatic sigma_e is estimated per
  // view (each camera's own noise model), in the report as sigma_e_per_view, and weighting each
  // view by its own noise tracks at least as well as one sigma for both.
  const Walk& w = walk();
  if (!w.ok) GTEST_SKIP() << "bundled mocap cmu/07 not found: set PRIORTRACK_DATA to the folder holding cmu/";
  const std::vector<double> truth = {1.0, 4.0};
  const auto views = walk_views(w, truth);
  const TrackingPrior none = make_none_prior(w.truth.skeleton, w.truth.frame(0));
  const TrackerOptions defaults;
  const TrackResult r = track(none, views, defaults);
  ASSERT_TRUE(r.motion.frames.allFinite());
  ASSERT_EQ(r.sigma_e_per_view.size(), 2u);
  ASSERT_EQ(r.sigma_e_first_per_view.size(), 2u);
  for (size_t v = 0; v < truth.size(); ++v) {
    // The residuals of a fit differ from the noise (the fit takes up part of it, most in the
    // view that weighs most; the body model's error adds to it): within a factor 1.8 either way.
    EXPECT_GT(r.sigma_e_per_view[v], truth[v] / 1.8) << "view " << v << ": true " << truth[v] << " px";
    EXPECT_LT(r.sigma_e_per_view[v], truth[v] * 1.8) << "view " << v << ": true " << truth[v] << " px";
  }
  EXPECT_GT(r.sigma_e_per_view[1], 2.0 * r.sigma_e_per_view[0])
      << "the 4 px view against the 1 px view (found " << r.sigma_e_per_view[0] << ", " << r.sigma_e_per_view[1] << " px)";
  // Pass 1 cannot tell the two apart: the track noise is pooled over the views, and a two-view
  // triangulation leaves one residual per point, shared by both views.
  EXPECT_NEAR(r.sigma_e_first_per_view[0], r.sigma_e_first_per_view[1], 1e-9) << "pass 1, two views";
  EXPECT_DOUBLE_EQ(r.sigma_e, 0.5 * (r.sigma_e_per_view[0] + r.sigma_e_per_view[1])) << "sigma_e: the views' mean";
  const std::string report = track_report_json(r, none, defaults);
  EXPECT_NE(report.find("\"sigma_e_per_view\""), std::string::npos) << report.substr(0, 400);
  // One sigma for both views (the estimate's mean, as before per-view sigmas) against each its own.
  TrackerOptions pooled = defaults;
  pooled.sigma_e_per_view = {r.sigma_e, r.sigma_e};
  const double e_own = evaluate_motion(w.truth, r.motion).world_mpjpe_mm;
  const double e_pooled = evaluate_motion(w.truth, track(none, views, pooled).motion).world_mpjpe_mm;
  EXPECT_LT(e_own, e_pooled) << "per-view sigma " << e_own << " mm, one sigma for both " << e_pooled << " mm";
  // Fixed per-view sigmas are used as given; a wrong count is refused naming both counts.
  TrackerOptions fixed;
  fixed.sigma_e_per_view = truth;
  fixed.estimate_proportions = false;
  const TrackResult f = track(none, views, fixed);
  EXPECT_EQ(f.sigma_e_per_view, truth);
  fixed.sigma_e_per_view = {1.0};
  try {
    track(none, views, fixed);
    ADD_FAILURE() << "one sigma_e_per_view entry for two views accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("(2), found 1"), std::string::npos) << e.what();
  }
  fixed.sigma_e_per_view = {1.0, -2.0};
  std::string why;
  EXPECT_FALSE(fixed.IsValid(&why));
  EXPECT_NE(why.find("sigma_e_per_view[1]"), std::string::npos) << why;
}

TEST(MultiViewTracking, KeypointOffsetsOfTheDetectorAreLearned) {
  // The "detector" sees hips 40 mm above and 20 mm outside the mocap hip centres, and shoulders
  // 30 mm low: the observed body is the skeleton with those joints moved. Tracked on the
  // unmodified skeleton, three views pin the keypoints in 3D and the offsets are recovered.
  const Walk& w = walk();
  if (!w.ok) GTEST_SKIP() << "bundled mocap cmu/07 not found: set PRIORTRACK_DATA to the folder holding cmu/";
  Motion observed = w.truth;
  const SkeletonKeypoints kp = resolve_keypoints(observed.skeleton);
  ASSERT_TRUE(kp.has(Keypoint::LeftHip) && kp.has(Keypoint::RightHip) && kp.has(Keypoint::LeftShoulder));
  const int lhip = kp[Keypoint::LeftHip], rhip = kp[Keypoint::RightHip], lsh = kp[Keypoint::LeftShoulder];
  const Eigen::Vector3d up(0, 40, 0);
  // Outward: along the hip's own rest offset, horizontally.
  auto outward = [&](int j) {
    Eigen::Vector3d o = observed.skeleton.joint(j).offset;
    o.y() = 0;
    return Eigen::Vector3d(20.0 * o.normalized());
  };
  const Eigen::Vector3d dl = up + outward(lhip), dr = up + outward(rhip), ds(0, -30, 0);
  observed.skeleton.mutable_joint(lhip).offset += dl;
  observed.skeleton.mutable_joint(rhip).offset += dr;
  observed.skeleton.mutable_joint(lsh).offset += ds;
  Walk seen = w;
  seen.truth = observed;
  const auto views = walk_views(seen, 3, 0.5);
  const TrackingPrior none = make_none_prior(w.truth.skeleton, w.truth.frame(0));
  TrackerOptions on, off;
  on.keypoint_offsets = 1;
  off.keypoint_offsets = 0;
  const TrackResult with = track(none, views, on), without = track(none, views, off);
  ASSERT_TRUE(with.motion.frames.allFinite());
  std::map<std::string, Eigen::Vector3d> found(with.keypoint_offsets.begin(), with.keypoint_offsets.end());
  ASSERT_TRUE(found.count(w.truth.skeleton.joint(lhip).name)) << "the left hip's joint is corrected";
  // A shift common to every corrected joint is a shift of the root (the pelvis is not
  // observed), so what the views determine is the difference between the joints: the hips' width.
  const Eigen::Vector3d hips_found = found[w.truth.skeleton.joint(lhip).name] - found[w.truth.skeleton.joint(rhip).name];
  EXPECT_LT((hips_found - (dl - dr)).norm(), 10.0) << "left minus right hip offset found " << hips_found.transpose()
                                                    << ", true " << (dl - dr).transpose();
  // Against the observed keypoints (what a triangulation of the detector would give).
  const double e_with = evaluate_motion(observed, with.motion).world_mpjpe_mm;
  const double e_without = evaluate_motion(observed, without.motion).world_mpjpe_mm;
  auto sigmas = [](const TrackResult& r) {
    std::string s;
    for (double x : r.sigma_e_per_view) s += " " + std::to_string(x);
    return s;
  };
  EXPECT_LT(e_with, e_without) << "offsets on " << e_with << " mm (sigma_e per view" << sigmas(with) << " px), off "
                               << e_without << " mm (" << sigmas(without) << " px)";
  const double r_with = evaluate_motion(observed, with.motion).mpjpe_mm;
  const double r_without = evaluate_motion(observed, without.motion).mpjpe_mm;
  EXPECT_LT(r_with, 0.7 * r_without) << "root aligned: offsets on " << r_with << " mm, off " << r_without << " mm";
  EXPECT_EQ(TrackerOptions{}.keypoint_offsets, -1) << "default: only with several views";
}

TEST(MultiViewTracking, AutomaticKeypointOffsetsNeedBothHipsAndBothShoulders) {
  // The nine thesis points (no hips, one shoulder) leave the chest, head and shoulder offsets
  // free to trade against the torso's length and the global scale: by default (-1) the offsets
  // are then not estimated, although two views are given; with every keypoint they are.
  const Walk& w = walk();
  if (!w.ok) GTEST_SKIP() << "bundled mocap cmu/07 not found: set PRIORTRACK_DATA to the folder holding cmu/";
  const TrackingPrior none = make_none_prior(w.truth.skeleton, w.truth.frame(0));
  const TrackerOptions defaults;
  const TrackResult sparse = track(none, walk_views(w, {1.0, 1.0}, "thesis9"), defaults);
  ASSERT_TRUE(sparse.motion.frames.allFinite());
  EXPECT_TRUE(sparse.keypoint_offsets.empty()) << "thesis9, two views: " << sparse.keypoint_offsets.size() << " offsets estimated";
  const TrackResult full = track(none, walk_views(w, {1.0, 1.0}), defaults);
  EXPECT_FALSE(full.keypoint_offsets.empty()) << "every keypoint, two views: no offset estimated";
  TrackerOptions forced = defaults;
  forced.keypoint_offsets = 1;
  EXPECT_FALSE(track(none, walk_views(w, {1.0, 1.0}, "thesis9"), forced).keypoint_offsets.empty()) << "forced on";
}

TEST(MultiViewTracking, ViewsThatDoNotFitAreRefused) {
  const Walk& w = walk();
  if (!w.ok) GTEST_SKIP() << "bundled mocap cmu/07 not found: set PRIORTRACK_DATA to the folder holding cmu/";
  auto views = walk_views(w, 2, 0.0);
  views[1].source = "side.json";
  views[1].fps *= 2;
  const TrackingPrior none = make_none_prior(w.truth.skeleton, w.truth.frame(0));
  try {
    track(none, views, TrackerOptions{});
    ADD_FAILURE() << "views at different rates accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("side.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace priortrack
