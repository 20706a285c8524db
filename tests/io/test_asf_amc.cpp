// ASF/AMC reader and writer: the skeleton mapping on a small fixture against a hand-written
// Acclaim forward kinematics, real CMU data (units, counts, plausibility, CRLF), the convention
// checked against an independent retarget of the same trial, writers, timing.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include "io/io_test_util.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/io/bvh.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

using testing::fixture;

using testing::kDeg;
constexpr double kUnit = 25.4 / 0.45;  // mm per CMU ASF unit

Eigen::Matrix3d rx(double d) { return axis_rotation(0, d * kDeg); }
Eigen::Matrix3d ry(double d) { return axis_rotation(1, d * kDeg); }
Eigen::Matrix3d rz(double d) { return axis_rotation(2, d * kDeg); }

TEST(AsfReader, TinyFixtureStructureUnitsAndLimits) {
  const Skeleton s = read_asf(fixture("asf/tiny.asf"));
  EXPECT_EQ(s.name, "tiny");
  EXPECT_EQ(s.source, SkeletonSource::Asf);
  EXPECT_NEAR(s.source_length_unit_mm, kUnit, 1e-12);
  EXPECT_TRUE(s.source_angles_in_degrees);
  // Depth first in hierarchy order, an end site after each leaf bone.
  const std::vector<std::string> names = {"root", "hip", "thigh", "shin", "foot", "foot_end", "spine", "arm", "arm_end"};
  ASSERT_EQ(s.num_joints(), static_cast<int>(names.size()));
  for (int j = 0; j < s.num_joints(); ++j) EXPECT_EQ(s.joint(j).name, names[static_cast<size_t>(j)]) << "joint " << j;
  EXPECT_EQ(s.num_dofs(), 6 + 3 + 1 + 2 + 3 + 3);
  EXPECT_TRUE(s.joint(5).is_end_site);
  EXPECT_EQ(s.joint(1).num_dofs(), 0);
  EXPECT_FALSE(s.joint(1).is_end_site);

  // Offsets: children of the root at the root, others at the parent bone's end (mm).
  EXPECT_LT(s.joint(1).offset.norm(), 1e-12);
  EXPECT_LT(s.joint(6).offset.norm(), 1e-12);
  EXPECT_LT((s.joint(2).offset - Eigen::Vector3d(0.6, -0.8, 0) * 2 * kUnit).norm(), 1e-9);
  EXPECT_LT((s.joint(3).offset - Eigen::Vector3d(0, -7.5, 0) * kUnit).norm(), 1e-9);
  // Un-normalised direction (0, -0.2, 0.98) is normalised before scaling by the length.
  EXPECT_LT((s.joint(5).offset - Eigen::Vector3d(0, -0.2, 0.98).normalized() * 2 * kUnit).norm(), 1e-9);

  // dof_frame = axis (Rz Ry Rx for "XYZ"), composition = dof list reversed.
  EXPECT_LT((s.joint(2).dof_frame - rz(20)).norm(), 1e-12);
  EXPECT_LT((s.joint(6).dof_frame - rz(5) * ry(-15) * rx(10)).norm(), 1e-12);
  EXPECT_EQ(s.joint(2).composition, (std::vector<int>{2, 1, 0}));
  EXPECT_EQ(s.joint(6).channels, (std::vector<Channel>{Channel::Zrotation, Channel::Xrotation, Channel::Yrotation}));
  EXPECT_EQ(s.joint(6).composition, (std::vector<int>{2, 1, 0}));
  EXPECT_EQ(s.joint(0).channels.size(), 6u);
  EXPECT_EQ(s.joint(0).composition, (std::vector<int>{5, 4, 3}));

  // Limits in radians, one line or several, inf accepted, unbounded when absent.
  EXPECT_NEAR(s.joint(2).limits[0].lower, -160 * kDeg, 1e-12);
  EXPECT_NEAR(s.joint(2).limits[2].upper, 70 * kDeg, 1e-12);
  EXPECT_NEAR(s.joint(4).limits[1].lower, -70 * kDeg, 1e-12);
  EXPECT_TRUE(std::isinf(s.joint(6).limits[2].upper));
  EXPECT_FALSE(s.joint(7).limits[0].bounded());
}

// Acclaim forward kinematics written out bone by bone from the ASF text of tiny.asf:
// world_R_b = world_R_parent C_b M_b C_b^-1, bone end = start + world_R_b * direction * length.
TEST(AsfReader, TinyFixtureMatchesHandWrittenAcclaimKinematics) {
  const Skeleton s = read_asf(fixture("asf/tiny.asf"));
  const Motion m = read_amc(fixture("amc/tiny.amc"), s);
  ASSERT_EQ(m.num_frames(), 3);
  const Kinematics kin(s);
  struct Values {
    double root[6], thigh[3], shin, foot[2], spine[3], arm[3];
  };
  const Values frames[3] = {{{1, 17, -2, 5, 10, -3}, {20, 5, -10}, 30, {-10, 5}, {3, -4, 5}, {-20, 30, 40}},
                            {{2, 17.5, -1, 6, 12, -4}, {25, 6, -11}, 35, {-12, 6}, {4, -5, 6}, {-25, 35, 45}},
                            {{3, 18, 0, 7, 14, -5}, {30, 7, -12}, 40, {-14, 7}, {5, -6, 7}, {-30, 40, 50}}};
  for (int f = 0; f < 3; ++f) {
    const Values& v = frames[f];
    const Eigen::Vector3d root_pos = Eigen::Vector3d(v.root[0], v.root[1], v.root[2]) * kUnit;
    const Eigen::Matrix3d root_r = rz(v.root[5]) * ry(v.root[4]) * rx(v.root[3]);  // order RX RY RZ
    const auto bone = [](const Eigen::Matrix3d& parent, const Eigen::Matrix3d& c, const Eigen::Matrix3d& mm) {
      return Eigen::Matrix3d(parent * c * mm * c.transpose());
    };
    const Eigen::Matrix3d c_leg = rz(20), c_foot = rz(20) * ry(0) * rx(-90), c_spine = rz(5) * ry(-15) * rx(10),
                          c_arm = rz(-90) * ry(-30) * rx(180);
    const Eigen::Matrix3d w_hip = root_r;  // no DOFs, axis 0 0 0
    const Eigen::Matrix3d w_thigh = bone(w_hip, c_leg, rz(v.thigh[2]) * ry(v.thigh[1]) * rx(v.thigh[0]));
    const Eigen::Matrix3d w_shin = bone(w_thigh, c_leg, rx(v.shin));
    const Eigen::Matrix3d w_foot = bone(w_shin, c_foot, rz(v.foot[1]) * rx(v.foot[0]));               // dof rx rz
    const Eigen::Matrix3d w_spine = bone(root_r, c_spine, ry(v.spine[2]) * rx(v.spine[1]) * rz(v.spine[0]));  // dof rz rx ry
    const Eigen::Matrix3d w_arm = bone(w_spine, c_arm, rz(v.arm[2]) * ry(v.arm[1]) * rx(v.arm[0]));
    const Eigen::Vector3d hip_end = root_pos + w_hip * Eigen::Vector3d(0.6, -0.8, 0) * 2 * kUnit;
    const Eigen::Vector3d thigh_end = hip_end + w_thigh * Eigen::Vector3d(0, -7.5, 0) * kUnit;
    const Eigen::Vector3d shin_end = thigh_end + w_shin * Eigen::Vector3d(0, -7, 0) * kUnit;
    const Eigen::Vector3d foot_end = shin_end + w_foot * Eigen::Vector3d(0, -0.2, 0.98).normalized() * 2 * kUnit;
    const Eigen::Vector3d spine_end = root_pos + w_spine * Eigen::Vector3d(0, 5, 0) * kUnit;
    const Eigen::Vector3d arm_end = spine_end + w_arm * Eigen::Vector3d(6, 0, 0) * kUnit;
    const Eigen::Matrix3Xd p = kin.positions(m.frame(f));
    const std::pair<const char*, Eigen::Vector3d> expected[] = {
        {"root", root_pos}, {"hip", root_pos},       {"thigh", hip_end},  {"shin", thigh_end},  {"foot", shin_end},
        {"foot_end", foot_end}, {"spine", root_pos}, {"arm", spine_end}, {"arm_end", arm_end}};
    for (const auto& [name, want] : expected) {
      EXPECT_LT((p.col(s.require(name)) - want).norm(), 1e-9) << "frame " << f << " joint " << name << ": got "
                                                              << p.col(s.require(name)).transpose() << ", want " << want.transpose();
    }
  }
}

TEST(AmcReader, TinyFixtureValuesAnyBoneOrder) {
  const Skeleton s = read_asf(fixture("asf/tiny.asf"));
  const Motion m = read_amc(fixture("amc/tiny.amc"), s, 1.0 / 60.0);
  ASSERT_EQ(m.num_frames(), 3);
  EXPECT_DOUBLE_EQ(m.fps(), 60.0);
  EXPECT_EQ(m.frames.cols(), s.num_dofs());
  // Frame 2 lists the bones in reverse order; the values land on the same DOFs.
  EXPECT_NEAR(m.frames(1, s.find_dof("root.Xposition")), 2 * kUnit, 1e-9);
  EXPECT_NEAR(m.frames(1, s.find_dof("thigh.Zrotation")), -11 * kDeg, 1e-12);
  EXPECT_NEAR(m.frames(1, s.find_dof("arm.Xrotation")), -25 * kDeg, 1e-12);
  EXPECT_NEAR(m.frames(2, s.find_dof("spine.Zrotation")), 5 * kDeg, 1e-12);  // dof rz rx ry: first value is rz
  EXPECT_NEAR(m.frames(2, s.find_dof("spine.Yrotation")), 7 * kDeg, 1e-12);
  EXPECT_NEAR(m.frames(0, s.find_dof("foot.Zrotation")), 5 * kDeg, 1e-12);
}

TEST(AmcReader, RadiansHeaderOverridesTheAsfUnit) {
  const Skeleton s = read_asf(fixture("asf/tiny.asf"));
  const std::string amc = read_file(fixture("amc/tiny.amc"));
  std::string radians = amc;
  radians.replace(radians.find(":DEGREES"), 8, ":RADIANS");
  const Motion d = parse_amc(amc, s, "deg.amc");
  const Motion r = parse_amc(radians, s, "rad.amc");
  const int dof = s.find_dof("shin.Xrotation");
  EXPECT_NEAR(d.frames(0, dof), 30 * kDeg, 1e-12);
  EXPECT_NEAR(r.frames(0, dof), 30.0, 1e-12);
  // Translations are lengths, not angles: unaffected.
  EXPECT_DOUBLE_EQ(d.frames(0, 1), r.frames(0, 1));
}

TEST(AsfAmcRealData, Subject07SkeletonUnitsAndDofs) {
  PRIORTRACK_DATA_OR_SKIP(asf, "cmu/07/07.asf");
  const Skeleton s = read_asf(asf);
  EXPECT_NEAR(s.source_length_unit_mm, 56.444, 5e-4);  // :units length 0.45 -> 25.4 / 0.45 mm
  EXPECT_EQ(s.name, "VICON");
  EXPECT_EQ(s.num_joints(), 31 + 7);  // root + 30 bones + 7 end sites (toes x2, head, fingers x2, thumbs x2)
  EXPECT_EQ(s.num_dofs(), 62);        // the classic CMU 62-DOF pose vector
  for (const char* n : {"root", "lfemur", "ltibia", "lfoot", "ltoes", "rhumerus", "head", "lthumb", "ltoes_end", "head_end"})
    EXPECT_GE(s.find(n), 0) << n;
  const Joint& lfemur = s.joint(s.require("lfemur"));
  EXPECT_EQ(lfemur.num_dofs(), 3);
  EXPECT_NEAR(lfemur.limits[0].lower, -160 * kDeg, 1e-12);
  EXPECT_EQ(s.joint(s.require("lfoot")).num_dofs(), 2);
  EXPECT_EQ(s.joint(s.require("lhipjoint")).num_dofs(), 0);
}

TEST(AsfAmcRealData, Subject07WalkLooksLikeAWalk) {
  PRIORTRACK_DATA_OR_SKIP(asf, "cmu/07/07.asf");
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_01.amc");
  const Motion m = read_amc(amc, read_asf(asf));
  ASSERT_EQ(m.num_frames(), 316);
  EXPECT_NEAR(m.fps(), 120.0, 1e-9);
  const Skeleton& s = m.skeleton;
  const Kinematics kin(s);
  const int head = s.require("head_end"), lt = s.require("ltoes_end"), rt = s.require("rtoes_end"), root = s.require("root");
  double min_height = 1e9, max_height = 0, min_foot = 1e9, max_foot_floor = -1e9;
  for (int f = 0; f < m.num_frames(); ++f) {
    const Eigen::Matrix3Xd p = kin.positions(m.frame(f));
    const double floor = std::min(p(1, lt), p(1, rt));  // Y is up in CMU data
    min_foot = std::min(min_foot, floor);
    max_foot_floor = std::max(max_foot_floor, floor);
    const double height = p(1, head) - floor;
    min_height = std::min(min_height, height);
    max_height = std::max(max_height, height);
    EXPECT_GT(p(1, head), p(1, root)) << "frame " << f;
    EXPECT_GT(p(1, root), p(1, lt)) << "frame " << f;
  }
  // Top of the head 1.45..1.9 m above the lower toe; the lower toe always within 10 cm of the floor.
  EXPECT_GT(min_height, 1450.0);
  EXPECT_LT(max_height, 1900.0);
  EXPECT_GT(min_foot, -20.0);
  EXPECT_LT(max_foot_floor, 100.0);
  // It walks: the root travels more than 2 m in the ground plane over the 2.6 s clip.
  const Eigen::Matrix3Xd a = kin.positions(m.frame(0)), b = kin.positions(m.frame(m.num_frames() - 1));
  EXPECT_GT(Eigen::Vector2d(a(0, root) - b(0, root), a(2, root) - b(2, root)).norm(), 2000.0);
}

TEST(AsfAmcRealData, FrameCountsOfEveryBundledAmc) {
  const std::pair<const char*, int> files[] = {{"07/07_01", 316}, {"07/07_02", 329}, {"07/07_09", 306}, {"07/07_10", 301},
                                               {"07/07_11", 315}, {"35/35_01", 358}, {"49/49_18", 1102}, {"49/49_19", 957},
                                               {"49/49_20", 898}};
  for (const auto& [stem, frames] : files) {
    const std::string subject = std::string(stem).substr(0, 2);
    const auto asf = testing::data_file("cmu/" + subject + "/" + subject + ".asf");
    const auto amc = testing::data_file(std::string("cmu/") + stem + ".amc");
    PRIORTRACK_SKIP_UNLESS(asf && amc) << "bundled CMU data cmu/" << stem << " not found: set PRIORTRACK_DATA";
    const Motion m = read_amc(*amc, read_asf(*asf));
    EXPECT_EQ(m.num_frames(), frames) << stem;
    EXPECT_EQ(m.skeleton.num_dofs(), 62) << stem;
    EXPECT_NO_THROW(m.validate()) << stem;
  }
}

TEST(AsfAmcRealData, CrlfFilesReadLikeTheirLfCopies) {
  PRIORTRACK_DATA_OR_SKIP(asf, "cmu/35/35.asf");
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/35/35_01.amc");
  const std::string asf_text = read_file(asf), amc_text = read_file(amc);
  ASSERT_NE(asf_text.find("\r\n"), std::string::npos) << "35.asf is expected to use CRLF";
  ASSERT_NE(amc_text.find("\r\n"), std::string::npos) << "35_01.amc is expected to use CRLF";
  const auto strip = [](std::string t) {
    std::erase(t, '\r');
    return t;
  };
  const auto dir = testing::temp_dir("io_crlf");
  write_file_atomic(dir / "35.asf", strip(asf_text));
  write_file_atomic(dir / "35_01.amc", strip(amc_text));
  const Skeleton crlf_s = read_asf(asf), lf_s = read_asf(dir / "35.asf");
  ASSERT_EQ(crlf_s.num_joints(), lf_s.num_joints());
  for (int j = 0; j < crlf_s.num_joints(); ++j) {
    EXPECT_EQ(crlf_s.joint(j).name, lf_s.joint(j).name);
    EXPECT_EQ(crlf_s.joint(j).offset, lf_s.joint(j).offset) << crlf_s.joint(j).name;
    EXPECT_EQ(crlf_s.joint(j).dof_frame, lf_s.joint(j).dof_frame) << crlf_s.joint(j).name;
  }
  const Motion crlf = read_amc(amc, crlf_s), lf = read_amc(dir / "35_01.amc", lf_s);
  EXPECT_EQ(crlf.num_frames(), 358);
  EXPECT_TRUE(crlf.frames == lf.frames) << "CRLF and LF copies parse to different values";
  std::filesystem::remove_all(dir);
}

// Independent check of the Acclaim convention: cmu-bvh-iclone/07/007_01.bvh is the same trial as
// 07_01, retargeted by a third party to another skeleton at 60 Hz. Knee flexion and the angle
// between the hip line and the thigh must follow the same curves. Transposing the axis
// rotations (C^-1 M C instead of C M C^-1) triples the knee error (measured: 2.8 vs 10.1 deg).
TEST(AsfAmcRealData, ConventionAgreesWithIndependentRetargetOf0701) {
  PRIORTRACK_DATA_OR_SKIP(asf, "cmu/07/07.asf");
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_01.amc");
  PRIORTRACK_DATA_OR_SKIP(bvh, "cmu-bvh-iclone/07/007_01.bvh");
  const Motion m = read_amc(amc, read_asf(asf));
  const Motion b = read_bvh(bvh);
  const auto angles = [](const Motion& mo, const char* a, const char* bb, const char* c, int start, int step) {
    const Kinematics k(mo.skeleton);
    const int ia = mo.skeleton.require(a), ib = mo.skeleton.require(bb), ic = mo.skeleton.require(c);
    std::vector<double> out;
    for (int f = start; f < mo.num_frames(); f += step) {
      const Eigen::Matrix3Xd p = k.positions(mo.frame(f));
      const Eigen::Vector3d u = (p.col(ib) - p.col(ia)).normalized(), v = (p.col(ic) - p.col(ib)).normalized();
      out.push_back(std::acos(std::clamp(u.dot(v), -1.0, 1.0)) / kDeg);
    }
    return out;
  };
  // RMS difference at the best lag within +-5 frames (the retarget may shift by a frame or two).
  const auto best_rms = [](const std::vector<double>& x, const std::vector<double>& y) {
    double best = 1e9;
    for (int lag = -5; lag <= 5; ++lag) {
      double se = 0;
      int n = 0;
      for (size_t i = 0; i < x.size(); ++i) {
        const long j = static_cast<long>(i) + lag;
        if (j < 0 || j >= static_cast<long>(y.size())) continue;
        se += (x[i] - y[static_cast<size_t>(j)]) * (x[i] - y[static_cast<size_t>(j)]);
        ++n;
      }
      if (n > 100) best = std::min(best, std::sqrt(se / n));
    }
    return best;
  };
  // AMC at 120 Hz -> every 2nd frame; BVH frame 0 is the added T-pose.
  const double knee = best_rms(angles(m, "lfemur", "ltibia", "lfoot", 0, 2),
                               angles(b, "CC_Base_L_Thigh", "CC_Base_L_Calf", "CC_Base_L_Foot", 1, 1));
  const double hip = best_rms(angles(m, "rfemur", "lfemur", "ltibia", 0, 2),
                              angles(b, "CC_Base_R_Thigh", "CC_Base_L_Thigh", "CC_Base_L_Calf", 1, 1));
  EXPECT_LT(knee, 5.0) << "left knee flexion differs from the retarget by " << knee << " deg RMS";
  EXPECT_LT(hip, 1.5) << "hip-line/thigh angle differs from the retarget by " << hip << " deg RMS";
}

TEST(AsfAmcWriter, AsfAndAmcRoundTripExactly) {
  const Skeleton s = read_asf(fixture("asf/tiny.asf"));
  const Motion m = read_amc(fixture("amc/tiny.amc"), s);
  ASSERT_TRUE(is_asf_compatible(s));
  const std::string asf_text = format_asf(s);
  const Skeleton s2 = parse_asf(asf_text, "written.asf");
  ASSERT_EQ(s2.num_joints(), s.num_joints());
  for (int j = 0; j < s.num_joints(); ++j) {
    const Joint &a = s.joint(j), &b = s2.joint(j);
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.channels, b.channels) << a.name;
    EXPECT_EQ(a.composition, b.composition) << a.name;
    EXPECT_LT((a.offset - b.offset).norm(), 1e-8) << a.name;
    EXPECT_LT((a.dof_frame - b.dof_frame).norm(), 1e-12) << a.name;
    for (size_t c = 0; c < a.limits.size(); ++c) {
      EXPECT_EQ(std::isinf(a.limits[c].lower), std::isinf(b.limits[c].lower)) << a.name;
      if (!std::isinf(a.limits[c].lower)) EXPECT_NEAR(a.limits[c].lower, b.limits[c].lower, 1e-12) << a.name;
    }
  }
  EXPECT_NEAR(s2.source_length_unit_mm, s.source_length_unit_mm, 1e-12);
  const Motion m2 = parse_amc(format_amc(m), s2, "written.amc");
  ASSERT_EQ(m2.num_frames(), m.num_frames());
  EXPECT_LT((m2.frames - m.frames).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(testing::max_position_error(m, m2), 1e-8);

  const auto dir = testing::temp_dir("io_asf_write");
  write_asf(dir / "t.asf", s);
  write_amc(dir / "t.amc", m);
  EXPECT_EQ(read_file(dir / "t.asf"), asf_text);
  EXPECT_EQ(read_amc(dir / "t.amc", read_asf(dir / "t.asf")).num_frames(), 3);
  std::filesystem::remove_all(dir);
}

TEST(AsfAmcWriter, RealAsfRoundTripsThroughTheWriter) {
  PRIORTRACK_DATA_OR_SKIP(asf, "cmu/49/49.asf");
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/49/49_20.amc");
  const Motion m = read_amc(amc, read_asf(asf));
  const Skeleton s2 = parse_asf(format_asf(m.skeleton), "49_written.asf");
  const Motion m2 = parse_amc(format_amc(m), s2, "49_written.amc");
  // 12 significant digits: values exact to ~1e-10 of a degree.
  EXPECT_LT((m2.frames - m.frames).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(testing::max_position_error(m, m2, 7), 1e-6);
}

TEST(AsfAmcWriter, IncompatibleSkeletonIsRefusedWithAReason) {
  Skeleton s;
  s.name = "bvh_like";
  Joint hips;
  hips.name = "Hips";
  hips.channels = {Channel::Xrotation};
  s.add_joint(hips);
  Joint left, right;
  left.name = "LeftUpLeg";
  left.parent = 0;
  left.offset = Eigen::Vector3d(100, 0, 0);
  right.name = "RightUpLeg";
  right.parent = 0;
  right.offset = Eigen::Vector3d(-100, 0, 0);
  s.add_joint(left);
  s.add_joint(right);
  std::string why;
  EXPECT_FALSE(is_asf_compatible(s, &why));
  EXPECT_NE(why.find("LeftUpLeg"), std::string::npos) << why;
  EXPECT_NE(why.find("root"), std::string::npos) << why;
  EXPECT_THROW(format_asf(s), InvalidArgument);
  Motion m;
  m.skeleton = s;
  m.frames = FrameMatrix::Zero(1, s.num_dofs());
  EXPECT_THROW(format_amc(m), InvalidArgument);
}

}  // namespace
}  // namespace priortrack
