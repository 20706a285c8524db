// BVH reader and writer: exporter dialects (CMU MotionBuilder- and 3dsMax-style, Daz-style with
// CRLF and mixed channel orders, iClone / Character Creator real files), the FK convention, unit
// guessing, writer exactness and its preconditions.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "io/io_test_util.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/io/bvh.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

using testing::fixture;

using testing::kDeg;
constexpr double kCmuUnit = 25.4 / 0.45;

TEST(BvhReader, CmuMotionBuilderStyleRelease) {
  const Motion m = read_bvh(fixture("bvh/cmu_motionbuilder_style.bvh"));
  const Skeleton& s = m.skeleton;
  EXPECT_EQ(s.name, "cmu_motionbuilder_style");
  EXPECT_EQ(s.source, SkeletonSource::Bvh);
  // Offsets are ASF lengths: the guess must pick the CMU unit (rest extent ~29.5 units).
  EXPECT_DOUBLE_EQ(s.source_length_unit_mm, kCmuUnit);
  EXPECT_EQ(m.num_frames(), 4);
  EXPECT_NEAR(m.frame_time, 0.0083333, 1e-12);
  // 31 joints with channels + 7 end sites; root 6 channels, joints 3.
  EXPECT_EQ(s.num_joints(), 38);
  EXPECT_EQ(s.num_dofs(), 6 + 30 * 3);
  const char* joints[] = {"Hips",      "LHipJoint",    "LeftUpLeg",      "LeftLeg",        "LeftFoot",   "LeftToeBase",
                          "RHipJoint", "RightUpLeg",   "LowerBack",      "Spine",          "Spine1",     "Neck",
                          "Neck1",     "Head",         "LeftShoulder",   "LeftArm",        "LeftForeArm", "LeftHand",
                          "LeftFingerBase", "LeftHandIndex1", "LThumb",  "RightHandIndex1", "RThumb",   "LeftToeBase_end",
                          "Head_end",  "LThumb_end"};
  for (const char* n : joints) EXPECT_GE(s.find(n), 0) << n;
  const Joint& hips = s.joint(0);
  EXPECT_EQ(hips.channels, (std::vector<Channel>{Channel::Xposition, Channel::Yposition, Channel::Zposition, Channel::Zrotation,
                                                 Channel::Yrotation, Channel::Xrotation}));
  EXPECT_EQ(hips.composition, (std::vector<int>{3, 4, 5}));
  const Joint& leg = s.joint(s.require("LeftUpLeg"));
  EXPECT_LT((leg.offset - Eigen::Vector3d(1.8, -1.7, 0.85) * kCmuUnit).norm(), 1e-9);
  EXPECT_TRUE(leg.dof_frame.isIdentity(0.0));
  // Frame 0 is the release's added T-pose: all zero.
  EXPECT_EQ(m.frames.row(0).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_NEAR(m.frames(1, 1), 17.25 * kCmuUnit, 1e-9);  // Yposition in mm
  // The layout is the ASF one renamed (LHipJoint at the root, one end point per bone).
  std::string why;
  EXPECT_TRUE(is_asf_compatible(s, &why)) << why;
}

TEST(BvhReader, CmuThreeDsMaxStyleRelease) {
  const Motion m = read_bvh(fixture("bvh/cmu_3dsmax_style.bvh"));
  const Skeleton& s = m.skeleton;
  EXPECT_DOUBLE_EQ(s.source_length_unit_mm, kCmuUnit);
  EXPECT_NEAR(m.frame_time, 0.0083333, 1e-12);  // written ".0083333"
  EXPECT_EQ(s.num_joints(), 38);
  for (const char* n : {"Hips", "LeftHip", "LeftKnee", "LeftAnkle", "LeftToe", "RightToe", "lowerback", "Chest", "Chest2",
                        "lowerneck", "Neck", "Head", "LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist", "lhand",
                        "LFingers", "LThumb", "RFingers", "RThumb"})
    EXPECT_GE(s.find(n), 0) << n;
  EXPECT_EQ(s.joint(s.require("LeftKnee")).parent, s.require("LeftHip"));
  EXPECT_EQ(s.joint(s.require("LThumb")).parent, s.require("LeftWrist"));
}

TEST(BvhReader, DazStyleCrlfMixedOrdersAndSixChannelJoint) {
  const Motion m = read_bvh(fixture("bvh/daz_style_crlf.bvh"));
  const Skeleton& s = m.skeleton;
  EXPECT_DOUBLE_EQ(s.source_length_unit_mm, 10.0);  // cm: rest extent ~1.9 m
  EXPECT_EQ(m.num_frames(), 3);
  EXPECT_NEAR(m.fps(), 1.0 / 0.033333, 1e-9);
  const Joint& shoulder = s.joint(s.require("lShldr"));
  EXPECT_EQ(shoulder.channels, (std::vector<Channel>{Channel::Yrotation, Channel::Zrotation, Channel::Xrotation}));
  const Joint& chest = s.joint(s.require("chest"));
  EXPECT_EQ(chest.num_dofs(), 6);
  EXPECT_EQ(chest.composition, (std::vector<int>{3, 4, 5}));
  EXPECT_GE(s.find("head_end"), 0);
  EXPECT_GE(s.find("lHand_end"), 0);
  EXPECT_NEAR(m.frames(1, s.find_dof("chest.Yposition")), 0.1 * 10.0, 1e-12);

  // Same file with LF endings, tabs and no trailing blanks: identical motion.
  std::string text = read_file(fixture("bvh/daz_style_crlf.bvh"));
  std::erase(text, '\r');
  for (size_t p = 0; (p = text.find("  ", p)) != std::string::npos;) text.replace(p, 2, "\t");
  const Motion lf = parse_bvh(text, "daz_style_crlf.bvh");
  EXPECT_TRUE(lf.frames == m.frames);
  ASSERT_EQ(lf.skeleton.num_joints(), s.num_joints());
  for (int j = 0; j < s.num_joints(); ++j) EXPECT_EQ(lf.skeleton.joint(j).offset, s.joint(j).offset);
}

// The BVH convention: local = Translate(OFFSET + t) * R_c1 * R_c2 * R_c3 in CHANNELS order.
TEST(BvhReader, ForwardKinematicsFollowsChannelOrder) {
  const std::string text =
      "HIERARCHY\nROOT base\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\n"
      " JOINT arm\n {\n  OFFSET 10 0 0\n  CHANNELS 3 Xrotation Zrotation Yrotation\n  End Site\n  {\n   OFFSET 0 5 0\n  }\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.1\n1 2 3 30 -40 50 10 20 -60\n";
  const Motion m = parse_bvh(text, "fk.bvh", {.length_unit_mm = 10.0});
  const Kinematics k(m.skeleton);
  const Eigen::Matrix3Xd p = k.positions(m.frame(0));
  const Eigen::Matrix3d r0 = axis_rotation(1, 30 * kDeg) * axis_rotation(0, -40 * kDeg) * axis_rotation(2, 50 * kDeg);
  const Eigen::Matrix3d r1 = axis_rotation(0, 10 * kDeg) * axis_rotation(2, 20 * kDeg) * axis_rotation(1, -60 * kDeg);
  const Eigen::Vector3d base(10, 20, 30), arm = base + r0 * Eigen::Vector3d(100, 0, 0), tip = arm + r0 * r1 * Eigen::Vector3d(0, 50, 0);
  EXPECT_LT((p.col(0) - base).norm(), 1e-9);
  EXPECT_LT((p.col(1) - arm).norm(), 1e-9);
  EXPECT_LT((p.col(2) - tip).norm(), 1e-9) << p.col(2).transpose() << " vs " << tip.transpose();
  EXPECT_EQ(m.skeleton.joint(2).name, "arm_end");
}

// Six channels on every joint, the position values holding the joint's whole local translation
// (Axis Neuron style: about the OFFSET in every frame) are read as that translation, so the
// bones keep their lengths; small position values on a joint still add to its OFFSET.
TEST(BvhReader, PositionChannelsThatHoldTheWholeTranslationAreNotAddedTwice) {
  const auto file = [](const std::string& arm_channels, const std::string& arm_values, const std::string& arm_values_1) {
    return "HIERARCHY\nROOT base\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
           " JOINT arm\n {\n  OFFSET 10 4 0\n  CHANNELS " + arm_channels + "\n  End Site\n  {\n   OFFSET 0 5 0\n  }\n }\n}\n"
           "MOTION\nFrames: 2\nFrame Time: 0.1\n1 2 3 30 -40 50 " + arm_values + "\n1 2 3 20 10 -5 " + arm_values_1 + "\n";
  };
  const Motion three = parse_bvh(file("3 Zrotation Xrotation Yrotation", "10 20 -60", "5 6 7"), "three.bvh", {.length_unit_mm = 10.0});
  const Motion six = parse_bvh(file("6 Xposition Yposition Zposition Zrotation Xrotation Yrotation", "9.8 4.1 -0.1 10 20 -60",
                                    "10.2 3.9 0.1 5 6 7"),
                               "six.bvh", {.length_unit_mm = 10.0});
  const Kinematics k3(three.skeleton), k6(six.skeleton);
  for (int f = 0; f < 2; ++f) {
    const Eigen::Matrix3Xd p3 = k3.positions(three.frame(f)), p6 = k6.positions(six.frame(f));
    // The six-channel file's translations differ from the OFFSET by up to 2 mm: the arm moves by that.
    EXPECT_LT((p6.col(1) - p3.col(1)).norm(), 3.0) << "frame " << f << ": " << p6.col(1).transpose() << " vs " << p3.col(1).transpose();
    EXPECT_NEAR((p6.col(1) - p6.col(0)).norm(), (p3.col(1) - p3.col(0)).norm(), 3.0) << "frame " << f;
  }
  // A small translation (0.5 units against an OFFSET of 10.8) is still added to the OFFSET.
  const Motion small = parse_bvh(file("6 Xposition Yposition Zposition Zrotation Xrotation Yrotation", "0.5 0 0 10 20 -60",
                                      "0.5 0 0 5 6 7"),
                                 "small.bvh", {.length_unit_mm = 10.0});
  const Eigen::Matrix3Xd ps = Kinematics(small.skeleton).positions(small.frame(0));
  const Eigen::Matrix3Xd p3 = k3.positions(three.frame(0));
  EXPECT_GT((ps.col(1) - p3.col(1)).norm(), 4.0);
  EXPECT_NEAR(small.frames(0, small.skeleton.find_dof("arm.Xposition")), 5.0, 1e-12);
}

TEST(BvhReader, EndSiteNamesNeverCollide) {
  const std::string text =
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 0\n JOINT b\n {\n  OFFSET 0 1 0\n  CHANNELS 1 Zrotation\n  End Site\n  {\n"
      "   OFFSET 0 1 0\n  }\n }\n JOINT b_end\n {\n  OFFSET 1 0 0\n  CHANNELS 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 1\n5\n";
  const Motion m = parse_bvh(text, "names.bvh", {.length_unit_mm = 1.0});
  EXPECT_EQ(m.skeleton.joint(2).name, "b_end2");
  EXPECT_EQ(m.skeleton.joint(3).name, "b_end");
  EXPECT_EQ(m.skeleton.num_dofs(), 1);
}

TEST(BvhReader, JointNamesWithSpacesAndBraceOnTheNameLine) {
  const std::string text =
      "HIERARCHY\nROOT Body Root {\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n JOINT Left  Arm\n {\n"
      "  OFFSET 1 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n0 0 0 1 2 3\n1 1 1 4 5 6\n";
  const Motion m = parse_bvh(text, "spaces.bvh", {.length_unit_mm = 1.0});
  EXPECT_EQ(m.skeleton.joint(0).name, "Body Root");
  EXPECT_EQ(m.skeleton.joint(1).name, "Left Arm");
  EXPECT_EQ(m.num_frames(), 2);
  EXPECT_TRUE(is_bvh_compatible(m.skeleton));
}

TEST(BvhReader, UnitGuessPicksAHumanHeight) {
  EXPECT_DOUBLE_EQ(guess_bvh_length_unit_mm(1750.0), 1.0);           // mm
  EXPECT_DOUBLE_EQ(guess_bvh_length_unit_mm(175.0), 10.0);           // cm
  EXPECT_DOUBLE_EQ(guess_bvh_length_unit_mm(68.0), 25.4);            // inches (1.73 m; CMU units would say 3.8 m)
  EXPECT_DOUBLE_EQ(guess_bvh_length_unit_mm(30.0), 25.4 / 0.45);     // CMU ASF units (1.69 m; inches: 0.76 m)
  EXPECT_DOUBLE_EQ(guess_bvh_length_unit_mm(1.8), 1000.0);           // m
  EXPECT_DOUBLE_EQ(guess_bvh_length_unit_mm(0.0), 10.0);             // degenerate: cm
  EXPECT_DOUBLE_EQ(guess_bvh_length_unit_mm(1e7), 1.0);              // nothing fits: closest (mm)
  // An explicit unit wins over the guess.
  const Motion m = read_bvh(fixture("bvh/cmu_motionbuilder_style.bvh"), {.length_unit_mm = 25.4});
  EXPECT_DOUBLE_EQ(m.skeleton.source_length_unit_mm, 25.4);
  EXPECT_THROW(read_bvh(fixture("bvh/cmu_motionbuilder_style.bvh"), {.length_unit_mm = -1.0}), InvalidArgument);
}

TEST(BvhRealData, ICloneFilesBothRootLayouts) {
  struct Case {
    const char* file;
    const char* root;
    int frames;
  };
  const Case cases[] = {{"cmu-bvh-iclone/02/002_01.bvh", "RL_BoneRoot", 171}, {"cmu-bvh-iclone/02/002_02.bvh", "RL_BoneRoot", 148},
                        {"cmu-bvh-iclone/02/002_03.bvh", "RL_BoneRoot", 86},  {"cmu-bvh-iclone/02/002_04.bvh", "CC_Base_Hip", 241},
                        {"cmu-bvh-iclone/03/003_01.bvh", "CC_Base_Hip", 215}, {"cmu-bvh-iclone/05/005_01.bvh", "CC_Base_Hip", 299},
                        {"cmu-bvh-iclone/07/007_01.bvh", "RL_BoneRoot", 157}};
  for (const Case& c : cases) {
    const auto path = testing::data_file(c.file);
    PRIORTRACK_SKIP_UNLESS(path.has_value()) << "bundled iClone BVH " << c.file << " not found: set PRIORTRACK_DATA";
    const Motion m = read_bvh(*path);
    const Skeleton& s = m.skeleton;
    EXPECT_EQ(s.joint(0).name, c.root) << c.file;
    EXPECT_EQ(m.num_frames(), c.frames) << c.file;
    EXPECT_NEAR(m.frame_time, 0.016667, 1e-12) << c.file;
    EXPECT_DOUBLE_EQ(s.source_length_unit_mm, 10.0) << c.file;  // cm
    int joints = 0, ends = 0;
    for (const Joint& j : s.joints()) (j.is_end_site ? ends : joints)++;
    EXPECT_GE(joints, 99) << c.file;
    EXPECT_LE(joints, 101) << c.file;
    EXPECT_EQ(ends, 41) << c.file;
    EXPECT_EQ(s.num_dofs(), 6 + (joints - 1) * 3) << c.file;
    for (const char* n : {"CC_Base_Hip", "CC_Base_L_Thigh", "CC_Base_L_Calf", "CC_Base_L_Foot", "CC_Base_Head", "CC_Base_R_Hand"})
      EXPECT_GE(s.find(n), 0) << c.file << " " << n;
    // First real frame: a standing person, head 1.5..1.9 m above the lower foot (Y up after the root rotation).
    const Kinematics k(s);
    const Eigen::Matrix3Xd p = k.positions(m.frame(1));
    const double foot = std::min(p(1, s.require("CC_Base_L_Foot")), p(1, s.require("CC_Base_R_Foot")));
    const double head = p(1, s.require("CC_Base_Head")) - foot;
    EXPECT_GT(head, 1400.0) << c.file;
    EXPECT_LT(head, 1900.0) << c.file;
    EXPECT_FALSE(is_asf_compatible(s)) << c.file;  // siblings at different offsets: BVH->AMC needs --asf
  }
}

TEST(BvhWriter, RoundTripKeepsValuesToTheStatedPrecision) {
  const Motion m = read_bvh(fixture("bvh/daz_style_crlf.bvh"));
  for (double unit : {10.0, 1.0, 25.4}) {
    const std::string text = format_bvh(m, {.length_unit_mm = unit});
    const Motion back = parse_bvh(text, "back.bvh", {.length_unit_mm = unit});
    ASSERT_EQ(back.num_frames(), m.num_frames());
    ASSERT_EQ(back.skeleton.num_dofs(), m.skeleton.num_dofs());
    // Angles within 1e-6 degree, lengths within 1e-6 file units.
    for (int d = 0; d < m.skeleton.num_dofs(); ++d) {
      const auto [j, c] = m.skeleton.dof_owner(d);
      const bool rot = is_rotation(m.skeleton.joint(j).channels[static_cast<size_t>(c)]);
      const double tol = rot ? 1e-6 * kDeg : 1e-6 * unit;
      EXPECT_LT((back.frames.col(d) - m.frames.col(d)).cwiseAbs().maxCoeff(), tol) << m.skeleton.dof_name(d) << " unit " << unit;
    }
    EXPECT_LT(testing::max_position_error(m, back), 1e-4) << "unit " << unit;
    EXPECT_NEAR(back.frame_time, m.frame_time, 1e-12);
  }
}

TEST(BvhWriter, HugeAnglesStillRoundTripToAMicroDegree) {
  // Continuity-unwrapped root yaw can exceed thousands of degrees; 9 significant digits alone
  // would keep only 4 decimals at 12345 degrees. At least 6 decimals are always written.
  const std::string text = "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 1 Zrotation\n}\nMOTION\nFrames: 1\nFrame Time: 1\n0\n";
  Motion m = parse_bvh(text, "r.bvh", {.length_unit_mm = 1.0});
  m.frames(0, 0) = 12345.6789012345 * kDeg;
  const Motion back = parse_bvh(format_bvh(m, {.length_unit_mm = 1.0, .precision = 9}), "r.bvh", {.length_unit_mm = 1.0});
  EXPECT_NEAR(back.frames(0, 0) / kDeg, 12345.6789012345, 1e-6);
}

TEST(BvhWriter, RefusesNonBvhSkeletonsAndBadOptions) {
  const Skeleton asf = read_asf(fixture("asf/tiny.asf"));
  Motion m;
  m.skeleton = asf;
  m.frames = FrameMatrix::Zero(2, asf.num_dofs());
  std::string why;
  EXPECT_FALSE(is_bvh_compatible(asf, &why));
  EXPECT_NE(why.find("to_bvh_form"), std::string::npos) << why;
  EXPECT_THROW(format_bvh(m), InvalidArgument);
  const Motion ok = read_bvh(fixture("bvh/daz_style_crlf.bvh"));
  EXPECT_THROW(format_bvh(ok, {.length_unit_mm = 0.0}), InvalidArgument);
  EXPECT_THROW(format_bvh(ok, {.length_unit_mm = 10.0, .precision = 0}), InvalidArgument);
  EXPECT_THROW(format_bvh(ok, {.length_unit_mm = 10.0, .precision = 18}), InvalidArgument);
  Motion bad = ok;
  bad.frames(1, 4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(format_bvh(bad), InvalidArgument);
}

TEST(BvhWriter, WritesAtomicallyAndReadsBack) {
  const Motion m = read_bvh(fixture("bvh/cmu_3dsmax_style.bvh"));
  const auto dir = testing::temp_dir("io_bvh_write");
  write_bvh(dir / "out.bvh", m, {.length_unit_mm = kCmuUnit});
  const Motion back = read_bvh(dir / "out.bvh");
  EXPECT_DOUBLE_EQ(back.skeleton.source_length_unit_mm, kCmuUnit);  // the guess recovers the CMU unit
  EXPECT_LT(testing::max_position_error(m, back), 1e-4);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 1)
      << "a temporary file was left behind";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace priortrack
