// priortrack sample --model MODEL --frames n --out motion.bvh [--seed s] [--mode fair|marginal|mean]
//   [--start-pose i] [--report SAMPLE.json] [--latent-csv FILE] [--sigma r (pca-motion)]
//
// A motion drawn from a learned GPDM / Balanced GPDM (thesis ch. 6.1, fig. 6.3f):
//  * latent trajectory: starts at the latent position of training pose `--start-pose` (default
//    0, the first pose of the first training sequence — the model's template frame) and follows
//    the dynamics GP (gp/dynamics_prior.h): `fair` draws an exact sample of the GP (every drawn
//    transition joins the conditioning set, DynamicsSampling::kSequential), `marginal` draws
//    each step from the training GP alone, `mean` follows the mean prediction mu_X;
//  * poses: mu_Y(x_t) (eq. 6.24) decoded through the model's pose layout; frame t uses frame
//    t-1 as the reference for the Euler solution;
//  * root (global pose g, not modelled by the GP prior, ch. 5.2): the template's root rotation is
//    held, and the root translation moves with the training data's mean horizontal root
//    velocity along the first training sequence's direction of travel (recorded by `learn`),
//    so that a sampled walk advances like the training walks instead of walking in place;
//  * the motion is written on the model's (root-canonicalised) training skeleton at the model's
//    pose rate (source rate / subsample).
// A trajectory that diverges (the linear part of the dynamics kernel extrapolates without
// bound far from the data) is an error, not a motion of non-finite numbers.
// An sgplvm has no dynamics: sampling it is refused with a clear error (a random walk in its
// latent space would not be a motion model). pca-motion models are passed to sample_pca_motion().
//
// SAMPLE.json: frames, mode, seed, start_pose, median_training_step (median |x_t+1 - x_t| of the
// training latent trajectories), and the distance of every sampled latent point to the nearest
// training latent point in units of that step: mean / median / max / fraction within 1 and 2 steps.
#include <Eigen/Core>
#include <algorithm>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "priortrack/core/statistics.h"
#include "command_registry.h"
#include "model_commands.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/gpdm.h"
#include "priortrack/gp/model_file.h"
#include "priortrack/gp/sequences.h"
#include "priortrack/io/model_context.h"
#include "priortrack/io/motion_file.h"

namespace priortrack::cli {
namespace {

struct SampleCliOptions {
  SampleArgs args;
  int start_pose = 0;
  std::string report, latent_csv;
};

gp::DynamicsSampling parse_mode(const std::string& mode) {
  if (mode == "fair") return gp::DynamicsSampling::kSequential;
  if (mode == "marginal") return gp::DynamicsSampling::kMarginal;
  if (mode == "mean") return gp::DynamicsSampling::kMean;
  throw InvalidArgument("sample: --mode must be fair, marginal or mean, found '" + mode + "'");
}

Eigen::Vector3d json_vector(const nlohmann::json& extra, const char* key) {
  if (!extra.contains(key) || !extra[key].is_array() || extra[key].size() != 3) return Eigen::Vector3d::Zero();
  return Eigen::Vector3d(extra[key][0].get<double>(), extra[key][1].get<double>(), extra[key][2].get<double>());
}

void run_sample(const SampleCliOptions& o) {
  const SampleArgs& a = o.args;
  const std::string type = gp::model_file_type(a.model);
  if (type == "pca-motion") {
    sample_pca_motion(a);
    return;
  }
  if (type == "sgplvm")
    throw InvalidArgument("sample: " + a.model + " is an sgplvm, which has no dynamics to sample motions from; learn a gpdm or bgpdm");
  if (type != "gpdm" && type != "bgpdm")
    throw InvalidArgument("sample: " + a.model + " holds a '" + type + "' model; expected gpdm, bgpdm or pca-motion");
  if (a.out.empty()) throw InvalidArgument("sample: --out FILE (.bvh or .amc) is required");
  if (a.frames < 2) throw InvalidArgument("sample: --frames must be >= 2, found " + std::to_string(a.frames));
  const gp::DynamicsSampling mode = parse_mode(a.mode);
  gp::ModelMetadata meta;
  const gp::Gpdm model = gp::Gpdm::load(a.model, &meta);
  const ModelContext context = decode_model_context(meta.layout, meta.skeleton, a.model);
  if (!context.layout)
    throw InvalidArgument("sample: " + a.model + " was learned from a plain matrix: it has no skeleton or pose layout to write a motion with");
  if (context.layout->parameterization() == Parameterization::Positions)
    throw InvalidArgument("sample: " + a.model + " uses joint positions, which cannot be decoded into joint angles (" +
                          positions_not_decodable_reason() + ")");
  if (o.start_pose < 0 || o.start_pose >= model.size())
    throw InvalidArgument("sample: --start-pose must be in [0, " + std::to_string(model.size()) + "), found " +
                          std::to_string(o.start_pose));

  const Eigen::VectorXd x0 = model.latent_positions().row(o.start_pose).transpose();
  const Eigen::MatrixXd X = model.dynamics().sample(x0, a.frames - 1, a.seed, mode);
  for (Eigen::Index t = 0; t < X.rows(); ++t)
    if (!X.row(t).allFinite())
      throw InvalidArgument("sample: the latent trajectory of " + a.model + " diverged (non-finite at frame " + std::to_string(t) +
                            ", seed " + std::to_string(a.seed) + ", mode " + a.mode +
                            "): far from the training data the dynamics' linear kernel term extrapolates without bound; "
                            "try --mode mean, another seed, or a model learned for longer");
  const Eigen::MatrixXd poses = model.mean_poses(X);
  Motion m;
  m.skeleton = context.skeleton;
  const double fps = context.fps > 0 ? context.fps : 30.0;
  m.frame_time = 1.0 / fps;
  m.frames = context.layout->decode_rows(poses, context.template_dofs);
  const nlohmann::json extra = nlohmann::json::parse(context.extra_json.empty() ? "{}" : context.extra_json);
  const Eigen::Vector3d velocity = json_vector(extra, "root_velocity_mm_per_frame");
  const Joint& root = m.skeleton.joint(0);
  for (int c = 0; c < root.num_dofs(); ++c) {
    const Channel ch = root.channels[static_cast<size_t>(c)];
    const int axis = ch == Channel::Xposition ? 0 : ch == Channel::Yposition ? 1 : ch == Channel::Zposition ? 2 : -1;
    if (axis < 0) continue;
    for (int t = 0; t < m.num_frames(); ++t) m.frames(t, root.first_dof + c) += t * velocity[axis];
  }
  m.source = a.out;
  m.validate();
  save_motion(a.out, m);

  // How close the sampled latent trajectory stays to the training data.
  const Eigen::MatrixXd& train = model.latent_positions();
  const double step = gp::median_step(train, model.sequence_lengths());
  std::vector<double> dist(static_cast<size_t>(X.rows()));
  for (Eigen::Index t = 0; t < X.rows(); ++t)
    dist[static_cast<size_t>(t)] = std::sqrt((train.rowwise() - X.row(t)).rowwise().squaredNorm().minCoeff()) / step;
  double mean = 0, within1 = 0, within2 = 0;
  for (double v : dist) {
    mean += v;
    within1 += v <= 1.0;
    within2 += v <= 2.0;
  }
  const double n = static_cast<double>(dist.size());
  mean /= n;
  std::cout << "sampled " << m.num_frames() << " frames (" << a.mode << ", seed " << a.seed << ") from " << type
            << " latent position of training pose " << o.start_pose << "\nwrote " << a.out << " at " << fps << " Hz\n"
            << "distance to the nearest training latent point: mean " << std::setprecision(4) << mean << ", max "
            << percentile(dist, 1.0) << " median training steps (" << step << ")\n";
  if (!o.latent_csv.empty()) {
    write_file_atomic(o.latent_csv, [&](std::ostream& out) {
      out << "frame";
      for (Eigen::Index c = 0; c < X.cols(); ++c) out << ",x" << c;
      out << ",nearest_steps\n" << std::setprecision(10);
      for (Eigen::Index t = 0; t < X.rows(); ++t) {
        out << t;
        for (Eigen::Index c = 0; c < X.cols(); ++c) out << "," << X(t, c);
        out << "," << dist[static_cast<size_t>(t)] << "\n";
      }
    });
  }
  if (!o.report.empty()) {
    nlohmann::json j;
    j["model"] = a.model;
    j["model_type"] = type;
    j["frames"] = m.num_frames();
    j["fps"] = fps;
    j["mode"] = a.mode;
    j["seed"] = a.seed;
    j["start_pose"] = o.start_pose;
    j["median_training_step"] = step;
    j["nearest_training_distance_steps"] = {{"mean", mean},
                                            {"median", percentile(dist, 0.5)},
                                            {"p95", percentile(dist, 0.95)},
                                            {"max", percentile(dist, 1.0)},
                                            {"within_1_step", within1 / n},
                                            {"within_2_steps", within2 / n}};
    j["root_velocity_mm_per_frame"] = {velocity.x(), velocity.y(), velocity.z()};
    write_file_atomic(o.report, j.dump(2) + "\n");
  }
}

void add_sample(CLI::App& app) {
  auto o = std::make_shared<SampleCliOptions>();
  auto* sub = app.add_subcommand("sample", "Draw a motion from a learned gpdm / bgpdm (or pca-motion) model");
  sub->add_option("--model", o->args.model, "model file")->required();
  sub->add_option("--out", o->args.out, "motion file to write (.bvh or .amc)")->required();
  sub->add_option("--frames", o->args.frames, "number of frames (default 300)");
  sub->add_option("--seed", o->args.seed, "random seed (default 1)");
  sub->add_option("--mode", o->args.mode, "gpdm: fair (exact GP sample) | marginal | mean (default fair)");
  sub->add_option("--start-pose", o->start_pose, "gpdm: training pose whose latent position starts the trajectory (default 0)");
  sub->add_option("--report", o->report, "SAMPLE.json: distance of the sampled latent points to the training ones");
  sub->add_option("--latent-csv", o->latent_csv, "gpdm: write the sampled latent trajectory as CSV");
  sub->add_option("--sigma", o->args.sigma, "pca-motion: Mahalanobis radius of the sample (0 = mean motion)");
  sub->callback([o] { run_sample(*o); });
}

}  // namespace
PRIORTRACK_COMMAND("sample", 52, add_sample);
}  // namespace priortrack::cli
