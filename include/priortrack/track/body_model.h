// priortrack/track/body_model.h — what the tracking objective's residual blocks share: the body
// (layout, template, camera, proportions' segments) and one frame's forward kinematics with its
// Jacobians, cached so that the blocks of a frame share one evaluation.
//
// The tracking objective (track/tracker.h) is a sum of residual blocks, one header each, all
// ceres::CostFunction with analytic Jacobians (row-major blocks, Ceres' layout), checked against
// central differences through EXPECT_COST_JACOBIANS (tests/support/cost_jacobians.h):
//
//   JointObservationCost   2 residuals  sqrt(c)/sigma_e (P(p_k) - m)         [z, phi, y|x] (+ l)
//   PoseReconstructionCost D residuals  W (y - mu_Y(x)) / sigma(x)           [x, y]
//   PosePriorCost          D + d + 1    the two above from one kernel evaluation   [x, y]
//   LatentTermCost         d+1          sqrt(D ln(sigma^2/sigma^2_min) + eps), x   [x]
//   PosePieceCost          n_j          joint j's rows of PoseReconstructionCost     [x, y_j]
//                                       (track/pose_pieces.h: y as one block per joint)
//   DynamicsWindowCost     T d + 1      sqrt(lambda) L_C^-1 (X'_out - M), log-det  [x_1..x_T] (+x_0)
//   SecondDifferenceCost   n            (c - 2b + a) / sigma                 [a, b, c]
//   OrientationSmoothness  3 (autodiff) log(o_c (o_b o_a^-1 o_b)^-1) / sigma   [phi_a, phi_b, phi_c]
//   SilhouetteCost, StereoCost, FlowCost: the image terms on the body volume  [z, phi, y|x]
//
// With proportions, the observation cost takes a fourth block l (kNumProportionParams log
// factors: l_0 the global scale, l_1+s segment s of body/proportions.h): joint j's offset is
// multiplied by exp(l_0 + l_1+seg(j)), applied as the extra translation (m_j - 1) offset_j of
// its JointState, whose generator is m_j offset_j per unit of l (kinematics.h).
//
// The global orientation of a frame is o = exp(phi) Q_ref with Q_ref a per-frame reference
// rotation that the tracker re-centres after each solve; the costs read Q_ref through a
// pointer, so it must not change during a solve.
// Thread-safety: a cost keeps mutable workspaces (FrameKinematics' FK cache, the GP
// workspaces), so one cost object may be evaluated by one thread at a time only. Every solve in
// priortrack sets ceres::Solver::Options::num_threads = 1 for this reason; tracking runs in
// parallel by giving each run its own problem and costs (track/batch.h).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "priortrack/body/camera.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/body/proportions.h"
#include "priortrack/body/volume.h"
#include "priortrack/gp/pose_prior.h"
#include "priortrack/motion/pose_layout.h"

namespace priortrack::costs {

/// What the observation costs of one tracking run share. `camera` is the first (or only) view.
struct BodyModel {
  BodyModel(const PoseLayout& layout, const Eigen::VectorXd& template_dofs, const PinholeCamera& camera,
            const gp::PosePrior* mean_pose_prior);
  const PoseLayout* layout;
  Eigen::VectorXd template_dofs;
  const PinholeCamera* camera;
  /// Non-null in MeanPose mode: the observation costs take x and use y = mu_Y(x).
  const gp::PosePrior* mean_pose_prior;
  Kinematics fk;
  Eigen::Matrix3d root_C;        ///< dof_frame of the root
  Eigen::Vector3d root_offset;   ///< rest offset of the root (world)
  SegmentMap segments;           ///< segment of every joint, for proportion blocks
  /// Joints whose rest offset the calibration block also corrects (3 values each, mm, parent
  /// frame, after the proportion factors): where the detector's keypoints sit on this body.
  std::vector<int> offset_joints;
  int pose_block_size() const;   ///< D (Full) or d (MeanPose)
  /// Size of the calibration block: kNumProportionParams, then 3 per offset joint.
  int calibration_size() const;
};

/// Size of the proportion block: the global log scale and one log factor per body segment.
inline constexpr int kNumProportionParams = 1 + kNumBodySegments;

/// Forward kinematics of one frame for a set of joints, cached on the parameter values so
/// that the per-joint residual blocks of the frame share one evaluation.
class FrameKinematics {
 public:
  FrameKinematics(const BodyModel& body, std::vector<int> joints, const Eigen::Matrix3d* Q_ref);
  /// Recomputes when (z, phi, pose[, log_proportions]) differ from the cached ones or a
  /// Jacobian is needed and missing. `log_proportions` (BodyModel::calibration_size() values:
  /// the log proportions, then the offset corrections; or null for the skeleton as it is)
  /// rescales the bones. Returns false when the state is not finite.
  bool update(const double* z, const double* phi, const double* pose, bool need_jacobian,
              const double* log_proportions = nullptr);
  const Eigen::Matrix3Xd& positions() const { return P_; }
  /// Rows 3i..3i+2: d p_i / d pose (3 x pose_block_size()).
  const Eigen::MatrixXd& J_pose() const { return J_; }
  /// Rows 3i..3i+2: d p_i / d calibration block (3 x calibration_size(); after an update with
  /// proportions and a Jacobian).
  const Eigen::MatrixXd& J_proportions() const { return J_prop_; }
  /// d p_i / d phi (3 x 3) for joint i.
  Eigen::Matrix3d J_phi(int i) const;
  const std::vector<int>& joints() const { return joints_; }
  const BodyModel& body() const { return *body_; }
  /// The FK buffers of the last update: world_R_joint / world_p_joint of the evaluated joints
  /// (ws.evaluated: the joints given and their ancestors).
  const FkWorkspace& workspace() const { return ws_; }
  /// World frames of every skeleton joint after update() (identity for joints not evaluated).
  void world_frames(std::vector<Eigen::Isometry3d>* world_T_joint) const;
  /// How each evaluated joint's frame moves with the frame's parameters (after an update with a
  /// Jacobian): rows 6i..6i+5 of T (6 num_joints x (6 + pose_block_size())) are, for skeleton
  /// joint i, d(frame of i) / d(z, phi, pose) as (world angular velocity, rad per unit; world
  /// linear velocity of the joint's origin, mm per unit). Columns 0-2: z, 3-5: phi, 6...: the
  /// pose block (through mu_Y(x) in MeanPose mode). Rows of joints not evaluated are zero. From
  /// the generators the FK used: a generator (omega, velocity) of joint j turns the subtree of
  /// j about the world axis a = A_j omega through p_j (K.3-K.4) and translates it by
  /// world_R_parent(j) velocity; z translates everything, phi turns everything about z with
  /// axis J_l(phi) e_c. The calibration block, when given, is not included.
  void joint_twists(Eigen::MatrixXd* T) const;

  /// Root JointState of (z, phi): rotation C^T exp(phi) Q_ref C, translation z - offset.
  static void root_state(const BodyModel& body, const Eigen::Matrix3d& Q_ref, const double* z, const double* phi,
                         JointState* state, Eigen::Matrix3d* world_R_root, Eigen::Matrix3d* J_left = nullptr);

 private:
  /// The pose block's joint states and generators (and the proportions' changes) into states_,
  /// generators_; the root's state is set by update().
  void decode_pose(const double* pose, bool need_jacobian, const double* log_proportions);

  const BodyModel* body_;
  std::vector<int> joints_;
  const Eigen::Matrix3d* Q_ref_;
  std::vector<double> cached_;
  bool have_values_ = false, have_jacobian_ = false, have_proportions_ = false;
  /// states_ / generators_ hold the decoded pose of cached_ (without the root), with the
  /// generators a Jacobian needs when pose_jacobian_: kept while only z and phi move.
  bool pose_jacobian_ = false;
  Eigen::Matrix3d cached_Q_ref_;
  std::vector<JointState> states_;
  std::vector<JointGenerator> generators_;
  std::vector<unsigned char> decoded_;  ///< per skeleton joint: joints_ and their ancestors
  FkWorkspace ws_;
  Eigen::Matrix3Xd P_;
  Eigen::MatrixXd J_, J_y_, J_prop_;
  Eigen::Matrix3d J_left_;
  Eigen::Vector3d z_;
  Eigen::VectorXd y_;
  std::unique_ptr<gp::PosePrior::Workspace> gp_ws_;
  Eigen::MatrixXd J_mean_x_;
};

/// The joints that carry a metaball of `volume`, sorted (what a volume cost's FrameKinematics
/// evaluates).
std::vector<int> volume_joints(const BodyVolume& volume);

}  // namespace priortrack::costs
