// Skeleton::same_structure / same_geometry: the one "same skeleton" test used by the library
// (io/model_context.cpp) and the CLI (eval-prior).
#include <gtest/gtest.h>

#include <string>

#include "priortrack/body/skeleton.h"

namespace priortrack {
namespace {

// root (6 DOFs) -> thigh (3 rotations) -> shin (1 rotation)
Skeleton leg(double thigh_mm = 400.0) {
  Skeleton s;
  Joint root;
  root.name = "root";
  root.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition, Channel::Zrotation, Channel::Xrotation,
                   Channel::Yrotation};
  s.add_joint(root);
  Joint thigh;
  thigh.name = "thigh";
  thigh.parent = 0;
  thigh.offset = Eigen::Vector3d(90, 0, 0);
  thigh.channels = {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
  s.add_joint(thigh);
  Joint shin;
  shin.name = "shin";
  shin.parent = 1;
  shin.offset = Eigen::Vector3d(0, -thigh_mm, 0);
  shin.channels = {Channel::Xrotation};
  s.add_joint(shin);
  return s;
}

TEST(SkeletonStructure, SameNamesParentsAndChannelsButOtherLengths) {
  const Skeleton a = leg(), b = leg(430.0);
  EXPECT_TRUE(a.same_structure(a));
  EXPECT_TRUE(a.same_structure(b)) << "another subject with the same naming";
  EXPECT_TRUE(a.same_geometry(a));
  EXPECT_FALSE(a.same_geometry(b)) << "the shin offsets differ by 30 mm";
  EXPECT_TRUE(a.same_geometry(leg(400.0 + 1e-10), 1e-12)) << "a relative difference of 2.5e-13";
}

TEST(SkeletonStructure, EachStructuralDifferenceIsFoundAndNamed) {
  const Skeleton a = leg();
  struct Case {
    const char* what;
    Skeleton other;
    const char* message;
  };
  std::vector<Case> cases;
  {
    Skeleton s = leg();
    s.mutable_joint(2).name = "calf";
    cases.push_back({"renamed", s, "joint 2 'shin' is 'calf' in the other skeleton"});
  }
  {
    Skeleton s = leg();
    s.mutable_joint(2).parent = 0;
    cases.push_back({"re-parented", s, "joint 2 'shin' has another parent"});
  }
  {
    Skeleton s = leg();
    s.mutable_joint(1).channels = {Channel::Xrotation, Channel::Zrotation, Channel::Yrotation};
    cases.push_back({"channel order", s, "joint 1 'thigh' has other channels"});
  }
  {
    Skeleton s = leg();
    s.mutable_joint(1).composition = {2, 1, 0};
    cases.push_back({"composition", s, "joint 1 'thigh' composes its rotation channels in another order"});
  }
  {
    Skeleton s;
    s.add_joint(leg().joint(0));
    cases.push_back({"fewer joints", s, "3 joints and 10 DOFs against 1 joints and 6 DOFs"});
  }
  for (const Case& c : cases) {
    std::string difference;
    EXPECT_FALSE(a.same_structure(c.other, &difference)) << c.what;
    EXPECT_EQ(difference, c.message) << c.what;
    EXPECT_FALSE(a.same_geometry(c.other)) << c.what;
  }
}

}  // namespace
}  // namespace priortrack
