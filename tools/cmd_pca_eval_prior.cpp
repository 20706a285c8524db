// eval_prior_pca_motion() — `priortrack eval-prior --model MODEL [--json] [FILES...]`: the
// PCA motion model's Q(d) curve (eq. 4.5) and dimensions; with motion files, how well their
// cycles are reconstructed by the d eigen-motions (eq. 4.16), which class they are nearest, and
// their joint-limit violations and foot heights (to compare with `sample`'s).
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "model_commands.h"
#include "priortrack/core/error.h"
#include "priortrack/pca/motion_pca.h"
#include "priortrack/pca/motion_sources.h"
#include "priortrack/pca/recognition.h"
#include "priortrack/pca/synthesis.h"

namespace priortrack::cli {

void eval_prior_pca_motion(const EvalPriorArgs& args) {
  const pca::MotionPca model = pca::read_motion_pca(args.model);
  nlohmann::json j;
  const Eigen::VectorXd q = model.q_curve();
  j["model_type"] = pca::kPcaModelType;
  j["kind"] = std::string(pca::motion_kind_name(model.kind()));
  j["parameterization"] = std::string(parameterization_name(model.layout().parameterization()));
  j["samples"] = model.samples();
  j["pose_size"] = model.pose_size();
  j["dims"] = model.dims();
  j["variance_target"] = model.variance_target();
  j["q_of_d"] = std::vector<double>(q.data(), q.data() + q.size());
  j["eigenvalues"] = std::vector<double>(model.eigenvalues().data(), model.eigenvalues().data() + model.eigenvalues().size());
  j["training_vectors"] = model.training_info().size();
  nlohmann::json files = nlohmann::json::array();
  if (!args.files.empty()) {
    pca::MotionSourceOptions so;
    so.asf = args.input.asf_path();
    so.bvh = args.input.bvh();
    const pca::Recognizer rec(model);
    for (const pca::MotionSource& s : pca::load_motion_sources(args.files, so)) {
      const pca::EncodedMotion e = pca::encode_motion(s, model.layout(), model.database_options());
      nlohmann::json f;
      f["file"] = s.name;
      f["segments"] = e.vectors.rows();
      // The same plausibility figures as `sample` reports, for comparing samples with data.
      const pca::Plausibility pl = pca::check_plausibility(s.motion, model.up());
      f["limit_violation_fraction"] = pl.violating_fraction;
      f["limit_violating_dofs"] = pl.violations.size();
      f["foot_height_mm"] = {pl.lowest_foot_min_mm, pl.lowest_foot_max_mm, pl.highest_foot_max_mm};
      if (e.vectors.rows() > 0) {
        double sq = 0;
        Eigen::VectorXd mean_x = Eigen::VectorXd::Zero(model.dims());
        for (Eigen::Index i = 0; i < e.vectors.rows(); ++i) {
          const Eigen::VectorXd y = e.vectors.row(i).transpose();
          const Eigen::VectorXd x = model.project(y);
          sq += (model.reconstruct(x) - y).squaredNorm() / static_cast<double>(y.size());
          mean_x += x;
        }
        f["reconstruction_rms"] = std::sqrt(sq / static_cast<double>(e.vectors.rows()));
        const pca::Prediction p = rec.classify(mean_x / static_cast<double>(e.vectors.rows()));
        f["nearest_label"] = p.label;
        f["distance"] = p.distance;
      }
      files.push_back(f);
    }
    j["files"] = files;
  }
  if (args.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << "pca-motion model " << args.model << ": d = " << model.dims() << ", Q(d) = " << model.q_of_d(model.dims())
            << ", M = " << model.samples() << ", D = " << model.pose_size() << ", " << model.training_info().size()
            << " training vectors\n";
  for (const auto& f : files)
    std::cout << "  " << f["file"].get<std::string>() << ": " << f["segments"] << " segments"
              << (f.contains("reconstruction_rms") ? ", reconstruction RMS " + std::to_string(f["reconstruction_rms"].get<double>()) +
                                                         ", nearest " + f["nearest_label"].get<std::string>()
                                                   : std::string())
              << "\n";
}

}  // namespace priortrack::cli
