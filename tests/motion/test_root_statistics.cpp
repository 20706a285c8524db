// Root statistics (motion/root_statistics.h): the displacement in the root's own frame
// is the same whichever way the walker faces in the world; a walker is directed, a body
// standing still is not; the JSON form round-trips and malformed forms name the file.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>

#include <nlohmann/json.hpp>

#include "priortrack/body/kinematics.h"
#include "priortrack/core/error.h"
#include "priortrack/motion/root_statistics.h"
#include "motion_test_data.h"

namespace priortrack {
namespace {

// The shared walker at `speed` mm per frame along `heading`, without vertical bob and with an
// orientation wobble of 0.02 rad.
Motion walker(int frames, double heading, double speed, unsigned seed) {
  testing::WalkerOptions o;
  o.heading = heading;
  o.speed = speed;
  o.wobble = 0.02;
  o.bob = 0.0;
  o.seed = seed;
  return testing::walker_motion(frames, o);
}

TEST(RootVelocity, AWalkMovesForwardInItsOwnFrameWhicheverWayItFaces) {
  for (double heading : {0.0, 1.0, -2.5}) {
    const auto s = root_velocity_statistics({walker(60, heading, 40.0, 3)});
    ASSERT_TRUE(s) << "heading " << heading;
    EXPECT_EQ(s->samples, 59);
    // Forward is the root's +Z (the heading rotates +Z to the direction of travel); the
    // wobble of 0.02 rad tilts it by about 1 mm per frame.
    EXPECT_NEAR(s->mean.z(), 40.0, 0.5) << "heading " << heading;
    EXPECT_NEAR(s->mean.x(), 0.0, 1.0) << "heading " << heading;
    EXPECT_NEAR(s->mean.y(), 0.0, 1.0) << "heading " << heading;
    EXPECT_TRUE(s->directed()) << "heading " << heading;
  }
}

TEST(RootVelocity, UpIsSeenNearTheRootsVerticalWhateverTheHeading) {
  for (double heading : {0.0, 2.0}) {
    const auto g = root_up_statistics({walker(60, heading, 40.0, 4)}, Eigen::Vector3d(0, 3, 0));
    ASSERT_TRUE(g) << "heading " << heading;
    EXPECT_EQ(g->samples, 60);
    EXPECT_NEAR(g->mean.y(), 1.0, 1e-3) << "heading " << heading << ": wobble of 0.02 rad";
    EXPECT_LT(std::sqrt(g->covariance.trace()), 0.05) << "heading " << heading;
    EXPECT_TRUE(g->directed());
  }
  EXPECT_THROW(root_up_statistics({walker(5, 0.0, 1.0, 1)}, Eigen::Vector3d::Zero()), InvalidArgument) << "zero up";
  const auto members = root_statistics_members({walker(20, 0.0, 40.0, 2)}, Eigen::Vector3d::UnitY());
  ASSERT_EQ(members.size(), 3u);
  EXPECT_EQ(members[0].first, "root_velocity");
  EXPECT_EQ(members[1].first, "root_up");
  EXPECT_EQ(members[2].first, "root_turn");
}

TEST(RootVelocity, TurnIsTheRootsAngularVelocity) {
  // A walker turning at 0.05 rad per frame about the vertical (its heading grows linearly).
  Motion m = walker(40, 0.0, 30.0, 6);
  for (int f = 0; f < m.num_frames(); ++f) m.frames(f, 4) += 0.05 * f;
  const auto w = root_turn_statistics({m});
  ASSERT_TRUE(w);
  EXPECT_EQ(w->samples, 39);
  EXPECT_NEAR(w->mean.y(), 0.05, 5e-3) << "about the root's own vertical";
  EXPECT_NEAR(w->mean.x(), 0.0, 5e-3);
  EXPECT_NEAR(w->mean.z(), 0.0, 5e-3);
  // The wobble (0.02 rad per frame, independent) gives a spread of about 0.03 rad per frame.
  EXPECT_GT(std::sqrt(w->covariance(0, 0)), 0.01);
  EXPECT_LT(std::sqrt(w->covariance(0, 0)), 0.06);
  EXPECT_FALSE(root_turn_statistics({walker(1, 0.0, 1.0, 1)})) << "one frame, no pair";
}

TEST(RootVelocity, StandingStillHasNoDirection) {
  const auto s = root_velocity_statistics({walker(40, 0.3, 0.0, 5)});
  ASSERT_TRUE(s);
  EXPECT_LT(s->mean.norm(), 1e-9);
  EXPECT_FALSE(s->directed());
}

TEST(RootVelocity, NoTranslationOrTooFewFramesGiveNothing) {
  Motion m = walker(1, 0.0, 40.0, 1);
  EXPECT_FALSE(root_velocity_statistics({m})) << "one frame, no pair";
  EXPECT_FALSE(root_velocity_statistics({})) << "no motion";
  Motion fixed;
  Joint root;
  root.name = "hips";
  root.channels = {Channel::Yrotation};
  fixed.skeleton.add_joint(root);
  fixed.frames = FrameMatrix::Zero(10, 1);
  EXPECT_FALSE(root_velocity_statistics({fixed})) << "a root without translation channels";
}

TEST(RootVelocity, JsonRoundTripsAndMalformedFormsNameTheSource) {
  const auto s = root_velocity_statistics({walker(50, 0.7, 30.0, 9)});
  ASSERT_TRUE(s);
  const std::string extra = std::string("{\"model\": \"bgpdm\", \"root_velocity\": ") + root_statistics_json(*s) + "}";
  const auto back = parse_root_statistics(extra, "root_velocity", "walk.model");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->samples, s->samples);
  EXPECT_LT((back->mean - s->mean).norm(), 1e-12);
  EXPECT_LT((back->covariance - s->covariance).norm(), 1e-12);
  EXPECT_FALSE(parse_root_statistics("{\"model\": \"bgpdm\"}", "root_velocity", "old.model")) << "files learned before the statistics";
  for (const char* bad : {"{\"root_velocity\": {\"mean\": [1, 2], \"covariance\": [[1,0,0],[0,1,0],[0,0,1]], \"samples\": 5}}",
                          "{\"root_velocity\": {\"mean\": [1, 2, \"x\"], \"covariance\": [[1,0,0],[0,1,0],[0,0,1]], \"samples\": 5}}",
                          "{\"root_velocity\": {\"mean\": [1, 2, 3], \"covariance\": [[1,0,0],[0,1,0]], \"samples\": 5}}",
                          "{\"root_velocity\": {\"mean\": [1, 2, 3], \"covariance\": [[1,0,0],[0,1,0],[0,0,1]], \"samples\": 1}}",
                          "{\"root_velocity\": 7}"}) {
    try {
      parse_root_statistics(bad, "root_velocity", "broken.model");
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find("broken.model"), std::string::npos) << e.what();
    }
  }
}

TEST(RootUpGivenPose, ThePelvisSwayThePoseExplainsIsPredicted) {
  // The walker's pelvis rolls with its leg (roll = 0.15 x the leg angle) and pitches with noise
  // the pose does not carry: the regression on the pose predicts the roll, so its residual
  // spread is a small part of the up vector's whole spread, and the one mean does not move.
  testing::WalkerOptions o;
  o.wobble = 0.0;
  o.bob = 0.0;
  Motion m = testing::walker_motion(240, o);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.005);
  Eigen::MatrixXd poses(m.num_frames(), 2);
  for (int f = 0; f < m.num_frames(); ++f) {
    m.frames(f, 3) = 0.15 * m.frames(f, 6);  // Z roll
    m.frames(f, 5) = noise(rng);             // X pitch: not in the pose
    poses(f, 0) = m.frames(f, 6);            // the leg angle
    poses(f, 1) = std::cos(0.05 * f);        // a pose entry unrelated to the sway
  }
  const Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  const auto model = root_up_given_pose({m}, poses, up);
  const auto one = root_up_statistics({m}, up);
  ASSERT_TRUE(model && one);
  EXPECT_EQ(model->samples, m.num_frames());
  EXPECT_EQ(model->components, 2) << "at most the pose size";
  EXPECT_LT(model->residual_covariance.trace(), 0.05 * one->covariance.trace())
      << "residual " << model->residual_covariance.trace() << " of " << one->covariance.trace();
  EXPECT_LT((model->mean - one->mean).norm(), 1e-12) << "at the mean pose: the one mean";
  // Frame by frame the predicted up is the frame's own within the unexplained pitch noise.
  Kinematics kin(m.skeleton);
  std::vector<Eigen::Isometry3d> frames;
  double worst = 0;
  for (int f = 0; f < m.num_frames(); ++f) {
    kin.forward(m.frames.row(f).transpose(), &frames);
    const Eigen::Vector3d g = frames[0].linear().transpose() * up;
    worst = std::max(worst, (model->at(poses.row(f).transpose()).mean - g).norm());
  }
  EXPECT_LT(worst, 0.02) << "the worst frame's predicted up vector";
  EXPECT_THROW(model->at(Eigen::VectorXd::Zero(3)), InvalidArgument) << "a pose of another size";
  // A pose far outside the training set shifts the mean by at most max_sd training sds.
  EXPECT_LT((model->covariance - one->covariance).norm(), 1e-12);
  const Eigen::VectorXd far = model->pose_mean + Eigen::Vector2d(40.0, 0.0);
  const Eigen::Matrix3d floored = model->covariance + 1e-4 * Eigen::Matrix3d::Identity();
  for (const double max_sd : {1.0, 2.0}) {
    const Eigen::Vector3d shift = model->at(far, max_sd).mean - model->mean;
    EXPECT_NEAR(std::sqrt(shift.dot(floored.ldlt().solve(shift))), max_sd, 1e-9) << "max_sd " << max_sd;
  }
  const Eigen::Vector3d unbounded = model->at(far, 0.0).mean - model->mean;
  EXPECT_GT(std::sqrt(unbounded.dot(floored.ldlt().solve(unbounded))), 10.0) << "max_sd 0: the regression as it is";
  // Rows that are not the motions' frames, or too few of them, give nothing.
  EXPECT_FALSE(root_up_given_pose({m}, poses.topRows(100), up));
  EXPECT_FALSE(root_up_given_pose({testing::walker_motion(4, o)}, poses.topRows(4), up));
  // The members of a training set: the pose regression joins the one-mean statistics.
  bool found = false;
  for (const auto& [key, text] : root_statistics_members({m}, up, poses)) found = found || key == "root_up_given_pose";
  EXPECT_TRUE(found);
}

TEST(RootUpGivenPose, JsonRoundTripsAndMalformedFormsNameTheSource) {
  const Motion m = walker(60, 0.3, 20.0, 4);
  Eigen::MatrixXd poses(m.num_frames(), 3);
  for (int f = 0; f < m.num_frames(); ++f) poses.row(f) << m.frames(f, 6), m.frames(f, 3), std::sin(0.1 * f);
  const auto model = root_up_given_pose({m}, poses, Eigen::Vector3d::UnitY());
  ASSERT_TRUE(model);
  const std::string extra = std::string("{\"root_up_given_pose\": ") + root_up_given_pose_json(*model) + "}";
  const auto back = parse_root_up_given_pose(extra, 3, "walk.model");
  ASSERT_TRUE(back);
  EXPECT_LT((back->gain - model->gain).norm(), 1e-12);
  EXPECT_LT((back->pose_mean - model->pose_mean).norm(), 1e-12);
  EXPECT_LT((back->residual_covariance - model->residual_covariance).norm(), 1e-12);
  EXPECT_EQ(back->components, model->components);
  EXPECT_FALSE(parse_root_up_given_pose("{\"root_up\": 1}", 3, "old.model")) << "files learned before the regression";
  nlohmann::json j = nlohmann::json::parse(extra);
  std::vector<std::pair<std::string, nlohmann::json>> bad;
  for (const char* member : {"pose_mean", "gain", "mean", "residual_covariance", "covariance", "samples", "components"}) {
    nlohmann::json k = j;
    k["root_up_given_pose"].erase(member);
    bad.emplace_back(std::string("without ") + member, k);
  }
  nlohmann::json k = j;
  k["root_up_given_pose"]["gain"][1][2] = "x";
  bad.emplace_back("a string in the gain", k);
  k = j;
  k["root_up_given_pose"]["samples"] = 1;
  bad.emplace_back("one sample", k);
  for (const auto& [what, json] : bad) {
    try {
      parse_root_up_given_pose(json.dump(), 3, "broken.model");
      ADD_FAILURE() << "accepted: " << what;
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find("broken.model"), std::string::npos) << what << ": " << e.what();
    }
  }
  try {
    parse_root_up_given_pose(extra, 5, "other.model");
    ADD_FAILURE() << "accepted a regression on 3 pose entries for a 5-entry layout";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("other.model"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace priortrack
