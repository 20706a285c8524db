#include "priortrack/track/tracking_prior.h"

#include "priortrack/core/error.h"

namespace priortrack {

void TrackingPrior::validate() const {
  if (!layout) throw InvalidArgument("tracking prior '" + model_type + "' has no pose layout");
  const int D = layout->size();
  if (template_dofs.size() != layout->skeleton().num_dofs())
    throw InvalidArgument("tracking prior '" + model_type + "': template has " + std::to_string(template_dofs.size()) +
                          " DOFs, skeleton " + std::to_string(layout->skeleton().num_dofs()));
  if (kind != PriorKind::None && !pose) throw InvalidArgument("tracking prior '" + model_type + "' has no pose GP");
  if (kind == PriorKind::Gpdm && !dynamics) throw InvalidArgument("tracking prior '" + model_type + "' has no dynamics GP");
  if (pose && pose->pose_dim() != D)
    throw InvalidArgument("tracking prior '" + model_type + "': GP pose dimension " + std::to_string(pose->pose_dim()) +
                          " differs from the layout's " + std::to_string(D));
  if (dynamics && pose && dynamics->latent_dim() != pose->latent_dim())
    throw InvalidArgument("tracking prior '" + model_type + "': latent dimensions of the pose and dynamics GPs differ");
  if (init_poses.rows() > 0 && init_poses.cols() != D)
    throw InvalidArgument("tracking prior '" + model_type + "': initial poses have the wrong dimension");
  if (kind != PriorKind::None && init_latents.rows() != init_poses.rows())
    throw InvalidArgument("tracking prior '" + model_type + "': initial latents and poses differ in number");
}

TrackingPrior make_none_prior(const Skeleton& skeleton, const Eigen::VectorXd& template_dofs) {
  TrackingPrior p;
  p.kind = PriorKind::None;
  p.model_type = "none";
  PoseLayoutOptions o;
  o.parameterization = Parameterization::Euler;
  p.layout = std::make_shared<const PoseLayout>(skeleton, o);
  p.template_dofs = template_dofs.size() ? template_dofs : Eigen::VectorXd::Zero(skeleton.num_dofs());
  if (p.template_dofs.size() != skeleton.num_dofs())
    throw InvalidArgument("none prior: template has " + std::to_string(p.template_dofs.size()) + " DOFs, skeleton '" +
                          skeleton.name + "' " + std::to_string(skeleton.num_dofs()));
  p.init_poses = p.layout->encode(p.template_dofs, nullptr).transpose();
  p.validate();
  return p;
}

}  // namespace priortrack
