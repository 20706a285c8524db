// Root statistics (motion/root_statistics.h): the displacement in the root's own frame
// is the same whichever way the walker faces in the world; a walker is directed, a body
// standing still is not; the JSON form round-trips and malformed forms name the file.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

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

}  // namespace
}  // namespace priortrack
