// Pose-vector layouts (motion/pose_layout.h): entry names, root exclusion, constant removal
// (thesis ch. 5.1.2), encoding with continuity, decoding, the decode Jacobian chained through
// Kinematics (thesis eq. 4.9), and JSON serialization. Skeletons: tests/body/test_kinematics_skeletons.h.
#include <gtest/gtest.h>

#include <numbers>
#include <random>
#include <set>

#include "body/test_kinematics_skeletons.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "priortrack/motion/pose_layout.h"
#include "support/test_support.h"
#include "motion/motion_test_data.h"

namespace priortrack {
namespace {

using testing::kPi;
using testing::kAngular;

PoseLayoutOptions with(Parameterization p) {
  PoseLayoutOptions o;
  o.parameterization = p;
  return o;
}

// A smooth random motion: every DOF follows a sum of two sinusoids; rotations swing up to about
// +-100 deg (so Euler 3-DOF joints pass +-90 deg now and then but rarely sit on it) and the root
// travels. `hold` lists DOFs kept constant (they must be detected as such).
Motion smooth_motion(const Skeleton& s, int frames, unsigned seed, const std::set<int>& hold = {}) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Motion m;
  m.skeleton = s;
  m.source = "smooth_motion(" + std::to_string(seed) + ")";
  m.frames.resize(frames, s.num_dofs());
  for (int d = 0; d < s.num_dofs(); ++d) {
    const auto [j, c] = s.dof_owner(d);
    const bool rot = is_rotation(s.joint(j).channels[static_cast<size_t>(c)]);
    const double amp = rot ? 1.0 : 200.0, base = rot ? 0.5 * u(rng) : 100.0 * u(rng);
    const double a1 = amp * u(rng), a2 = 0.5 * amp * u(rng), w1 = 0.05 + 0.05 * std::abs(u(rng)), w2 = 0.13;
    for (int t = 0; t < frames; ++t)
      m.frames(t, d) = hold.count(d) ? base : base + a1 * std::sin(w1 * t + d) + a2 * std::cos(w2 * t + 2 * d);
  }
  return m;
}

std::string pname(Parameterization p) { return std::string(parameterization_name(p)); }

TEST(PoseLayout, EntryNamesAndRootExclusion) {
  const Skeleton s = testing::asf_like_skeleton();
  // Euler: exactly the non-root DOFs, named like the skeleton's DOFs.
  const PoseLayout euler(s, with(Parameterization::Euler));
  EXPECT_EQ(euler.full_size(), s.num_dofs() - s.joint(0).num_dofs());
  for (int i = 0; i < euler.size(); ++i) {
    const PoseEntry& e = euler.entry(i);
    EXPECT_EQ(e.name, s.dof_name(e.dof));
    EXPECT_NE(e.joint, 0) << "root excluded by default";
    EXPECT_EQ(s.find_dof(e.name), e.dof);
  }
  EXPECT_GE(euler.find("lfemur.Xrotation"), 0);
  EXPECT_EQ(euler.find("root.Xrotation"), -1);
  // ASF lfemur composes rz ry rx: the entries follow composition order.
  const int f = euler.find_full("lfemur.Zrotation");
  EXPECT_EQ(euler.full_entries()[static_cast<size_t>(f + 2)].name, "lfemur.Xrotation");

  int rotating = 0, angles = 0;
  for (int j = 1; j < s.num_joints(); ++j) {
    rotating += s.joint(j).composition.empty() ? 0 : 1;
    angles += static_cast<int>(s.joint(j).composition.size());
  }
  EXPECT_EQ(PoseLayout(s, with(Parameterization::ExpMap)).full_size(), 3 * rotating);
  EXPECT_EQ(PoseLayout(s, with(Parameterization::Quaternion)).full_size(), 4 * rotating);
  EXPECT_EQ(PoseLayout(s, with(Parameterization::CosSin)).full_size(), 2 * angles);
  EXPECT_EQ(PoseLayout(s, with(Parameterization::Positions)).full_size(), 3 * (s.num_joints() - 1));
  const PoseLayout expmap(s, with(Parameterization::ExpMap));
  EXPECT_GE(expmap.find("ltibia.ex"), 0);
  EXPECT_GE(PoseLayout(s, with(Parameterization::Quaternion)).find("lfoot.qz"), 0);
  EXPECT_GE(PoseLayout(s, with(Parameterization::CosSin)).find("lfoot.Zrotation.sin"), 0);
  EXPECT_GE(PoseLayout(s, with(Parameterization::Positions)).find("ltoes_end.py"), 0);

  // include_root adds the global DOFs: translations native, rotation encoded.
  PoseLayoutOptions o = with(Parameterization::ExpMap);
  o.include_root = true;
  const PoseLayout rooted(s, o);
  EXPECT_EQ(rooted.full_size(), expmap.full_size() + 3 + 3);
  EXPECT_GE(rooted.find("root.Xposition"), 0);
  EXPECT_GE(rooted.find("root.ez"), 0);

  // BVH: translation channels below the root are native entries.
  const Skeleton b = testing::bvh_like_skeleton();
  const PoseLayout bl(b, with(Parameterization::Quaternion));
  const int neck_x = bl.find("Neck.Xposition");
  ASSERT_GE(neck_x, 0);
  EXPECT_EQ(bl.entry(neck_x).kind, EntryKind::Translation);
  EXPECT_EQ(bl.entry(neck_x).dof, b.find_dof("Neck.Xposition"));
}

TEST(PoseLayout, RejectsInvalidOptions) {
  const Skeleton s = testing::asf_like_skeleton();
  PoseLayoutOptions o = with(Parameterization::ExpMap);
  o.heading_frame = true;  // positions only
  EXPECT_THROW(PoseLayout(s, o), InvalidArgument);
  o = with(Parameterization::Positions);
  o.heading_frame = true;
  o.include_root = true;
  EXPECT_THROW(PoseLayout(s, o), InvalidArgument);
}

TEST(PoseLayout, DetectsDropsAndRestoresConstants) {
  const Skeleton s = testing::asf_like_skeleton();
  const std::set<int> hold = {s.find_dof("lclavicle.Yrotation"), s.find_dof("lclavicle.Zrotation")};
  const Motion m = smooth_motion(s, 60, 51, hold);
  {
    PoseLayout layout(s, with(Parameterization::Euler));
    const Eigen::MatrixXd full = layout.encode_full(m);
    const std::vector<int> constant = layout.find_constant_entries(full);
    std::set<std::string> names;
    for (int f : constant) names.insert(layout.full_entries()[static_cast<size_t>(f)].name);
    EXPECT_EQ(names, (std::set<std::string>{"lclavicle.Yrotation", "lclavicle.Zrotation"}));
    layout.fit(full);
    EXPECT_EQ(layout.size(), layout.full_size() - 2);
    EXPECT_EQ(layout.find("lclavicle.Yrotation"), -1);
    EXPECT_NEAR(*layout.dropped_value(layout.find_full("lclavicle.Yrotation")), m.frames(0, *hold.begin()), 1e-15);
    // The mean is that of the kept columns; expand(reduce(.)) restores dropped values.
    const Eigen::MatrixXd reduced = layout.encode(m);
    EXPECT_LT((layout.mean() - reduced.colwise().mean().transpose()).norm(), 1e-12);
    for (int t = 0; t < m.num_frames(); t += 7)
      EXPECT_LT((layout.expand(reduced.row(t).transpose()) - full.row(t).transpose()).norm(), 1e-12) << "frame " << t;
    // Unwanted entries by name, and putting one back.
    layout.drop("head.Yrotation", 0.25);
    EXPECT_FALSE(layout.has_mean()) << "dropping changes the reduced vector: the mean is stale";
    EXPECT_EQ(layout.find("head.Yrotation"), -1);
    EXPECT_EQ(layout.expand(Eigen::VectorXd::Zero(layout.size()))[layout.find_full("head.Yrotation")], 0.25);
    layout.restore("head.Yrotation");
    EXPECT_GE(layout.find("head.Yrotation"), 0);
    EXPECT_THROW(layout.drop("nosuch.Xrotation", 0), InvalidArgument);
    EXPECT_THROW(layout.restore("nosuch"), InvalidArgument);
  }
  {
    // Exp-map of 1-DOF joints: the two off-axis components are exactly constant (0), ch. 7.1.1.
    PoseLayout layout(s, with(Parameterization::ExpMap));
    layout.fit(layout.encode_full(m));
    for (const char* name : {"ltibia.ey", "ltibia.ez", "lradius.ey", "lradius.ez", "lwrist.ex", "lwrist.ez", "ltoes.ey"}) {
      const int f = layout.find_full(name);
      ASSERT_GE(f, 0) << name;
      EXPECT_EQ(layout.dropped_value(f), std::optional<double>(0.0)) << name;
    }
    EXPECT_GE(layout.find("ltibia.ex"), 0);
    EXPECT_GE(layout.find("lwrist.ey"), 0);
  }
  {
    // Tolerance: range <= tol is constant, above is not.
    PoseLayout layout(s, with(Parameterization::Euler));
    Eigen::MatrixXd full = layout.encode_full(m);
    full.col(0).setConstant(0.3);
    full(5, 0) += 0.9e-6;
    full.col(1).setConstant(0.3);
    full(5, 1) += 1.1e-6;
    const std::vector<int> c = layout.find_constant_entries(full, 1e-6);
    EXPECT_NE(std::find(c.begin(), c.end(), 0), c.end());
    EXPECT_EQ(std::find(c.begin(), c.end(), 1), c.end());
    EXPECT_THROW(layout.find_constant_entries(full.leftCols(3)), InvalidArgument);
  }
}

TEST(PoseLayout, EncodeDecodeRoundTripPreservesPose) {
  for (const Skeleton& s : {testing::asf_like_skeleton(), testing::bvh_like_skeleton()}) {
    const Motion m = smooth_motion(s, 80, 52);
    const Kinematics fk(s);
    for (Parameterization p : kAngular) {
      PoseLayout layout(s, with(p));
      layout.fit(layout.encode_full(m));
      const Eigen::MatrixXd Y = layout.encode(m);
      ASSERT_EQ(Y.cols(), layout.size());
      // Template: frame 0 with the root moved; decoding keeps the template's root DOFs.
      Eigen::VectorXd templ = m.frame(0);
      for (int c = 0; c < s.joint(0).num_dofs(); ++c) templ[c] += 0.1;
      const FrameMatrix decoded = layout.decode_rows(Y, templ);
      for (int t = 0; t < m.num_frames(); ++t) {
        Eigen::VectorXd expected = m.frame(t);
        expected.head(s.joint(0).num_dofs()) = templ.head(s.joint(0).num_dofs());
        const Eigen::VectorXd got = decoded.row(t).transpose();
        EXPECT_LT((fk.positions(got) - fk.positions(expected)).norm(), 1e-7) << s.name << " " << pname(p) << " frame " << t;
        // Same angles up to 2 pi wherever the Euler solution is unique (not at gimbal lock).
        if (p == Parameterization::Euler || p == Parameterization::CosSin) {
          for (int d = s.joint(0).num_dofs(); d < s.num_dofs(); ++d)
            EXPECT_NEAR(wrap_angle(got[d] - expected[d]), 0.0, 1e-9) << s.name << " " << pname(p) << " " << s.dof_name(d);
        }
      }
      // Single-pose decode with the true frame as template reproduces it exactly.
      const Eigen::VectorXd one = layout.decode(Y.row(17).transpose(), m.frame(17));
      EXPECT_LT((one - m.frame(17)).cwiseAbs().maxCoeff(), 1e-8) << s.name << " " << pname(p);
    }
  }
}

TEST(PoseLayout, EncodingIsContinuousAcrossFrames) {
  // A joint whose angle winds through +-180 deg and on past 2 pi several times (stored wrapped
  // as in files): every parameterization must produce a continuous column (no 2 pi / sign jumps).
  // The spin is about one fixed axis (the joint's other channels held at 0): off a fixed axis
  // the exp-map cannot be continuous near |r| = 2 pi n with bounded speed, the discontinuity the
  // thesis notes (ch. 7.1.1); parameterization tests cover the shell choice itself.
  const Skeleton s = testing::asf_like_skeleton();
  const int spin = s.find_dof("lhumerus.Yrotation");
  Motion m = smooth_motion(s, 200, 53, {s.find_dof("lhumerus.Xrotation"), s.find_dof("lhumerus.Zrotation")});
  for (int t = 0; t < m.num_frames(); ++t) {
    m.frames(t, spin) = wrap_angle(2.8 + 0.1 * t);
    m.frames(t, s.find_dof("lhumerus.Xrotation")) = 0;
    m.frames(t, s.find_dof("lhumerus.Zrotation")) = 0;
  }
  for (Parameterization p : kAngular) {
    const PoseLayout layout(s, with(p));
    const Eigen::MatrixXd Y = layout.encode_full(m);
    double worst = 0;
    int worst_entry = 0, worst_frame = 0;
    for (int t = 1; t < Y.rows(); ++t) {
      Eigen::Index e = 0;
      const double d = (Y.row(t) - Y.row(t - 1)).cwiseAbs().maxCoeff(&e);
      if (d > worst) {
        worst = d;
        worst_entry = static_cast<int>(e);
        worst_frame = t;
      }
    }
    // Per-frame change of any entry is bounded by the motion's speed (about 0.2 rad/frame here).
    EXPECT_LT(worst, 0.5) << pname(p) << ": entry " << layout.full_entries()[static_cast<size_t>(worst_entry)].name
                          << " jumps at frame " << worst_frame;
    const int f = p == Parameterization::Euler ? layout.find_full("lhumerus.Yrotation") : -1;
    if (f >= 0) EXPECT_NEAR(Y(199, f) - Y(0, f), 0.1 * 199, 1e-9) << "unwrapped Euler angle";
  }
  // Single-pose encodings are canonical: quaternion w >= 0, exp-map |r| <= pi.
  const PoseLayout quat(s, with(Parameterization::Quaternion));
  const PoseLayout expmap(s, with(Parameterization::ExpMap));
  for (int t = 0; t < m.num_frames(); t += 13) {
    const Eigen::VectorXd q = quat.encode_full(m.frame(t));
    const Eigen::VectorXd r = expmap.encode_full(m.frame(t));
    for (int i = 0; i < q.size(); i += 4) EXPECT_GE(q[i], 0.0) << "frame " << t;
    for (int i = 0; i < r.size(); i += 3) EXPECT_LE(r.segment<3>(i).norm(), kPi + 1e-12) << "frame " << t;
  }
}

// d positions / d y through decode_with_jacobian + Kinematics, against central differences of
// forward kinematics of the decoded DOF vector (the tracker's objective sees exactly that).
TEST(PoseLayout, DecodeJacobianChainsToJointPositions) {
  for (const Skeleton& s : {testing::asf_like_skeleton(), testing::bvh_like_skeleton()}) {
    const Motion m = smooth_motion(s, 40, 54);
    const Kinematics fk(s);
    const std::vector<int> joints(fk.all_joints().begin(), fk.all_joints().end());
    for (Parameterization p : kAngular) {
      PoseLayout layout(s, with(p));
      layout.fit(layout.encode_full(m));
      const Eigen::MatrixXd Y = layout.encode(m);
      std::vector<JointState> states;
      std::vector<JointGenerator> gens;
      FkWorkspace ws;
      for (int t : {3, 21}) {
        Eigen::VectorXd y = Y.row(t).transpose();
        // Off the data manifold as a GP mean would be: non-unit quaternions / cos-sin pairs.
        std::mt19937 rng(55 + t);
        std::uniform_real_distribution<double> u(-0.05, 0.05);
        for (Eigen::Index i = 0; i < y.size(); ++i) y[i] += u(rng);
        const Eigen::VectorXd templ = m.frame(t);
        layout.decode_with_jacobian(y, templ, &states, &gens);
        EXPECT_EQ(gens.size(), static_cast<size_t>(layout.size())) << "one generator per reduced entry";
        Eigen::Matrix3Xd pos;
        Eigen::MatrixXd J;
        fk.positions_and_jacobian(states, gens, layout.size(), joints, &ws, &pos, &J);
        // The states are those of the decoded DOF vector.
        EXPECT_LT((pos - fk.positions(layout.decode(y, templ))).norm(), 1e-7) << s.name << " " << pname(p);
        auto f = [&](const Eigen::VectorXd& x) {
          const Eigen::Matrix3Xd q = fk.positions(layout.decode(x, templ));
          return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(q.data(), q.size()));
        };
        const Eigen::MatrixXd N = testing::numeric_jacobian(f, y);
        EXPECT_TRUE(testing::jacobians_match(J, N, 1e-6, s.name + " " + pname(p) + " frame " + std::to_string(t)));
      }
    }
  }
}

TEST(PoseLayout, PositionsEncodeAndRefuseToDecode) {
  const Skeleton s = testing::asf_like_skeleton();
  const Kinematics fk(s);
  const Motion m = smooth_motion(s, 10, 56);
  const PoseLayout rel(s, with(Parameterization::Positions));
  const Eigen::VectorXd y = rel.encode_full(m.frame(4));
  const Eigen::Matrix3Xd p = fk.positions(m.frame(4));
  const int j = s.require("head_end");
  const int f = rel.find_full("head_end.px");
  EXPECT_LT((y.segment<3>(f) - (p.col(j) - p.col(0))).norm(), 1e-9);

  // Heading frame: turning the whole body about the vertical leaves the encoding unchanged.
  PoseLayoutOptions o = with(Parameterization::Positions);
  o.heading_frame = true;
  const PoseLayout heading(s, o);
  Eigen::VectorXd turned = m.frame(4);
  const Eigen::Matrix3d root_R = joint_dof_rotation(s.joint(0), turned.data());
  const Eigen::Vector3d zyx = matrix_to_euler(axis_rotation(1, 1.3) * root_R, parse_axis_order("ZYX"));
  turned[s.find_dof("root.Zrotation")] = zyx[0];
  turned[s.find_dof("root.Yrotation")] = zyx[1];
  turned[s.find_dof("root.Xrotation")] = zyx[2];
  EXPECT_GT((rel.encode_full(turned) - rel.encode_full(m.frame(4))).norm(), 100.0);
  EXPECT_LT((heading.encode_full(turned) - heading.encode_full(m.frame(4))).norm(), 1e-8);

  PoseLayoutOptions w = with(Parameterization::Positions);
  w.include_root = true;
  const PoseLayout world(s, w);
  EXPECT_LT((world.encode_full(m.frame(4)).segment<3>(0) - p.col(0)).norm(), 1e-12);

  try {
    rel.decode(rel.reduce(y), m.frame(4));
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be decoded"), std::string::npos) << e.what();
  }
  std::vector<JointState> states;
  std::vector<JointGenerator> gens;
  EXPECT_THROW(rel.decode_with_jacobian(rel.reduce(y), m.frame(4), &states, &gens), InvalidArgument);
}

TEST(PoseLayout, JsonRoundTrip) {
  const Skeleton s = testing::asf_like_skeleton();
  const Motion m = smooth_motion(s, 30, 57, {s.find_dof("lclavicle.Yrotation")});
  for (Parameterization p : {Parameterization::Euler, Parameterization::Quaternion, Parameterization::ExpMap,
                             Parameterization::CosSin, Parameterization::Positions}) {
    PoseLayoutOptions o = with(p);
    o.up = Eigen::Vector3d(0, 0, 1);
    o.heading_frame = p == Parameterization::Positions;
    PoseLayout layout(s, o);
    layout.fit(layout.encode_full(m));
    layout.drop(layout.full_entries().back().name, -0.5);
    const std::string text = layout.to_json_string();
    const PoseLayout back = PoseLayout::from_json_string(text, s, "layout.json");
    EXPECT_EQ(back.names(), layout.names()) << pname(p);
    EXPECT_EQ(back.parameterization(), p);
    EXPECT_EQ(back.options().up, o.up);
    EXPECT_EQ(back.options().heading_frame, o.heading_frame);
    EXPECT_FALSE(back.has_mean()) << "dropping after fit cleared the mean";
    for (int f = 0; f < layout.full_size(); ++f) EXPECT_EQ(back.dropped_value(f), layout.dropped_value(f)) << pname(p) << " " << f;
    EXPECT_EQ(back.to_json_string(), text);
    // With a mean.
    layout.set_mean(Eigen::VectorXd::LinSpaced(layout.size(), -1.0, 1.0 / 3.0));
    const PoseLayout with_mean = PoseLayout::from_json_string(layout.to_json_string(), s, "layout.json");
    EXPECT_EQ(with_mean.mean(), layout.mean()) << pname(p);
    EXPECT_TRUE(with_mean.encode(m) == layout.encode(m)) << pname(p) << ": the restored layout encodes differently";
  }
}

TEST(PoseLayout, MalformedJsonNamesSourceAndKey) {
  const Skeleton s = testing::asf_like_skeleton();
  PoseLayout layout(s, with(Parameterization::ExpMap));
  layout.drop("ltibia.ey", 0.0);
  const std::string good = layout.to_json_string();
  ASSERT_NO_THROW(PoseLayout::from_json_string(good, s, "m.json"));
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const auto pos = t.find(from);
    if (pos == std::string::npos) throw std::logic_error("fixture: '" + from + "' not found");
    t.replace(pos, from.size(), to);
    return t;
  };
  struct Case {
    const char* name;
    std::string text;
    std::string key;
  };
  const std::vector<Case> cases = {
      {"bad parameterization", replaced("\"expmap\"", "\"rotmat\""), "parameterization"},
      {"bad format", replaced("priortrack.pose_layout", "x"), "format"},
      {"renamed joint", replaced("\"lfemur\"", "\"lthigh\""), "joints"},
      {"renamed entry", replaced("\"lfemur.ex\"", "\"lfemur.qx\""), "entries"},
      {"unknown dropped entry", replaced("\"name\": \"ltibia.ey\"", "\"name\": \"ltibia.qq\""), "dropped"},
      {"mean of wrong size", replaced("\"mean\": null", "\"mean\": [1, 2]"), "mean"},
      {"include_root not bool", replaced("\"include_root\": false", "\"include_root\": 0"), "include_root"},
      {"syntax", replaced("{", "{{"), "JSON"},
  };
  for (const auto& c : cases) {
    try {
      PoseLayout::from_json_string(c.text, s, "models/walk.json");
      ADD_FAILURE() << c.name << ": no ParseError";
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find("models/walk.json"), std::string::npos) << c.name << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(c.key), std::string::npos) << c.name << ": " << e.what();
    }
  }
  // A different skeleton is rejected.
  EXPECT_THROW(PoseLayout::from_json_string(good, testing::bvh_like_skeleton(), "m.json"), ParseError);
}

TEST(PoseLayout, RejectsWrongSizes) {
  const Skeleton s = testing::asf_like_skeleton();
  const PoseLayout layout(s, with(Parameterization::ExpMap));
  EXPECT_THROW(layout.encode_full(Eigen::VectorXd::Zero(3)), InvalidArgument);
  EXPECT_THROW(layout.decode(Eigen::VectorXd::Zero(layout.size() + 1), Eigen::VectorXd::Zero(s.num_dofs())), InvalidArgument);
  EXPECT_THROW(layout.decode(Eigen::VectorXd::Zero(layout.size()), Eigen::VectorXd::Zero(2)), InvalidArgument);
  EXPECT_THROW(layout.reduce(Eigen::VectorXd::Zero(1)), InvalidArgument);
  Motion other = smooth_motion(testing::bvh_like_skeleton(), 3, 58);
  try {
    layout.encode(other);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("skeleton differs"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace priortrack
