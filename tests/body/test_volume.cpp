// The volumetric body (body/volume.h): default metaballs from the keypoints, the field of eqs.
// 4.10-4.13 and its level set, JSON, every derivative (point, DOFs, proportions, ray
// distances) against central differences through the one shared cost checker, and the
// silhouette / depth images against analytic ellipses and ray intersections.
#include <ceres/cost_function.h>
#include <ceres/sized_cost_function.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "priortrack/body/volume.h"
#include "priortrack/core/error.h"
#include "support/cost_jacobians.h"
#include "support/test_support.h"
#include "test_kinematics_skeletons.h"

namespace priortrack {
namespace {

using testing::asf_axis;
using testing::make_joint;

// A whole ASF-named body (both sides, every keypoint), with ASF-style DOF frames.
Skeleton full_asf_body() {
  using C = Channel;
  const std::vector<Channel> rxyz = {C::Xrotation, C::Yrotation, C::Zrotation};
  const std::vector<int> zyx = {2, 1, 0};
  Skeleton s;
  s.name = "full_asf";
  s.source = SkeletonSource::Asf;
  s.add_joint(make_joint("root", -1, Eigen::Vector3d(10, 950, -20),
                         {C::Xposition, C::Yposition, C::Zposition, C::Xrotation, C::Yrotation, C::Zrotation}, {5, 4, 3}));
  for (int side = 0; side < 2; ++side) {
    const double x = side == 0 ? 1.0 : -1.0;
    const std::string p = side == 0 ? "l" : "r";
    const int hip = s.add_joint(make_joint(p + "hipjoint", 0, Eigen::Vector3d(0, 0, 0), {}, {}, asf_axis(0, 0, 0)));
    const int femur = s.add_joint(make_joint(p + "femur", hip, Eigen::Vector3d(x * 100, -90, 30), rxyz, zyx, asf_axis(0, 0, x * 20)));
    const int tibia = s.add_joint(make_joint(p + "tibia", femur, Eigen::Vector3d(x * 130, -380, 0), {C::Xrotation}, {}, asf_axis(0, 0, x * 20)));
    const int foot = s.add_joint(make_joint(p + "foot", tibia, Eigen::Vector3d(x * 140, -390, 0), {C::Xrotation, C::Zrotation}, {1, 0},
                                            asf_axis(-90, 0, x * 20)));
    const int toes = s.add_joint(make_joint(p + "toes", foot, Eigen::Vector3d(x * 9, -30, 110), {C::Xrotation}, {}, asf_axis(-90, 0, x * 20)));
    s.add_joint(make_joint(p + "toes_end", toes, Eigen::Vector3d(0, 0, 55), {}));
  }
  const int lowerback = s.add_joint(make_joint("lowerback", 0, Eigen::Vector3d(0.3, 0.2, -0.1), rxyz, zyx, asf_axis(0, 0, 0)));
  const int upperback = s.add_joint(make_joint("upperback", lowerback, Eigen::Vector3d(1, 125, -4), rxyz, zyx, asf_axis(3, 0, 0)));
  const int thorax = s.add_joint(make_joint("thorax", upperback, Eigen::Vector3d(2, 125, -8), rxyz, zyx, asf_axis(5, -3, 2)));
  const int lowerneck = s.add_joint(make_joint("lowerneck", thorax, Eigen::Vector3d(2, 125, -8), rxyz, zyx, asf_axis(-10, 0, 0)));
  const int upperneck = s.add_joint(make_joint("upperneck", lowerneck, Eigen::Vector3d(-7, 80, 15), rxyz, zyx, asf_axis(0, 0, 0)));
  const int head = s.add_joint(make_joint("head", upperneck, Eigen::Vector3d(10, 82, -18), rxyz, zyx, asf_axis(10, 0, 0)));
  s.add_joint(make_joint("head_end", head, Eigen::Vector3d(4, 86, -8), {}));
  for (int side = 0; side < 2; ++side) {
    const double x = side == 0 ? 1.0 : -1.0;
    const std::string p = side == 0 ? "l" : "r";
    const int clav = s.add_joint(make_joint(p + "clavicle", thorax, Eigen::Vector3d(2, 125, -8), {C::Yrotation, C::Zrotation}, {1, 0},
                                            asf_axis(0, 0, x * -30)));
    const int hum = s.add_joint(make_joint(p + "humerus", clav, Eigen::Vector3d(x * 185, 48, 3), rxyz, zyx, asf_axis(0, 0, x * 90)));
    const int rad = s.add_joint(make_joint(p + "radius", hum, Eigen::Vector3d(x * 285, 0, 0), {C::Xrotation}, {}, asf_axis(0, 0, x * 90)));
    const int wrist = s.add_joint(make_joint(p + "wrist", rad, Eigen::Vector3d(x * 190, 0, 0), {C::Yrotation}, {}, asf_axis(0, 0, x * 90)));
    const int hand = s.add_joint(make_joint(p + "hand", wrist, Eigen::Vector3d(x * 95, 0, 0), {C::Zrotation, C::Xrotation}, {1, 0},
                                            asf_axis(0, 0, x * 90)));
    s.add_joint(make_joint(p + "hand_end", hand, Eigen::Vector3d(x * 60, 0, 0), {}));
  }
  return s;
}

Eigen::VectorXd walk_like_dofs(const Skeleton& s, std::mt19937& rng, double amplitude = 0.35) {
  std::normal_distribution<double> g(0.0, amplitude);
  Eigen::VectorXd q(s.num_dofs());
  for (int d = 0; d < s.num_dofs(); ++d) {
    const auto [j, c] = s.dof_owner(d);
    q[d] = is_rotation(s.joint(j).channels[static_cast<size_t>(c)]) ? g(rng) : 300.0 * g(rng);
  }
  return q;
}

BodyProportions random_proportions(std::mt19937& rng) {
  std::uniform_real_distribution<double> f(0.85, 1.15);
  BodyProportions p;
  p.scale = f(rng);
  for (double& x : p.factor) x = f(rng);
  return p;
}

// A scalar function of (DOFs, proportions) with its analytic Jacobians, as a Ceres cost so the
// one shared checker (EXPECT_COST_JACOBIANS) compares it with central differences.
class VolumeCost final : public ceres::CostFunction {
 public:
  using Fn = std::function<double(VolumeKinematics&, Eigen::RowVectorXd*, ProportionRow*)>;
  VolumeCost(VolumeKinematics* vk, Fn fn) : vk_(vk), fn_(std::move(fn)) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(vk->base_skeleton().num_dofs());
    mutable_parameter_block_sizes()->push_back(kNumVolumeProportionParams);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int n = vk_->base_skeleton().num_dofs();
    BodyProportions p;
    p.scale = parameters[1][0];
    for (int k = 0; k < kNumBodySegments; ++k) p.factor[static_cast<size_t>(k)] = parameters[1][1 + k];
    vk_->set_proportions(p);
    vk_->update(Eigen::Map<const Eigen::VectorXd>(parameters[0], n));
    Eigen::RowVectorXd J_dofs;
    ProportionRow J_prop;
    const bool want_dofs = jacobians && jacobians[0], want_prop = jacobians && jacobians[1];
    residuals[0] = fn_(*vk_, want_dofs ? &J_dofs : nullptr, want_prop ? &J_prop : nullptr);
    if (want_dofs) Eigen::Map<Eigen::RowVectorXd>(jacobians[0], n) = J_dofs;
    if (want_prop) {
      Eigen::Map<ProportionRow> out(jacobians[1]);
      out = J_prop;
    }
    return true;
  }

 private:
  VolumeKinematics* vk_;
  Fn fn_;
};

Eigen::VectorXd proportion_block(const BodyProportions& p) {
  Eigen::VectorXd v(kNumVolumeProportionParams);
  v[0] = p.scale;
  for (int k = 0; k < kNumBodySegments; ++k) v[1 + k] = p.factor[static_cast<size_t>(k)];
  return v;
}

// A point near metaball i of the posed volume: its centre plus `reach` times a random
// direction scaled by the radii (reach 1: on its surface).
Eigen::Vector3d point_near(const PosedMetaball& m, std::mt19937& rng, double reach) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Vector3d dir(g(rng), g(rng), g(rng));
  dir.normalize();
  return m.center + m.rotation * (reach * dir.cwiseProduct(m.radii));
}

TEST(BodyVolume, PartNamesRoundTrip) {
  for (int b = 0; b < kNumBodyParts; ++b) {
    const auto part = static_cast<BodyPart>(b);
    EXPECT_EQ(parse_body_part(body_part_name(part)), part) << body_part_name(part);
  }
  EXPECT_EQ(parse_body_part("Left-Thigh"), BodyPart::LeftThigh);
  EXPECT_FALSE(parse_body_part("tail").has_value());
}

TEST(BodyVolume, DefaultBodyHasEveryPartAndCoversTheBones) {
  const Skeleton s = full_asf_body();
  const BodyVolume v = default_body_volume(s);
  std::string why;
  ASSERT_TRUE(v.IsValid(s, &why)) << why;
  const auto parts = v.part_metaballs();
  for (int b = 0; b < kNumBodyParts; ++b)
    EXPECT_FALSE(parts[static_cast<size_t>(b)].empty()) << "no metaball for " << body_part_name(static_cast<BodyPart>(b));
  EXPECT_EQ(parts[static_cast<size_t>(BodyPart::LeftThigh)].size(), 3u) << "three metaballs along a long bone";
  // At random poses, every point of every bone between two keypoints lies inside the skin of
  // its part (the bones are the metaballs' axes) and the joints are inside the union.
  VolumeKinematics vk(s, v);
  std::mt19937 rng(11);
  const SkeletonKeypoints kp = resolve_keypoints(s);
  for (int trial = 0; trial < 3; ++trial) {
    const PosedVolume& posed = vk.update(walk_like_dofs(s, rng));
    struct Bone { Keypoint a, b; BodyPart part; };
    const Bone bones[] = {{Keypoint::LeftHip, Keypoint::LeftKnee, BodyPart::LeftThigh},
                          {Keypoint::RightKnee, Keypoint::RightAnkle, BodyPart::RightShin},
                          {Keypoint::LeftShoulder, Keypoint::LeftElbow, BodyPart::LeftUpperArm},
                          {Keypoint::RightElbow, Keypoint::RightWrist, BodyPart::RightLowerArm}};
    for (const Bone& bone : bones) {
      const Eigen::Vector3d a = vk.workspace().world_p_joint[static_cast<size_t>(kp[bone.a])];
      const Eigen::Vector3d b = vk.workspace().world_p_joint[static_cast<size_t>(kp[bone.b])];
      for (double t = 0.05; t < 0.96; t += 0.05) {
        const Eigen::Vector3d p = a + t * (b - a);
        EXPECT_GT(posed.part_field(bone.part, p), posed.level)
            << body_part_name(bone.part) << " at " << t << " of the bone is outside its skin, trial " << trial;
      }
    }
    for (Keypoint k : all_keypoints()) {
      if (!kp.has(k)) continue;
      const Eigen::Vector3d p = vk.workspace().world_p_joint[static_cast<size_t>(kp[k])];
      double best = 1e9;
      for (const PosedMetaball& m : posed.metaballs) best = std::min(best, m.algebraic_distance(p));
      EXPECT_LT(best, 1.0) << keypoint_name(k) << " outside the volume, trial " << trial;
    }
  }
}

TEST(BodyVolume, RefusesSkeletonsWithoutHipsOrShoulders) {
  Skeleton s;
  s.name = "stick";
  s.add_joint(make_joint("a", -1, Eigen::Vector3d::Zero(), {Channel::Xrotation}));
  s.add_joint(make_joint("b", 0, Eigen::Vector3d(0, 100, 0), {Channel::Xrotation}));
  EXPECT_THROW(default_body_volume(s), InvalidArgument);
  BodyVolumeOptions bad;
  bad.metaballs_per_long_bone = 0;
  EXPECT_THROW(default_body_volume(full_asf_body(), bad), InvalidArgument);
}

TEST(BodyVolume, IsolatedMetaballLevelSetIsItsEllipsoid) {
  // b_i = C exp(a_i): h = C exactly where d = 1, above inside, below outside, for any a_i.
  std::mt19937 rng(3);
  for (double sharpness : {0.5, 2.0, 4.0, 9.0}) {
    BodyVolume v;
    v.level = 0.7;
    Metaball m;
    m.joint = 0;
    m.part = BodyPart::Head;
    m.center = Eigen::Vector3d(10, 20, 30);
    m.rotation = so3_exp(Eigen::Vector3d(0.3, -0.5, 0.9));
    m.radii = Eigen::Vector3d(120, 60, 35);
    m.sharpness = sharpness;
    v.metaballs.push_back(m);
    std::vector<Eigen::Isometry3d> frames(1, Eigen::Isometry3d::Identity());
    frames[0].translation() = Eigen::Vector3d(100, -50, 2000);
    frames[0].linear() = so3_exp(Eigen::Vector3d(-0.2, 0.4, 0.1));
    const PosedVolume posed = pose_volume(v, frames);
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3d on = point_near(posed.metaballs[0], rng, 1.0);
      EXPECT_NEAR(posed.part_field(BodyPart::Head, on), 0.7, 1e-12) << "sharpness " << sharpness << " point " << k;
      EXPECT_NEAR(posed.stereo_residual(on), 0.0, 1e-12);
      EXPECT_GT(posed.part_field(BodyPart::Head, point_near(posed.metaballs[0], rng, 0.9)), 0.7);
      EXPECT_LT(posed.part_field(BodyPart::Head, point_near(posed.metaballs[0], rng, 1.1)), 0.7);
    }
  }
}

TEST(BodyVolume, AttachmentPicksTheNearestSkin) {
  // Eq. 4.13 attaches a point to the part whose field is nearest the level: a point on a
  // part's skin, away from every other part, belongs to that part (its own centre does not:
  // h there is ~e^a C, far from C).
  const Skeleton s = full_asf_body();
  VolumeKinematics vk(s, default_body_volume(s));
  std::mt19937 rng(23);
  const PosedVolume& posed = vk.update(walk_like_dofs(s, rng, 0.2));
  for (int b = 0; b < kNumBodyParts; ++b) {
    const auto part = static_cast<BodyPart>(b);
    int checked = 0;
    for (int i : posed.part_metaballs[static_cast<size_t>(b)])
      for (int k = 0; k < 30; ++k) {
        const Eigen::Vector3d p = point_near(posed.metaballs[static_cast<size_t>(i)], rng, 1.0);
        const double own = posed.part_field(part, p);
        double others = 0;
        for (int o = 0; o < kNumBodyParts; ++o)
          if (o != b) others = std::max(others, posed.part_field(static_cast<BodyPart>(o), p));
        if (own > 1.5 * posed.level || others > 0.5 * posed.level) continue;
        ++checked;
        EXPECT_EQ(posed.attached_part(p), part) << body_part_name(part) << " skin point " << k;
        BodyPart got = BodyPart::Torso;
        EXPECT_NEAR(posed.stereo_residual(p, &got), own - posed.level, 1e-12);
        EXPECT_EQ(got, part);
      }
    EXPECT_GT(checked, 0) << body_part_name(part) << ": no isolated skin point found, the test checked nothing";
    EXPECT_NE(posed.attached_part(posed.metaballs[static_cast<size_t>(posed.part_metaballs[static_cast<size_t>(b)][0])].center),
              std::nullopt);
  }
}

TEST(BodyVolume, JsonRoundTripsAndNamesBadJoints) {
  const Skeleton s = full_asf_body();
  const BodyVolume v = default_body_volume(s);
  const std::string text = format_body_volume_json(v, s);
  const BodyVolume back = parse_body_volume_json(text, "v.json", s);
  ASSERT_EQ(back.metaballs.size(), v.metaballs.size());
  // Written per part: compare as sets in part order.
  const auto a = v.part_metaballs(), b = back.part_metaballs();
  for (int p = 0; p < kNumBodyParts; ++p) {
    ASSERT_EQ(a[static_cast<size_t>(p)].size(), b[static_cast<size_t>(p)].size());
    for (size_t k = 0; k < a[static_cast<size_t>(p)].size(); ++k) {
      const Metaball& x = v.metaballs[static_cast<size_t>(a[static_cast<size_t>(p)][k])];
      const Metaball& y = back.metaballs[static_cast<size_t>(b[static_cast<size_t>(p)][k])];
      EXPECT_EQ(x.joint, y.joint);
      EXPECT_EQ(x.segment, y.segment);
      EXPECT_EQ(x.center, y.center) << "exact round trip";
      EXPECT_EQ(x.radii, y.radii);
      EXPECT_EQ(x.rotation, y.rotation);
    }
  }
  // An unknown joint: the file, the line of the name, the name.
  std::string bad = text;
  const auto at = bad.find("\"lfemur\"");
  ASSERT_NE(at, std::string::npos);
  bad.replace(at, 8, "\"lfemurX\"");
  const int line = 1 + static_cast<int>(std::count(bad.begin(), bad.begin() + static_cast<long>(at), '\n'));
  try {
    parse_body_volume_json(bad, "v.json", s);
    FAIL() << "unknown joint accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), line);
    EXPECT_NE(std::string(e.what()).find("lfemurX"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("v.json"), std::string::npos) << e.what();
  }
  std::string bad_part = text;
  bad_part.replace(bad_part.find("\"left_thigh\""), 12, "\"left_wing\"");
  EXPECT_THROW(parse_body_volume_json(bad_part, "v.json", s), ParseError);
  EXPECT_THROW(parse_body_volume_json("{\"format\": \"priortrack-body-volume\", \"version\": 1, \"parts\": [", "v.json", s),
               ParseError);
  // Files: atomic write, read back.
  const auto dir = testing::temp_dir("volume_json");
  write_body_volume(dir / "v.json", v, s);
  EXPECT_EQ(read_body_volume(dir / "v.json", s).metaballs.size(), v.metaballs.size());
  EXPECT_THROW(read_body_volume(dir / "missing.json", s), IoError);
}

TEST(BodyVolume, ScaledVolumeFollowsTheRescaledSkeleton) {
  // The bones of the rescaled skeleton stay inside their parts' skins.
  const Skeleton s = full_asf_body();
  BodyProportions p;
  p.scale = 1.1;
  p.factor[static_cast<size_t>(BodySegment::Thigh)] = 1.3;
  VolumeKinematics vk(s, default_body_volume(s), p);
  const PosedVolume& posed = vk.update(Eigen::VectorXd::Zero(s.num_dofs()));
  const SkeletonKeypoints kp = resolve_keypoints(s);
  const Eigen::Vector3d hip = vk.workspace().world_p_joint[static_cast<size_t>(kp[Keypoint::LeftHip])];
  const Eigen::Vector3d knee = vk.workspace().world_p_joint[static_cast<size_t>(kp[Keypoint::LeftKnee])];
  for (double t = 0.05; t < 0.96; t += 0.1)
    EXPECT_GT(posed.part_field(BodyPart::LeftThigh, hip + t * (knee - hip)), posed.level) << "t " << t;
}

// h^b in the point p (one block of 3).
class PointFieldCost final : public ceres::SizedCostFunction<1, 3> {
 public:
  PointFieldCost(const PosedVolume* volume, BodyPart part) : volume_(volume), part_(part) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Vector3d p = Eigen::Map<const Eigen::Vector3d>(parameters[0]);
    Eigen::Vector3d J;
    residuals[0] = volume_->part_field(part_, p, jacobians && jacobians[0] ? &J : nullptr);
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::RowVector3d> out(jacobians[0]);
      out = J.transpose();
    }
    return true;
  }

 private:
  const PosedVolume* volume_;
  BodyPart part_;
};

TEST(BodyVolumeJacobians, FieldGradientInThePoint) {
  const Skeleton s = full_asf_body();
  VolumeKinematics vk(s, default_body_volume(s));
  std::mt19937 rng(5);
  const PosedVolume& posed = vk.update(walk_like_dofs(s, rng));
  for (int b = 0; b < kNumBodyParts; ++b) {
    const auto part = static_cast<BodyPart>(b);
    const int i = posed.part_metaballs[static_cast<size_t>(b)][0];
    for (double reach : {0.6, 1.0, 1.3}) {
      const Eigen::Vector3d p = point_near(posed.metaballs[static_cast<size_t>(i)], rng, reach);
      PointFieldCost cost(&posed, part);
      // Points ~1 m from the origin: a step of 1e-7 x |p| ~ 0.1 um keeps truncation below 1e-6.
      EXPECT_TRUE(testing::cost_jacobians_match(cost, {Eigen::VectorXd(p)}, testing::CostJacobianCheck{1e-6, 1e-7}))
          << body_part_name(part) << " reach " << reach;
    }
  }
}

TEST(BodyVolumeJacobians, SubtreeTwistsChainLikeTheDofs) {
  // A rotation of the root about a world axis through the root: d h / d angle from the
  // subtree sums equals the central difference of the rotated body.
  const Skeleton s = full_asf_body();
  VolumeKinematics vk(s, default_body_volume(s));
  std::mt19937 rng(29);
  const PosedVolume& posed = vk.update(walk_like_dofs(s, rng));
  const Eigen::Vector3d p = point_near(posed.metaballs[5], rng, 0.95);
  VolumeGradient g;
  g.reset(s.num_joints());
  const double h0 = posed.part_field(posed.metaballs[5].part, p, nullptr, &g);
  const Eigen::Matrix<double, 6, Eigen::Dynamic> S = subtree_twists(g, s);
  const Eigen::Vector3d a = Eigen::Vector3d(0.3, 1.0, -0.2).normalized(), pivot = posed.world_T_joint[0].translation();
  const double analytic = S.col(0).head<3>().dot(a) + S.col(0).tail<3>().dot(pivot.cross(a));
  auto rotated = [&](double angle) {
    Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
    turn.linear() = Eigen::AngleAxisd(angle, a).toRotationMatrix();
    turn.translation() = pivot - turn.linear() * pivot;
    std::vector<Eigen::Isometry3d> frames = posed.world_T_joint;
    for (auto& f : frames) f = turn * f;
    BodyVolume scaled = vk.base_volume();
    return pose_volume(scaled, frames).part_field(posed.metaballs[5].part, p);
  };
  const double numeric = (rotated(1e-6) - rotated(-1e-6)) / 2e-6;
  EXPECT_GT(std::abs(analytic), 1e-3) << "the test point must be sensitive to the turn";
  EXPECT_NEAR(analytic, numeric, 1e-6 * std::max(1.0, std::abs(numeric)));
  EXPECT_NEAR(h0, rotated(0.0), 1e-12);
  VolumeGradient wrong;
  wrong.reset(3);
  EXPECT_THROW(subtree_twists(wrong, s), InvalidArgument);
}

TEST(BodyVolumeJacobians, PartFieldAndStereoResidualInDofsAndProportions) {
  const Skeleton s = full_asf_body();
  VolumeKinematics vk(s, default_body_volume(s));
  std::mt19937 rng(7);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = walk_like_dofs(s, rng);
    const BodyProportions p = random_proportions(rng);
    vk.set_proportions(p);
    const PosedVolume& posed = vk.update(q);
    for (int b = 0; b < kNumBodyParts; b += 2) {
      const auto part = static_cast<BodyPart>(b);
      const auto& ids = posed.part_metaballs[static_cast<size_t>(b)];
      const Eigen::Vector3d point = point_near(posed.metaballs[static_cast<size_t>(ids[ids.size() / 2])], rng, 0.9);
      VolumeCost field(&vk, [part, point](VolumeKinematics& v, Eigen::RowVectorXd* Jd, ProportionRow* Jp) {
        return v.part_field(part, point, nullptr, Jd, Jp);
      });
      EXPECT_COST_JACOBIANS(field, {q, proportion_block(p)}, 1e-6)
          << "part field " << body_part_name(part) << " trial " << trial;
      VolumeCost stereo(&vk, [point](VolumeKinematics& v, Eigen::RowVectorXd* Jd, ProportionRow* Jp) {
        return v.stereo_residual(point, nullptr, Jd, Jp);
      });
      EXPECT_COST_JACOBIANS(stereo, {q, proportion_block(p)}, 1e-6)
          << "stereo residual near " << body_part_name(part) << " trial " << trial;
      vk.set_proportions(p);
      vk.update(q);
    }
  }
}

TEST(BodyVolumeJacobians, RayDistancesInDofsAndProportions) {
  const Skeleton s = full_asf_body();
  VolumeKinematics vk(s, default_body_volume(s));
  std::mt19937 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  int outside = 0;
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = walk_like_dofs(s, rng);
    const BodyProportions p = random_proportions(rng);
    vk.set_proportions(p);
    const PosedVolume& posed = vk.update(q);
    const Eigen::Vector3d origin = posed.metaballs[0].center + Eigen::Vector3d(400 * g(rng), 300 * g(rng), 4000);
    for (size_t i = 0; i < posed.metaballs.size(); i += 4) {
      // Rays aimed past a metaball (reach 1.4: they miss it), and one from inside the body.
      const Eigen::Vector3d target = point_near(posed.metaballs[i], rng, 1.4);
      const Eigen::Vector3d u = (target - origin).normalized();
      vk.set_proportions(p);
      vk.update(q);
      if (vk.posed().line_of_sight_distance(origin, u) > 0) ++outside;
      VolumeCost ray(&vk, [origin, u](VolumeKinematics& v, Eigen::RowVectorXd* Jd, ProportionRow* Jp) {
        return v.ray_distance(origin, u, Jd, Jp);
      });
      EXPECT_COST_JACOBIANS(ray, {q, proportion_block(p)}, 1e-6) << "ray distance past metaball " << i << " trial " << trial;
      VolumeCost los(&vk, [origin, u](VolumeKinematics& v, Eigen::RowVectorXd* Jd, ProportionRow* Jp) {
        return v.line_of_sight_distance(origin, u, Jd, Jp);
      });
      EXPECT_COST_JACOBIANS(los, {q, proportion_block(p)}, 1e-6) << "line of sight past metaball " << i << " trial " << trial;
    }
    // From inside a metaball the closest approach is at t = 0 (the clamped case).
    vk.set_proportions(p);
    vk.update(q);
    const Eigen::Vector3d inside = point_near(vk.posed().metaballs[3], rng, 0.5);
    VolumeCost clamped(&vk, [inside](VolumeKinematics& v, Eigen::RowVectorXd* Jd, ProportionRow* Jp) {
      return v.ray_distance(inside, Eigen::Vector3d(0.6, 0.0, 0.8), Jd, Jp);
    });
    EXPECT_COST_JACOBIANS(clamped, {q, proportion_block(p)}, 1e-6) << "ray from inside, trial " << trial;
  }
  EXPECT_GT(outside, 6) << "most test rays must miss the body, or the line-of-sight check is vacuous";
}

// d_min of one metaball in its centre and M (entries independent), the closed form of t*.
// The M block is 1e4 M (mm^-2 entries ~1e-4 would make the checker's unit-floored step a 1%
// change of M).
class MetaballRayCost final : public ceres::SizedCostFunction<1, 3, 9> {
 public:
  MetaballRayCost(Eigen::Vector3d o, Eigen::Vector3d u) : o_(std::move(o)), u_(std::move(u)) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    PosedMetaball m;
    m.center = Eigen::Map<const Eigen::Vector3d>(parameters[0]);
    m.M = 1e-4 * Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(parameters[1]);
    Eigen::Vector3d Jc;
    Eigen::Matrix3d JM;
    residuals[0] = m.ray_distance(o_, u_, nullptr, &Jc, &JM);
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::RowVector3d> out(jacobians[0]);
      out = Jc.transpose();
    }
    if (jacobians && jacobians[1]) {
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> out(jacobians[1]);
      out = 1e-4 * JM;
    }
    return true;
  }

 private:
  Eigen::Vector3d o_, u_;
};

TEST(BodyVolumeJacobians, MetaballRayDistanceInCentreAndShape) {
  std::mt19937 rng(13);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Matrix3d R = so3_exp(Eigen::Vector3d(g(rng), g(rng), g(rng)));
    const Eigen::Vector3d r(80 + 40 * std::abs(g(rng)), 50, 30);
    const Eigen::Matrix3d M = R * r.cwiseAbs2().cwiseInverse().asDiagonal() * R.transpose();
    const Eigen::Vector3d c(100 * g(rng), 100 * g(rng), 3000);
    // trial even: the ray passes the metaball (interior t*); odd: it points away (t* = 0).
    const Eigen::Vector3d o(0, 0, 0);
    Eigen::Vector3d u = (c + Eigen::Vector3d(200 * g(rng), 200 * g(rng), 0)).normalized();
    if (trial % 2) u = -u;
    MetaballRayCost cost(o, u);
    Eigen::VectorXd Mv(9);
    for (int k = 0; k < 9; ++k) Mv[k] = 1e4 * M(k / 3, k % 3);
    EXPECT_COST_JACOBIANS(cost, {Eigen::VectorXd(c), Mv}, 1e-6) << "metaball ray trial " << trial;
    // And the closed form is the minimum over a fine search.
    PosedMetaball m;
    m.center = c;
    m.M = M;
    double t = 0;
    const double d = m.ray_distance(o, u, &t);
    double brute = 1e300;
    for (double s = 0; s < 6000; s += 0.5) brute = std::min(brute, m.algebraic_distance(o + s * u));
    EXPECT_LE(d, brute + 1e-9) << "trial " << trial;
    EXPECT_NEAR(d, brute, 1e-3 * std::max(1.0, brute)) << "trial " << trial;
  }
}

// ---- images --------------------------------------------------------------------------------------

PinholeCamera test_camera(int w, int h) {
  PinholeCamera c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = 0.9 * w;
  c.cx = w / 2.0;
  c.cy = h / 2.0;
  c.camera_R_world = so3_exp(Eigen::Vector3d(0.05, -0.1, 0.02));
  c.camera_t_world = Eigen::Vector3d(30, -20, 3000);
  return c;
}

PosedVolume single(const Eigen::Vector3d& center_world, const Eigen::Matrix3d& R, const Eigen::Vector3d& radii) {
  BodyVolume v;
  Metaball m;
  m.joint = 0;
  m.part = BodyPart::Torso;
  m.center = center_world;
  m.rotation = R;
  m.radii = radii;
  v.metaballs.push_back(m);
  return pose_volume(v, std::vector<Eigen::Isometry3d>(1, Eigen::Isometry3d::Identity()));
}

// Area (px^2) of the ellipse the metaball projects to: the outline conic C = (C*)^-1 with
// C* = K (M^-1 - c c^T) K^T in the camera frame; (x - x0)^T A (x - x0) = k.
double analytic_projected_area(const PosedMetaball& m, const PinholeCamera& cam) {
  const Eigen::Vector3d c = cam.to_camera(m.center);
  const Eigen::Matrix3d Mc = cam.camera_R_world * m.M * cam.camera_R_world.transpose();
  const Eigen::Matrix3d K = cam.intrinsics();
  Eigen::Matrix3d C = (K * (Mc.inverse() - c * c.transpose()) * K.transpose()).inverse();
  if (C(0, 0) < 0) C = -C;
  const Eigen::Matrix2d A = C.topLeftCorner<2, 2>();
  const Eigen::Vector2d b = C.topRightCorner<2, 1>();
  const double k = b.dot(A.inverse() * b) - C(2, 2);
  return std::numbers::pi * k / std::sqrt(A.determinant());
}

TEST(VolumeImage, SilhouetteAreaIsTheProjectedEllipse) {
  std::mt19937 rng(17);
  std::normal_distribution<double> g(0.0, 1.0);
  const PinholeCamera cam = test_camera(320, 240);
  for (int trial = 0; trial < 8; ++trial) {
    const Eigen::Matrix3d R = so3_exp(Eigen::Vector3d(g(rng), g(rng), g(rng)));
    const Eigen::Vector3d r(300 + 100 * std::abs(g(rng)), 180, 120);
    const Eigen::Vector3d c(250 * g(rng), 150 * g(rng), 200 * g(rng));
    const PosedVolume v = single(c, R, r);
    const VolumeImage img = project_volume(v, cam);
    const double expected = analytic_projected_area(v.metaballs[0], cam);
    ASSERT_GT(expected, 500) << "trial " << trial << ": the test ellipse must be large enough to measure";
    // Pixel-centre sampling: the error is of the order of the perimeter's pixels, well under 2%.
    EXPECT_NEAR(static_cast<double>(img.area()), expected, 0.02 * expected) << "trial " << trial;
    // The bounding box clips nothing: a brute-force pass over the whole image agrees.
    long long brute = 0;
    const Eigen::Vector3d o = cam.center_world();
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        const Eigen::Vector3d d = cam.camera_R_world.transpose() *
                                  Eigen::Vector3d((x + 0.5 - cam.cx) / cam.fx, (y + 0.5 - cam.cy) / cam.fy, 1.0);
        brute += v.metaballs[0].intersect(o, d).has_value();
      }
    EXPECT_EQ(img.area(), brute) << "trial " << trial << ": pixels lost outside the projected bounds";
  }
  // A sphere on the optical axis: a disc of radius f r / sqrt(Z^2 - r^2).
  PinholeCamera axis = cam;
  axis.camera_R_world.setIdentity();
  axis.camera_t_world = Eigen::Vector3d(0, 0, 2500);
  const VolumeImage disc = project_volume(single(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Constant(200)), axis);
  const double rho = axis.fx * 200 / std::sqrt(2500.0 * 2500.0 - 200.0 * 200.0);
  EXPECT_NEAR(static_cast<double>(disc.area()), std::numbers::pi * rho * rho, 0.01 * std::numbers::pi * rho * rho);
}

TEST(VolumeImage, DepthIsTheRayIntersection) {
  const Skeleton s = full_asf_body();
  VolumeKinematics vk(s, default_body_volume(s));
  std::mt19937 rng(19);
  const PosedVolume& posed = vk.update(walk_like_dofs(s, rng, 0.2));
  PinholeCamera cam = test_camera(160, 120);
  cam.fx = cam.fy = 220;
  cam.camera_R_world = Eigen::Matrix3d::Identity() * Eigen::Vector3d(1, -1, -1).asDiagonal();  // looks down -Z, +Y up
  cam.camera_t_world = Eigen::Vector3d(0, 950, 4000);
  const VolumeImage img = project_volume(posed, cam);
  ASSERT_GT(img.area(), 400) << "the body must be in view";
  const Eigen::Vector3d o = cam.center_world();
  double worst = 0;
  int parts_seen = 0;
  std::array<bool, kNumBodyParts> seen{};
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Eigen::Vector3d d = cam.camera_R_world.transpose() *
                                Eigen::Vector3d((x + 0.5 - cam.cx) / cam.fx, (y + 0.5 - cam.cy) / cam.fy, 1.0);
      const auto hit = posed.intersect(o, d);
      ASSERT_EQ(hit.has_value(), img.foreground(x, y)) << "pixel " << x << "," << y;
      if (!hit) {
        EXPECT_EQ(img.depth(y, x), 0.0f);
        EXPECT_EQ(img.part(y, x), -1);
        continue;
      }
      // d has unit camera Z, so t is the depth along +Z in mm.
      worst = std::max(worst, std::abs(static_cast<double>(img.depth(y, x)) - hit->first));
      EXPECT_EQ(img.metaball(y, x), hit->second) << "pixel " << x << "," << y;
      EXPECT_EQ(img.part(y, x), static_cast<int>(posed.metaballs[static_cast<size_t>(hit->second)].part));
      seen[static_cast<size_t>(img.part(y, x))] = true;
    }
  for (bool b : seen) parts_seen += b;
  EXPECT_LT(worst, 1e-3 * 4000) << "depth differs from the ray intersection (float rounding at 4 m is ~0.3 mm)";
  EXPECT_LT(worst, 0.5);
  EXPECT_GE(parts_seen, 10) << "a frontal view shows most parts";
}

TEST(VolumeImage, BehindTheCameraIsInvisible) {
  PinholeCamera cam = test_camera(64, 48);
  cam.camera_R_world.setIdentity();
  cam.camera_t_world = Eigen::Vector3d(0, 0, -3000);  // the metaball at world 0 is 3 m behind
  EXPECT_EQ(project_volume(single(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Constant(100)), cam).area(), 0);
  cam.camera_t_world = Eigen::Vector3d(0, 0, 0);  // the camera inside it: everything is foreground
  EXPECT_EQ(project_volume(single(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Constant(100)), cam).area(),
            64 * 48);
}

}  // namespace
}  // namespace priortrack
