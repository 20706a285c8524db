// synthesize_observations on the BVH dialect fixtures with every keypoint and the defaults (global
// motion kept, automatic camera): what tests/install/consumer.cpp does downstream. Under
// AddressSanitizer this once read outside a pose vector.
#include <gtest/gtest.h>

#include "priortrack/body/kinematics.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/track/synth.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

TEST(SynthBvhForms, EveryKeypointWithTheDefaults) {
  for (const char* name : {"bvh/daz_style_crlf.bvh", "bvh/cmu_motionbuilder_style.bvh"}) {
    const Motion m = load_motion(testing::fixture(name).string());
    SynthOptions so;
    so.joints = "all";
    const ObservationSequence obs = synthesize_observations(m, so);
    EXPECT_EQ(obs.num_frames(), m.num_frames()) << name;
    EXPECT_TRUE(obs.u.allFinite() && obs.v.allFinite()) << name;
  }
}

}  // namespace
}  // namespace priortrack
