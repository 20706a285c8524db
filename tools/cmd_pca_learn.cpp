// learn_pca_motion() — `priortrack learn --model pca-motion [--samples M] [--variance 0.9 |
// --dims d] [--param euler|expmap|quat|cossin] [--labels FILE.csv] [--speeds FILE.csv]
// --out MODEL FILES... [--asf SKEL]`: the PCA motion model of thesis ch. 4.1 (cmd_learn.cpp
// parses the shared options and calls this for --model pca-motion). Prints the Q(d) curve.
#include <chrono>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "command_registry.h"
#include "model_commands.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/pca/motion_pca.h"
#include "priortrack/pca/motion_sources.h"

namespace priortrack::cli {

void learn_pca_motion(const LearnArgs& args) {
  if (args.files.empty()) throw InvalidArgument("learn --model pca-motion: expected motion files, found none");
  if (args.out.empty()) throw InvalidArgument("learn --model pca-motion: --out MODEL is required");
  if (!args.matrix.empty()) throw InvalidArgument("learn --model pca-motion: --matrix is not supported (motion vectors need motions)");
  const auto t0 = std::chrono::steady_clock::now();
  pca::MotionSourceOptions so;
  so.asf = args.input.asf_path();
  so.bvh = args.input.bvh();
  so.labels_csv = args.labels;
  so.parameters_csv = args.speeds;
  // The thesis's motion vectors hold joint angles: an empty --param means the database's default.
  const pca::MotionDatabaseOptions dbo = args.pca_model.database(args.param);
  const pca::MotionDatabase db = pca::database_from_files(args.files, so, dbo);
  const pca::MotionPcaOptions po = args.pca_model.model();
  const pca::MotionPca model = pca::MotionPca::learn(db, po);
  pca::write_motion_pca(args.out, model);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::cout << "pca-motion model: " << db.num_vectors() << " " << pca::motion_kind_name(model.kind()) << " motion vectors of M = "
            << model.samples() << " poses x D = " << model.pose_size() << " entries (" << parameterization_name(model.layout().parameterization())
            << "), d = " << model.dims() << (po.dims > 0 ? " (given)" : " (smallest with Q(d) >= " + std::to_string(po.variance) + ")")
            << "\n  d   lambda_d      Q(d)\n";
  const Eigen::VectorXd q = model.q_curve();
  for (Eigen::Index i = 0; i < q.size(); ++i)
    std::cout << "  " << std::setw(2) << i + 1 << "  " << std::setw(10) << std::setprecision(4) << model.eigenvalues()[i] << "  "
              << std::fixed << std::setprecision(4) << q[i] << std::defaultfloat << (i + 1 == model.dims() ? "  <- d" : "") << "\n";
  std::cout << "wrote " << args.out << " (" << seconds << " s)\n";
  if (!args.report.empty()) {
    nlohmann::json j;
    j["model_type"] = pca::kPcaModelType;
    j["seconds"] = seconds;
    j["vectors"] = db.num_vectors();
    j["samples"] = model.samples();
    j["pose_size"] = model.pose_size();
    j["dims"] = model.dims();
    j["q_of_d"] = std::vector<double>(q.data(), q.data() + q.size());
    j["converged"] = true;  // PCA is closed-form
    j["iterations"] = 0;
    write_file_atomic(args.report, j.dump(2) + "\n");
  }
}

}  // namespace priortrack::cli
