#include "priortrack/track/prior_file.h"

#include "priortrack/core/error.h"

namespace priortrack {

namespace {
TrackingPrior base_prior(const ModelContext& context, const std::string& type) {
  if (!context.layout)
    throw InvalidArgument("a '" + type + "' model without a pose layout (learned from a plain matrix?) cannot be used for tracking");
  TrackingPrior p;
  p.model_type = type;
  p.layout = std::make_shared<const PoseLayout>(*context.layout);
  p.template_dofs = context.template_dofs.size() == context.skeleton.num_dofs()
                        ? context.template_dofs
                        : Eigen::VectorXd::Zero(context.skeleton.num_dofs());
  p.fps = context.fps;
  p.root_velocity = parse_root_statistics(context.extra_json, "root_velocity", "the model's extra");
  p.root_up = parse_root_statistics(context.extra_json, "root_up", "the model's extra");
  p.root_turn = parse_root_statistics(context.extra_json, "root_turn", "the model's extra");
  p.root_up_given_pose = parse_root_up_given_pose(context.extra_json, p.layout->size(), "the model's extra");
  return p;
}
}  // namespace

TrackingPrior make_tracking_prior(const ModelContext& context, const gp::Gpdm& model) {
  TrackingPrior p = base_prior(context, model.model_type());
  p.kind = PriorKind::Gpdm;
  p.pose = model.pose_prior();
  p.dynamics = model.dynamics();
  p.init_poses = model.training_poses().rowwise() + model.pose_mean().transpose();
  p.init_latents = model.latent_positions();
  p.validate();
  return p;
}

TrackingPrior make_tracking_prior(const ModelContext& context, const gp::Sgplvm& model) {
  TrackingPrior p = base_prior(context, "sgplvm");
  p.kind = PriorKind::Sgplvm;
  p.pose = model.pose_prior();
  p.init_poses = model.training_poses().rowwise() + model.pose_mean().transpose();
  p.init_latents = model.latent_positions();
  p.validate();
  return p;
}

TrackingPrior load_tracking_prior(const std::filesystem::path& path) {
  const std::string type = gp::model_file_type(path);
  gp::ModelMetadata meta;
  if (type == "gpdm" || type == "bgpdm") {
    const gp::Gpdm model = gp::Gpdm::load(path, &meta);
    return make_tracking_prior(decode_model_context(meta.layout, meta.skeleton, path.string()), model);
  }
  if (type == "sgplvm") {
    const gp::Sgplvm model = gp::Sgplvm::load(path, &meta);
    return make_tracking_prior(decode_model_context(meta.layout, meta.skeleton, path.string()), model);
  }
  throw ParseError(path.string(), 0, "a GP prior model (sgplvm, gpdm or bgpdm) for tracking", "model type '" + type + "'");
}

}  // namespace priortrack
