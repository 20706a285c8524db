#include <gtest/gtest.h>

#include "priortrack/body/kinematics.h"
#include "priortrack/core/error.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/io/bvh.h"
#include "priortrack/io/skeleton_json.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

void expect_same_skeleton(const Skeleton& a, const Skeleton& b, const std::string& what) {
  ASSERT_EQ(a.num_joints(), b.num_joints()) << what;
  ASSERT_EQ(a.num_dofs(), b.num_dofs()) << what;
  for (int j = 0; j < a.num_joints(); ++j) {
    const Joint &x = a.joint(j), &y = b.joint(j);
    EXPECT_EQ(x.name, y.name) << what;
    EXPECT_EQ(x.parent, y.parent) << what << " " << x.name;
    EXPECT_EQ(x.offset, y.offset) << what << " " << x.name;  // bit-exact
    EXPECT_EQ(x.dof_frame, y.dof_frame) << what << " " << x.name;
    EXPECT_EQ(x.channels, y.channels) << what << " " << x.name;
    EXPECT_EQ(x.composition, y.composition) << what << " " << x.name;
    EXPECT_EQ(x.is_end_site, y.is_end_site) << what << " " << x.name;
    for (size_t c = 0; c < x.limits.size(); ++c) {
      EXPECT_EQ(x.limits[c].lower, y.limits[c].lower) << what << " " << x.name;
      EXPECT_EQ(x.limits[c].upper, y.limits[c].upper) << what << " " << x.name;
    }
  }
}

TEST(SkeletonJson, AsfRoundTripIsExact) {
  PRIORTRACK_DATA_OR_SKIP(asf, "cmu/07/07.asf");
  const Skeleton s = read_asf(asf);
  const Skeleton back = skeleton_from_json(skeleton_to_json(s), "test");
  expect_same_skeleton(s, back, "07.asf");
  EXPECT_EQ(back.source, SkeletonSource::Asf);
}

TEST(SkeletonJson, BvhRoundTripIsExact) {
  PRIORTRACK_DATA_OR_SKIP(bvh, "cmu-bvh-iclone/02/002_01.bvh");
  const Skeleton s = read_bvh(bvh).skeleton;
  expect_same_skeleton(s, skeleton_from_json(skeleton_to_json(s), "test"), "002_01.bvh");
}

TEST(SkeletonJson, RejectsGarbage) {
  EXPECT_THROW(skeleton_from_json("{\"format\": \"nope\"}", "x.json"), ParseError);
  EXPECT_THROW(skeleton_from_json("not json", "x.json"), ParseError);
  try {
    skeleton_from_json(R"({"format":"priortrack-skeleton","name":"a","joints":[{"name":"r","parent":-1,"offset":[0,0,0],)"
                       R"("dof_frame":[1,0,0,0,1,0,0,0,1],"channels":["Wrotation"],"limits":[[0,1]],"composition":[]}]})",
                       "bad.json");
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Wrotation"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace priortrack
