// priortrack/pca/synthesis.h — turning PCA coefficients into a playable Motion, and checking
// how plausible it is (thesis ch. 4.1.5, figs. 4.8-4.9; ch. 4.5.4.1, eqs. 4.21-4.22).
//
// Joint angles: psi(mu; x) of pca/motion_pca.h, decoded by the model's pose layout.
// Time: "the current normalized time mu_t is used to define the frame to display" with
//     mu_t = mu_{t-1} + Delta_t C                                                   (eq. 4.21)
// C = 1 / (segment duration): a cyclic model plays cycle after cycle (mu keeps growing, the
// pose is periodic), an acyclic one plays its segment once (mu from 0 to 1).
// Root (g is not part of the motion vector): RootMotion::MeanTrajectory replays the model's
// mean root trajectory (pca/motion_database.h: per segment, relative to its start, in leg
// lengths) scaled by the leg length L of the skeleton — "the root node translation is simply
// multiplied by the hip joint height H_i of the subject to animate" (ch. 4.5.4.1) — cycle
// after cycle along a straight line (cycle k starts where cycle k - 1 ended, same heading);
// RootMotion::InPlace keeps the horizontal position of the start and only the vertical part
// and the rotations of the mean trajectory. Optionally the forward advance per cycle is set
// (generation at a new speed: advance = V L T). The world heading of the result is the
// heading frame itself (the reference horizontal axis of heading_R_world faces forward).
//
// Plausibility (figs. 4.8-4.9 judge it by eye): joint-limit violations of the decoded DOFs
// against the skeleton's limits (ASF `limits`), and the range of foot heights — per frame the
// lowest of the foot keypoints (ankles, toes) along up: a walk keeps it near a constant
// ground level, and the highest foot lifts by a plausible swing height.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "priortrack/motion/motion.h"
#include "priortrack/pca/motion_pca.h"

namespace priortrack::pca {

enum class RootMotion : unsigned char { MeanTrajectory, InPlace };

struct SynthesisOptions {
  int frames = 0;                 ///< 0: one segment (cyclic: one cycle) at the training frame rate
  double frame_time = 0;          ///< s; 0: the model's training frame time
  double duration_s = 0;          ///< segment (cycle) duration, 1 / C of eq. 4.21; 0: the model's mean
  double start_phase = 0;         ///< mu_0
  RootMotion root = RootMotion::MeanTrajectory;
  double leg_length_mm = 0;       ///< L of the animated subject; 0: the model skeleton's
  std::optional<double> advance_legs;  ///< forward advance per cycle in leg lengths (else the mean's)

  bool IsValid(std::string* error) const;
};

/// The motion of coefficients x (d values), on the model's skeleton. Throws InvalidArgument
/// for a wrong number of coefficients or invalid options.
Motion synthesize_motion(const MotionPca& model, const Eigen::VectorXd& x, const SynthesisOptions& options = {});

/// Root pose (world_T_root as DOF-frame rotation and translation, see body/kinematics.h's
/// JointState) of the mean trajectory at phase mu (cycles accumulate for cyclic models).
struct RootPose {
  Eigen::Matrix3d world_R_root = Eigen::Matrix3d::Identity();
  Eigen::Vector3d world_p_root = Eigen::Vector3d::Zero();  ///< mm
};
RootPose mean_root_pose(const MotionPca& model, double mu, const SynthesisOptions& options = {});

struct LimitViolation {
  std::string dof;        ///< "lfemur.Xrotation"
  int frames = 0;         ///< frames outside the limits
  double worst_rad = 0;   ///< largest excess beyond the limit (native units)
};

struct Plausibility {
  int frames = 0;
  int limited_dofs = 0;                 ///< DOFs with finite limits (root excluded)
  int violating_values = 0;             ///< (frame, DOF) pairs outside limits by more than tolerance
  double violating_fraction = 0;        ///< of frames x limited DOFs
  double worst_violation = 0;           ///< native units (radians)
  std::vector<LimitViolation> violations;  ///< per DOF, worst first
  double lowest_foot_min_mm = 0;        ///< min over frames of the lowest foot keypoint height
  double lowest_foot_max_mm = 0;        ///< max over frames of it (range = ground-level wobble)
  double highest_foot_max_mm = 0;       ///< max over frames of the highest foot keypoint (swing lift)
};

/// Limits are compared with `tolerance` (radians; CMU limits are given in whole degrees).
Plausibility check_plausibility(const Motion& motion, const Eigen::Vector3d& up, double tolerance = 1e-3);

}  // namespace priortrack::pca
