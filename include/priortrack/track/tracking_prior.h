// priortrack/track/tracking_prior.h — what the tracker needs from a learned prior.
//
// A tracked body is a skeleton whose pose vector y is defined by a PoseLayout (the prior's
// parameterisation, constant entries removed); the root's global pose g = (z, o) is tracked
// separately (thesis ch. 5.2, 6.2). The prior over (x, y) is one of
//   none    — joint limits of the skeleton + second-order smoothness only (the baseline);
//   sgplvm  — L(x, y) of eq. 5.11 per frame (E_1, eq. 5.19) + smoothness of y (E_2, eq. 5.22);
//   gpdm / bgpdm — L(x, y) per frame + the annealed window dynamics of eqs. 6.14-6.17 (eq. 6.26).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>

#include "priortrack/body/skeleton.h"
#include "priortrack/gp/dynamics_prior.h"
#include "priortrack/gp/pose_prior.h"
#include "priortrack/motion/pose_layout.h"
#include "priortrack/motion/root_statistics.h"

namespace priortrack {

enum class PriorKind : unsigned char { None, Sgplvm, Gpdm };

struct TrackingPrior {
  PriorKind kind = PriorKind::None;
  std::string model_type = "none";          ///< "none", "sgplvm", "gpdm", "bgpdm"
  std::shared_ptr<const PoseLayout> layout; ///< y <-> DOFs; its skeleton is the tracked body
  Eigen::VectorXd template_dofs;            ///< DOF vector for channels outside the layout (root)
  std::optional<gp::PosePrior> pose;        ///< sgplvm, gpdm, bgpdm
  std::optional<gp::DynamicsPrior> dynamics;///< gpdm, bgpdm
  double fps = 0.0;                         ///< rate of the training poses (0: unknown)
  /// Candidates for the initialisation of ch. 5.2.3: training poses (rows, reduced layout
  /// vectors, not mean-subtracted) and their latent positions (rows; empty for `none`).
  Eigen::MatrixXd init_poses;
  Eigen::MatrixXd init_latents;
  /// How the training root moved and leaned in its own frame (motion/root_statistics.h; model
  /// files learned from motions carry them): the tracker's root-direction terms. Empty: no term.
  std::optional<RootFrameStatistics> root_velocity;
  std::optional<RootFrameStatistics> root_up;
  std::optional<RootFrameStatistics> root_turn;
  /// The up vector given the pose (the pelvis's sway within a cycle; model files learned from
  /// motions since the up term has it): the up term's mean follows the tracked pose. Empty: the
  /// term uses root_up's one mean.
  std::optional<RootUpGivenPose> root_up_given_pose;

  const Skeleton& skeleton() const { return layout->skeleton(); }
  int pose_dim() const { return layout->size(); }
  int latent_dim() const { return pose ? pose->latent_dim() : 0; }
  /// Throws InvalidArgument when the parts do not fit together.
  void validate() const;
};

/// The `none` prior on `skeleton`: native Euler angles of every non-root DOF (so that joint
/// limits apply directly), initial pose `template_dofs` (e.g. a motion's first frame; zeros
/// when empty).
TrackingPrior make_none_prior(const Skeleton& skeleton, const Eigen::VectorXd& template_dofs = {});

}  // namespace priortrack
