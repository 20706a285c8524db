// Gait cycles, speeds and resampling on the bundled CMU walks (ASF/AMC at 120 Hz and the
// iClone / CC BVH retargets at 60 Hz), and robustness of the segmentation to treadmill data,
// a z-up world, joint-angle noise, other joint names and the BVH form of the same motion.
//
// These tests read mocap files, so they live in tests/data (test_data links every library;
// the per-area test executables link only their area and what it depends on).
//
// Reference heel strikes. For every file the separation s (left ankle ahead along the facing,
// mm) and the heights of both ankles and toes were printed frame by frame and read by hand. A
// left heel strike is where s has its maximum — a plateau of ~10 frames at 120 Hz during double
// support — just after the left toe's dorsiflexion peak (the toe comes down as the foot
// lands); the reference is the plateau's centre. A cycle is complete when both bounding left
// heel strikes are inside the recording (e.g. 07_01 ends with s still rising towards the next
// one, so it has one complete cycle). Tolerance: 4 frames (33 ms) at 120 Hz, 3 frames (50 ms)
// at 60 Hz.
#include <gtest/gtest.h>


#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <sstream>

#include "priortrack/body/joint_sets.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/body/rotation.h"
#include "priortrack/io/convert.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/motion/cycles.h"
#include "priortrack/motion/normalize.h"
#include "priortrack/motion/resample.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

struct Walk {
  const char* file;
  std::vector<double> heel_strikes;  // left, by hand (see above)
  double tolerance;
};

const std::vector<Walk>& walks() {
  static const std::vector<Walk> w = {
      {"cmu/07/07_01.amc", {61, 192}, 4},
      {"cmu/07/07_02.amc", {77, 208}, 4},
      {"cmu/07/07_09.amc", {13, 138, 267}, 4},
      {"cmu/07/07_10.amc", {18, 142, 265}, 4},
      {"cmu/07/07_11.amc", {30, 159, 284}, 4},
      {"cmu/35/35_01.amc", {13, 150, 284}, 4},
      {"cmu-bvh-iclone/02/002_01.bvh", {3, 70, 136}, 3},
      {"cmu-bvh-iclone/02/002_02.bvh", {6, 66, 124}, 3},
      {"cmu-bvh-iclone/03/003_01.bvh", {78, 175}, 3},  // uneven terrain, slow
      {"cmu-bvh-iclone/05/005_01.bvh", {57, 128, 200, 276}, 3},  // slows down in the last cycle
      {"cmu-bvh-iclone/07/007_01.bvh", {30, 95}, 3},  // the 07_01 trial, retargeted
      {"cmu-bvh-iclone/02/002_03.bvh", {24, 70}, 3},  // run / jog
  };
  return w;
}

std::string describe(const CycleDetection& d) {
  std::ostringstream os;
  os << "period " << d.period_frames << " frames, r " << d.autocorrelation << ", confidence " << d.confidence
     << ", analysed [" << d.first_frame << ", " << d.end_frame << "), events:";
  for (double e : d.events) os << ' ' << e;
  os << ", cycles:";
  for (const GaitCycle& c : d.cycles) os << " [" << c.start << ", " << c.end << ")";
  return os.str();
}

void expect_heel_strikes(const std::string& what, const CycleDetection& d, const Walk& w) {
  ASSERT_EQ(d.events.size(), w.heel_strikes.size()) << what << ": " << describe(d);
  ASSERT_EQ(d.cycles.size(), w.heel_strikes.size() - 1) << what << ": " << describe(d);
  for (size_t i = 0; i < w.heel_strikes.size(); ++i)
    EXPECT_NEAR(d.events[i], w.heel_strikes[i], w.tolerance) << what << " event " << i << ": " << describe(d);
  for (size_t i = 0; i < d.cycles.size(); ++i) {
    EXPECT_NEAR(d.cycles[i].start, w.heel_strikes[i], w.tolerance + 0.5) << what << " cycle " << i;
    EXPECT_NEAR(d.cycles[i].end, w.heel_strikes[i + 1], w.tolerance + 0.5) << what << " cycle " << i;
  }
}

// With noise, a heel strike within 0.1 T of either end of the recording may be lost: there the
// recording shows only a few frames of the rise or fall (002_01 starts 3 frames before its
// first landing, 7 mm below the peak), which noise of the same size can hide. Every other
// reference event must be found, and nothing else.
void expect_heel_strikes_noisy(const std::string& what, const CycleDetection& d, const Walk& w, int num_frames) {
  const double edge = 0.1 * d.period_frames;
  size_t found = 0;
  for (double ref : w.heel_strikes) {
    const bool near_end = ref < edge || ref > num_frames - 1 - edge;
    bool hit = false;
    for (double e : d.events) hit = hit || std::abs(e - ref) <= w.tolerance;
    if (hit) ++found;
    else EXPECT_TRUE(near_end) << what << ": missed heel strike " << ref << "; " << describe(d);
  }
  EXPECT_EQ(found, d.events.size()) << what << ": spurious events; " << describe(d);
}

// Loads a bundled file or returns nullopt (the caller skips).
std::optional<Motion> load(const std::string& relative) {
  const auto path = testing::data_file(relative);
  if (!path) return std::nullopt;
  return load_motion(path->string());
}

#define LOAD_OR_SKIP(var, relative)                                                                       \
  const std::optional<Motion> var##_opt = load(relative);                                                 \
  PRIORTRACK_SKIP_UNLESS(var##_opt.has_value()) << "bundled mocap '" << (relative) << "' not found: set PRIORTRACK_DATA"; \
  const Motion& var = *var##_opt

TEST(CyclesData, EveryCompleteCycleOfEveryBundledWalk) {
  std::printf("[ cycles   ] %-30s %6s %8s %6s  %s\n", "file", "frames", "period", "conf", "cycles [start, end) length, speed mm/s, v/L 1/s");
  for (const Walk& w : walks()) {
    LOAD_OR_SKIP(m, w.file);
    const CycleDetection d = detect_cycles(m);
    expect_heel_strikes(w.file, d, w);
    EXPECT_GT(d.confidence, 0.85) << w.file << ": " << describe(d);
    EXPECT_TRUE(d.signals.up.isApprox(Eigen::Vector3d::UnitY())) << w.file << " up " << d.signals.up.transpose();
    std::string row;
    for (const GaitCycle& c : d.cycles) {
      const WalkingSpeed v = walking_speed(m, c.start_position, c.end_position, d.signals.up, d.signals.leg_length_mm);
      char buf[96];
      std::snprintf(buf, sizeof buf, " [%d, %d) %d, %.0f, %.2f;", c.start, c.end, c.length(), v.speed_mm_per_s, v.normalized);
      row += buf;
      // A walk or a jog: 0.5 .. 3.5 m/s.
      EXPECT_GT(v.speed_mm_per_s, 500) << w.file;
      EXPECT_LT(v.speed_mm_per_s, 3500) << w.file;
    }
    std::printf("[ cycles   ] %-30s %6d %6.1f f %6.3f %s\n", w.file, m.num_frames(), d.period_frames, d.confidence, row.c_str());
  }
}

TEST(CyclesData, EventsAreLeftLandings) {
  // At every detected left heel strike the left foot is the lower one and the left toe is
  // coming down from its dorsiflexion peak, which lies within 0.15 T before the event.
  for (const Walk& w : walks()) {
    LOAD_OR_SKIP(m, w.file);
    const CycleDetection d = detect_cycles(m);
    const SkeletonKeypoints k = resolve_keypoints(m.skeleton);
    const Kinematics fk(m.skeleton);
    auto height = [&](int f, Keypoint kp) { return d.signals.up.dot(fk.positions(m.frame(f)).col(k[kp])); };
    const int reach = static_cast<int>(0.15 * d.period_frames);
    for (double e : d.events) {
      const int f = static_cast<int>(std::lround(e));
      EXPECT_LT(height(f, Keypoint::LeftAnkle), height(f, Keypoint::RightAnkle)) << w.file << " event " << e;
      const int before = std::max(0, f - 3), after = std::min(m.num_frames() - 1, f + 3);
      EXPECT_LT(height(after, Keypoint::LeftToe), height(before, Keypoint::LeftToe)) << w.file << " event " << e;
      int peak = std::max(0, f - reach);
      for (int j = peak; j <= f; ++j)
        if (height(j, Keypoint::LeftToe) > height(peak, Keypoint::LeftToe)) peak = j;
      EXPECT_LT(peak, f) << w.file << " event " << e << ": the toe should peak before the landing";
    }
  }
}

TEST(CyclesData, SameTrialAtTwoRatesOnTwoSkeletons) {
  // cmu/07/07_01 (ASF, 120 Hz) and cmu-bvh-iclone/07/007_01 (CC retarget, 60 Hz) are one
  // trial: the heel strikes fall at the same times, and the speed normalised by leg length
  // agrees although the retargeted body is 20 % larger.
  LOAD_OR_SKIP(asf, "cmu/07/07_01.amc");
  LOAD_OR_SKIP(cc, "cmu-bvh-iclone/07/007_01.bvh");
  const CycleDetection a = detect_cycles(asf), b = detect_cycles(cc);
  ASSERT_EQ(a.events.size(), b.events.size()) << describe(a) << " / " << describe(b);
  for (size_t i = 0; i < a.events.size(); ++i)
    EXPECT_NEAR(a.events[i] * asf.frame_time, b.events[i] * cc.frame_time, 0.025) << "event " << i;
  const GaitCycle ca = a.cycles.at(0), cb = b.cycles.at(0);
  const WalkingSpeed va = walking_speed(asf, ca.start_position, ca.end_position, a.signals.up, a.signals.leg_length_mm);
  const WalkingSpeed vb = walking_speed(cc, cb.start_position, cb.end_position, b.signals.up, b.signals.leg_length_mm);
  std::printf("[ figures  ] 07_01 ASF: leg %.0f mm, %.0f mm/s, %.3f leg/s; 007_01 CC: leg %.0f mm, %.0f mm/s, %.3f leg/s\n",
              a.signals.leg_length_mm, va.speed_mm_per_s, va.normalized, b.signals.leg_length_mm, vb.speed_mm_per_s,
              vb.normalized);
  EXPECT_GT(vb.speed_mm_per_s / va.speed_mm_per_s, 1.1);
  EXPECT_NEAR(vb.normalized / va.normalized, 1.0, 0.06);
}

TEST(CyclesData, LegLengthsOfTheBundledSubjects) {
  LOAD_OR_SKIP(s07, "cmu/07/07_01.amc");
  LOAD_OR_SKIP(s35, "cmu/35/35_01.amc");
  LOAD_OR_SKIP(cc, "cmu-bvh-iclone/02/002_01.bvh");
  const LegLength l07 = leg_length(s07.skeleton), l35 = leg_length(s35.skeleton), lcc = leg_length(cc.skeleton);
  std::printf("[ figures  ] leg length 07: %.1f / %.1f mm, 35: %.1f / %.1f mm, CC: %.1f / %.1f mm\n", l07.left_mm,
              l07.right_mm, l35.left_mm, l35.right_mm, lcc.left_mm, lcc.right_mm);
  // Adult legs: hip to ankle 0.7 .. 1.0 m; the ASF subjects' two legs within 2 %.
  for (const LegLength& l : {l07, l35, lcc}) {
    EXPECT_GT(l.mean_mm, 700);
    EXPECT_LT(l.mean_mm, 1000);
    EXPECT_NEAR(l.left_mm / l.right_mm, 1.0, 0.02);
  }
  // Standing hip height (first frame, up from the frames) is a little shorter than the chain.
  const double h07 = hip_height(s07.skeleton, s07.frame(0), detect_up_axis(s07));
  EXPECT_GT(h07, 0.85 * l07.mean_mm);
  EXPECT_LT(h07, 1.1 * l07.mean_mm);
}

TEST(CyclesData, JointSetsOnTheBundledSkeletons) {
  // The skeletons as the io readers build them: naming detected, every thesis9 point found.
  const std::vector<std::string> asf9 = {"lfoot", "rfoot", "ltibia", "rtibia", "thorax", "head_end", "lhumerus", "lradius", "lwrist"};
  const std::vector<std::string> cc9 = {"CC_Base_L_Foot", "CC_Base_R_Foot", "CC_Base_L_Calf",     "CC_Base_R_Calf",
                                        "CC_Base_Spine02", "CC_Base_Head", "CC_Base_L_Upperarm", "CC_Base_L_Forearm",
                                        "CC_Base_L_Hand"};
  const std::vector<std::pair<const char*, SkeletonNaming>> files = {
      {"cmu/07/07_01.amc", SkeletonNaming::CmuAsf},           {"cmu/35/35_01.amc", SkeletonNaming::CmuAsf},
      {"cmu/49/49_18.amc", SkeletonNaming::CmuAsf},           {"cmu-bvh-iclone/02/002_01.bvh", SkeletonNaming::ICloneCC},
      {"cmu-bvh-iclone/03/003_01.bvh", SkeletonNaming::ICloneCC}};
  for (const auto& [file, naming] : files) {
    LOAD_OR_SKIP(m, file);
    EXPECT_EQ(detect_naming(m.skeleton), naming) << file;
    const std::vector<int> t9 = map_keypoints_to_joints(m.skeleton, thesis9());
    const std::vector<std::string>& want = naming == SkeletonNaming::CmuAsf ? asf9 : cc9;
    for (size_t i = 0; i < want.size(); ++i)
      EXPECT_EQ(t9[i] < 0 ? std::string("<absent>") : m.skeleton.joint(t9[i]).name, want[i]) << file << " thesis9 " << i;
    const std::vector<int> coco = map_keypoints_to_joints(m.skeleton, coco17());
    for (int i = 5; i < 17; ++i) EXPECT_GE(coco[static_cast<size_t>(i)], 0) << file << " COCO " << coco17().keypoint_names[static_cast<size_t>(i)];
  }
}

TEST(CyclesData, AcyclicMotionsHaveNoCycles) {
  for (const char* file : {"cmu/49/49_18.amc", "cmu-bvh-iclone/02/002_04.bvh"}) {
    LOAD_OR_SKIP(m, file);
    const CycleDetection d = detect_cycles(m);
    EXPECT_TRUE(d.cycles.empty()) << file << ": " << describe(d);
    EXPECT_EQ(d.confidence, 0.0) << file;
  }
}

// ---- the same walks, altered -------------------------------------------------------------

// Treadmill: the root's horizontal translation (x and z in these y-up files) frozen.
Motion treadmill(const Motion& m) {
  Motion out = m;
  const Joint& root = out.skeleton.joint(0);
  for (int c = 0; c < root.num_dofs(); ++c) {
    const Channel ch = root.channels[static_cast<size_t>(c)];
    if (ch == Channel::Xposition || ch == Channel::Zposition) out.frames.col(root.first_dof + c).setConstant(out.frames(0, root.first_dof + c));
  }
  return out;
}

// The whole motion rotated by world_R_old about the origin (e.g. y up -> z up): the root's
// local transform is premultiplied, its channels refitted.
Motion rotate_world(const Motion& m, const Eigen::Matrix3d& w) {
  Motion out = m;
  const Joint& root = out.skeleton.joint(0);
  std::vector<int> axes;
  for (int c : root.composition) axes.push_back(channel_axis(root.channels[static_cast<size_t>(c)]));
  for (int f = 0; f < out.num_frames(); ++f) {
    double* q = out.frames.row(f).data() + root.first_dof;
    const Eigen::Matrix3d r = root.dof_frame.transpose() * w * root.dof_frame * joint_dof_rotation(root, q);
    std::vector<double> reference, angles(axes.size());
    for (int c : root.composition) reference.push_back(q[c]);
    fit_axis_angles(r, axes, angles, reference);
    for (size_t i = 0; i < axes.size(); ++i) q[root.composition[i]] = angles[i];
    const Eigen::Vector3d t = w * (root.offset + joint_translation(root, q)) - root.offset;
    for (int c = 0; c < root.num_dofs(); ++c) {
      const Channel ch = root.channels[static_cast<size_t>(c)];
      if (!is_rotation(ch)) q[c] = t[channel_axis(ch)];
    }
  }
  return out;
}

Motion with_noise(const Motion& m, double sigma, unsigned seed) {
  Motion out = m;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  for (const Joint& j : out.skeleton.joints())
    for (int c = 0; c < j.num_dofs(); ++c)
      if (is_rotation(j.channels[static_cast<size_t>(c)]))
        for (int f = 0; f < out.num_frames(); ++f) out.frames(f, j.first_dof + c) += n(rng);
  return out;
}

// ASF bone names replaced by names of no known table (generic rules must find the legs).
Motion renamed(const Motion& m) {
  static const std::vector<std::pair<std::string, std::string>> names = {
      {"root", "Pelvis_Main"},        {"lfemur", "Thigh_Left"},       {"rfemur", "Thigh_Right"},
      {"ltibia", "Shin_Left"},        {"rtibia", "Shin_Right"},       {"lfoot", "Ankle_Left"},
      {"rfoot", "Ankle_Right"},       {"ltoes", "Toe_Left"},          {"rtoes", "Toe_Right"},
      {"head", "Skull"},              {"head_end", "Skull_Top"},      {"lowerneck", "Neck_Low"},
      {"upperneck", "Neck_High"},     {"lhumerus", "UpperArm_Left"},  {"rhumerus", "UpperArm_Right"},
      {"lradius", "Forearm_Left"},    {"rradius", "Forearm_Right"},   {"lwrist", "Wrist_Left"},
      {"rwrist", "Wrist_Right"}};
  Motion out = m;
  for (const auto& [from, to] : names) out.skeleton.mutable_joint(out.skeleton.require(from)).name = to;
  return out;
}

TEST(CyclesData, RobustToTreadmillZUpNoiseNamesAndBvhForm) {
  const double deg = std::numbers::pi / 180;
  const Eigen::Matrix3d z_up = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (const Walk& w : walks()) {
    LOAD_OR_SKIP(m, w.file);
    const std::string f = w.file;
    const CycleDetection tm = detect_cycles(treadmill(m));
    expect_heel_strikes(f + " treadmill", tm, w);
    EXPECT_LT(tm.signals.travel_mm, 0.05 * detect_cycles(m).signals.travel_mm) << f;
    const CycleDetection zu = detect_cycles(rotate_world(m, z_up));
    EXPECT_TRUE(zu.signals.up.isApprox(Eigen::Vector3d::UnitZ())) << f << " up " << zu.signals.up.transpose();
    expect_heel_strikes(f + " z-up", zu, w);
    for (unsigned seed : {1u, 2u}) {
      expect_heel_strikes_noisy(f + " noise 0.5 deg seed " + std::to_string(seed),
                                detect_cycles(with_noise(m, 0.5 * deg, seed)), w, m.num_frames());
    }
    if (m.skeleton.source == SkeletonSource::Asf) {
      const Motion r = renamed(m);
      ASSERT_EQ(detect_naming(r.skeleton), SkeletonNaming::Generic) << f;
      expect_heel_strikes(f + " renamed", detect_cycles(r), w);
      expect_heel_strikes(f + " BVH form", detect_cycles(to_bvh_form(m, "ZXY")), w);
    }
  }
}

TEST(CyclesData, ResampledCycleRoundTrip) {
  // One gait cycle of 07_01 resampled to M = 33 and 100 samples (thesis 4.1.2 and 4.5.2.1),
  // then read back at the original frames: worst joint-rotation and joint-position errors.
  LOAD_OR_SKIP(m, "cmu/07/07_01.amc");
  const CycleDetection d = detect_cycles(m);
  ASSERT_FALSE(d.cycles.empty()) << describe(d);
  const GaitCycle c = d.cycles[0];
  const Kinematics fk(m.skeleton);
  for (int samples : {33, 100}) {
    const ResampledMotion r = resample(m, c.start_position, c.end_position, samples);
    const TimeWarp warp({c.start_position, c.end_position});
    double max_rot = 0, max_pos = 0, sum = 0;
    int count = 0;
    for (int f = static_cast<int>(std::ceil(c.start_position)); f <= static_cast<int>(std::floor(c.end_position)); ++f) {
      const Eigen::VectorXd q = interpolate_frame(r.motion, warp.phase_at(f) * (samples - 1));
      const Eigen::VectorXd q0 = m.frame(f);
      for (const Joint& j : m.skeleton.joints()) {
        if (j.composition.empty()) continue;
        const double e = Eigen::AngleAxisd(joint_dof_rotation(j, q.data() + j.first_dof).transpose() *
                                           joint_dof_rotation(j, q0.data() + j.first_dof))
                             .angle() / (std::numbers::pi / 180);
        max_rot = std::max(max_rot, e);
        sum += e * e;
        ++count;
      }
      const Eigen::Matrix3Xd p = fk.positions(q), p0 = fk.positions(q0);
      max_pos = std::max(max_pos, (p - p0).colwise().norm().maxCoeff());
    }
    std::printf("[ figures  ] 07_01 cycle [%d, %d) -> %d samples -> back: max %.3f deg, rms %.3f deg, max %.2f mm, "
                "2-DOF fit residual %.2e rad\n",
                c.start, c.end, samples, max_rot, std::sqrt(sum / count), max_pos, r.max_fit_residual);
    // The worst case is set by the data, not the interpolation: CMU toes and hands step by up to
    // 14 degrees between consecutive 120 Hz frames (toe-off flicks), which no sampling at
    // 33 or 100 per cycle can follow; the RMS over all joints and frames is the figure of merit.
    const double rms = std::sqrt(sum / count);
    EXPECT_LT(rms, samples == 33 ? 1.5 : 0.5) << samples;
    EXPECT_LT(max_rot, samples == 33 ? 15.0 : 7.0) << samples;
    EXPECT_LT(max_pos, samples == 33 ? 30.0 : 15.0) << samples;
    EXPECT_LT(r.max_fit_residual, 1e-3) << samples;
  }
}

}  // namespace
}  // namespace priortrack
