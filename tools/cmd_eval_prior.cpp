// priortrack eval-prior --model MODEL [--json] [--training] [--subsample k] [--csv FILE] FILES...
//
// Generalisation of a learned GP prior (thesis ch. 7.1.2, figs. 7.3-7.4, 7.7-7.8): every test
// pose y (a frame of FILES, root canonicalised and put on the model's skeleton like `learn`
// does, encoded with the model's pose layout) gets its latent position initialised at the
// latent position of the nearest training pose (scaled metric |W (y - y_i)|), then
//   x^ = arg min_x L(x, y)                         (eq. 5.11; PosePrior::fit_latent, SCG)
// and its reconstruction error is
//   e = |y - mu_Y(x^)|                            (eq. 6.24; pose-vector units: radians for
//                                                   angular parameterisations)
// plus a 3-D figure: the mean distance (mm) over the joints below the root between forward
// kinematics of the original frame and of decode(mu_Y(x^)) with the frame's own root (so only
// the pose differs; entries the layout dropped as constant decode to their training value, so a
// test motion that moves them is charged for it). Positions layouts compare the joint-position
// entries directly.
//
// JSON keys: mean_error, median_error, max_error, poses, mean/median/max_joint_error_mm over all
// FILES together; jumps (consecutive training latent steps longer than 5x the median step,
// within sequences); learn_seconds (from the model context); files[] with the same figures per
// file; mean_nearest_training_error, the error of the nearest-neighbour baseline (the nearest
// training pose, unscaled metric) for comparison; training{} (with --training, or when no FILES are given) for the model's own training
// poses (their root from the template); largest_entry_errors, the five pose entries with the
// largest mean |y_j - mu_Y(x^)_j| (where an error comes from). A pca-motion model file is passed to
// eval_prior_pca_motion().
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli_common.h"
#include "priortrack/core/statistics.h"
#include "command_registry.h"
#include "model_commands.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/gpdm.h"
#include "priortrack/gp/model_file.h"
#include "priortrack/gp/sequences.h"
#include "priortrack/gp/sgplvm.h"
#include "priortrack/io/convert.h"
#include "priortrack/io/model_context.h"
#include "priortrack/io/motion_file.h"

namespace priortrack::cli {
namespace {

struct EvalPriorCliOptions {
  EvalPriorArgs args;
  bool training = false;
  int subsample = 1;
  std::string csv;
};

// The parts of an sgplvm / gpdm / bgpdm that the evaluation needs.
struct GpModel {
  std::string type;
  std::optional<gp::Sgplvm> sgplvm;
  std::optional<gp::Gpdm> gpdm;
  ModelContext context;

  const gp::PosePrior& prior() const { return sgplvm ? sgplvm->pose_prior() : gpdm->pose_prior(); }
  const Eigen::MatrixXd& latent() const { return sgplvm ? sgplvm->latent_positions() : gpdm->latent_positions(); }
  const std::vector<int>& lengths() const { return sgplvm ? sgplvm->sequence_lengths() : gpdm->sequence_lengths(); }
  gp::FitLatentResult fit(const Eigen::VectorXd& y) const { return sgplvm ? sgplvm->fit_latent(y) : gpdm->fit_latent(y); }
  /// Training poses (not mean-subtracted), replicated rows left out.
  Eigen::MatrixXd training_poses() const {
    const Eigen::MatrixXd& Y = sgplvm ? sgplvm->training_poses() : gpdm->training_poses();
    const Eigen::VectorXd& mean = sgplvm ? sgplvm->pose_mean() : gpdm->pose_mean();
    std::vector<Eigen::Index> rows;
    for (Eigen::Index i = 0; i < Y.rows(); ++i)
      if (!gpdm || gpdm->replica().empty() || !gpdm->replica()[static_cast<size_t>(i)]) rows.push_back(i);
    Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), Y.cols());
    for (size_t i = 0; i < rows.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = Y.row(rows[i]) + mean.transpose();
    return out;
  }
};

GpModel load_gp_model(const std::string& path) {
  GpModel m;
  m.type = gp::model_file_type(path);
  gp::ModelMetadata meta;
  if (m.type == "sgplvm")
    m.sgplvm.emplace(gp::Sgplvm::load(path, &meta));
  else if (m.type == "gpdm" || m.type == "bgpdm")
    m.gpdm.emplace(gp::Gpdm::load(path, &meta));
  else
    throw InvalidArgument("eval-prior: " + path + " holds a '" + m.type + "' model; expected sgplvm, gpdm, bgpdm or pca-motion");
  m.context = decode_model_context(meta.layout, meta.skeleton, path);
  return m;
}

struct PoseResult {
  double error = 0;        ///< |y - mu_Y(x^)|
  double joint_mm = 0;     ///< mean joint-position error (mm)
  double nearest = 0;      ///< |y - y_i| for the nearest training pose y_i (the nearest-neighbour baseline)
  Eigen::VectorXd residual;  ///< y - mu_Y(x^)
  int iterations = 0;
  bool converged = false;
};

nlohmann::json summarize(const std::vector<PoseResult>& results, const std::vector<std::string>& entry_names) {
  std::vector<double> e, mm;
  double sum_e = 0, sum_mm = 0, iters = 0, conv = 0, sum_nn = 0;
  for (const PoseResult& r : results) {
    sum_nn += r.nearest;
    e.push_back(r.error);
    mm.push_back(r.joint_mm);
    sum_e += r.error;
    sum_mm += r.joint_mm;
    iters += r.iterations;
    conv += r.converged;
  }
  const double n = std::max<double>(1, static_cast<double>(results.size()));
  nlohmann::json j;
  j["poses"] = results.size();
  j["mean_error"] = sum_e / n;
  j["median_error"] = percentile(e, 0.5);
  j["max_error"] = percentile(e, 1.0);
  j["mean_joint_error_mm"] = sum_mm / n;
  j["median_joint_error_mm"] = percentile(mm, 0.5);
  j["max_joint_error_mm"] = percentile(mm, 1.0);
  j["mean_nearest_training_error"] = sum_nn / n;
  // Which pose entries the error comes from: the five largest mean |y_j - mu_Y(x^)_j|.
  if (!results.empty() && static_cast<size_t>(results.front().residual.size()) == entry_names.size()) {
    Eigen::VectorXd per_entry = Eigen::VectorXd::Zero(results.front().residual.size());
    for (const PoseResult& r : results) per_entry += r.residual.cwiseAbs();
    per_entry /= n;
    std::vector<int> order(static_cast<size_t>(per_entry.size()));
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return per_entry[a] > per_entry[b]; });
    nlohmann::json top = nlohmann::json::array();
    for (size_t k = 0; k < std::min<size_t>(5, order.size()); ++k)
      top.push_back({{"entry", entry_names[static_cast<size_t>(order[k])]}, {"mean_abs_error", per_entry[order[k]]}});
    j["largest_entry_errors"] = top;
  }
  j["mean_fit_iterations"] = iters / n;
  j["converged_fraction"] = conv / n;
  return j;
}

// Mean distance between joint positions (joints 1..n-1; the root's own position is shared).
double joint_error_mm(const Kinematics& fk, const Eigen::VectorXd& dofs_a, const Eigen::VectorXd& dofs_b) {
  const Eigen::Matrix3Xd a = fk.positions(dofs_a), b = fk.positions(dofs_b);
  if (a.cols() <= 1) return 0;
  return (a - b).rightCols(a.cols() - 1).colwise().norm().mean();
}

// Positions layouts: mean distance over the joints' 3-entry blocks of the full pose vectors.
double position_entries_error_mm(const PoseLayout& layout, const Eigen::VectorXd& y, const Eigen::VectorXd& y_hat) {
  const Eigen::VectorXd a = layout.expand(y), b = layout.expand(y_hat);
  double sum = 0;
  int blocks = 0;
  for (int i = 0; i + 2 < layout.full_size(); i += 3) {
    sum += (a.segment<3>(i) - b.segment<3>(i)).norm();
    ++blocks;
  }
  return blocks ? sum / blocks : 0;
}

class Evaluator {
 public:
  explicit Evaluator(const GpModel& model)
      : model_(model), training_(model.training_poses()), ws_(model.prior()), mean_(model.prior().pose_dim()) {
    if (model.context.layout) fk_ = std::make_unique<Kinematics>(model.context.skeleton);
  }

  /// `y` in the layout's reduced vector; `original_dofs` (null for training rows) the frame it came from.
  PoseResult evaluate(const Eigen::VectorXd& y, const Eigen::VectorXd* original_dofs) {
    PoseResult r;
    const gp::FitLatentResult fit = model_.fit(y);
    model_.prior().mean(fit.x, ws_, mean_);
    r.residual = y - mean_;
    r.error = r.residual.norm();
    r.nearest = std::sqrt((training_.rowwise() - y.transpose()).rowwise().squaredNorm().minCoeff());
    r.iterations = fit.iterations;
    r.converged = fit.converged;
    const auto& layout = model_.context.layout;
    if (!layout) return r;
    if (layout->parameterization() == Parameterization::Positions) {
      r.joint_mm = position_entries_error_mm(*layout, y, mean_);
      return r;
    }
    const Eigen::VectorXd& reference = original_dofs ? *original_dofs : model_.context.template_dofs;
    const Eigen::VectorXd hat = layout->decode(mean_, reference);
    const Eigen::VectorXd original = original_dofs ? *original_dofs : layout->decode(y, reference);
    r.joint_mm = joint_error_mm(*fk_, original, hat);
    return r;
  }

 private:
  const GpModel& model_;
  Eigen::MatrixXd training_;  ///< training poses, not mean-subtracted
  gp::PosePrior::Workspace ws_;
  Eigen::VectorXd mean_;
  std::unique_ptr<Kinematics> fk_;
};

// `transferred` / `residual_rad`: whether the motion was put onto the model's skeleton, and the
// largest rotation misfit of that transfer (0 when exact).
Motion load_on_model_skeleton(const std::string& file, const EvalPriorArgs& a, const ModelContext& context, bool* transferred,
                              double* residual_rad) {
  Motion m = canonicalize_root(a.input.load(file));
  const Skeleton& s = context.skeleton;
  const bool same = m.skeleton.same_geometry(s);
  *transferred = !same;
  *residual_rad = 0;
  return same ? m : transfer_to_skeleton(m, s, residual_rad);
}

void run_eval_prior(const EvalPriorCliOptions& o) {
  const EvalPriorArgs& a = o.args;
  const auto t0 = std::chrono::steady_clock::now();
  if (gp::model_file_type(a.model) == "pca-motion") {
    eval_prior_pca_motion(a);
    return;
  }
  if (o.subsample < 1) throw InvalidArgument("eval-prior: --subsample must be >= 1, found " + std::to_string(o.subsample));
  const GpModel model = load_gp_model(a.model);
  if (!a.files.empty() && !model.context.layout)
    throw InvalidArgument("eval-prior: " + a.model +
                          " was learned from a plain matrix: it has no skeleton or pose layout to encode motion files with");
  Evaluator evaluator(model);
  nlohmann::json j;
  j["model"] = a.model;
  j["model_type"] = model.type;
  j["parameterization"] = model.context.layout ? std::string(parameterization_name(model.context.layout->parameterization()))
                                               : std::string("matrix");
  j["N"] = model.latent().rows();
  j["D"] = model.prior().pose_dim();
  j["latent_dim"] = model.latent().cols();
  j["learn_seconds"] = model.context.learn_seconds;
  j["jumps"] = gp::count_jumps(model.latent(), model.lengths());
  j["median_latent_step"] = gp::median_step(model.latent(), model.lengths());

  std::vector<std::string> names;  // pose-vector entry names (matrix models: column numbers)
  if (model.context.layout)
    names = model.context.layout->names();
  else {
    // The matrix's own column numbers: learn removed its constant columns.
    const nlohmann::json extra = nlohmann::json::parse(model.context.extra_json.empty() ? "{}" : model.context.extra_json);
    const std::vector<int> removed = extra.value("removed_columns", std::vector<int>());
    for (int c = 0; static_cast<int>(names.size()) < model.prior().pose_dim(); ++c)
      if (std::find(removed.begin(), removed.end(), c) == removed.end()) names.push_back("column " + std::to_string(c));
  }
  std::vector<PoseResult> all;
  nlohmann::json files = nlohmann::json::array();
  std::vector<std::string> csv_rows;
  for (const std::string& file : a.files) {
    bool transferred = false;
    double residual = 0;
    const Motion m = load_on_model_skeleton(file, a, model.context, &transferred, &residual);
    const Eigen::MatrixXd Y = model.context.layout->encode(m);
    std::vector<PoseResult> results;
    for (int i = 0; i < m.num_frames(); i += o.subsample) {
      const Eigen::VectorXd dofs = m.frame(i);
      results.push_back(evaluator.evaluate(Y.row(i).transpose(), &dofs));
      csv_rows.push_back(file + "," + std::to_string(i) + "," + std::to_string(results.back().error) + "," +
                         std::to_string(results.back().joint_mm));
    }
    nlohmann::json f = summarize(results, names);
    f["file"] = file;
    f["transferred"] = transferred;
    f["transfer_residual_rad"] = residual;
    files.push_back(f);
    all.insert(all.end(), results.begin(), results.end());
    progress("eval-prior: " + file + ": " + std::to_string(results.size()) + " poses, mean error " +
             std::to_string(f["mean_error"].get<double>()) + ", " + std::to_string(f["mean_joint_error_mm"].get<double>()) + " mm");
  }
  const bool training = o.training || a.files.empty();
  if (training) {
    const Eigen::MatrixXd Y = model.training_poses();
    std::vector<PoseResult> results;
    for (Eigen::Index i = 0; i < Y.rows(); ++i) {
      results.push_back(evaluator.evaluate(Y.row(i).transpose(), nullptr));
      csv_rows.push_back("training," + std::to_string(i) + "," + std::to_string(results.back().error) + "," +
                         std::to_string(results.back().joint_mm));
    }
    j["training"] = summarize(results, names);
    if (a.files.empty()) all = results;
  }
  const nlohmann::json overall = summarize(all, names);
  for (auto it = overall.begin(); it != overall.end(); ++it) j[it.key()] = it.value();
  j["files"] = files;
  j["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!o.csv.empty())
    write_file_atomic(o.csv, [&](std::ostream& out) {
      out << "source,frame,error,joint_error_mm\n";
      for (const std::string& row : csv_rows) out << row << "\n";
    });
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  auto line = [](const std::string& name, const nlohmann::json& s) {
    std::cout << "  " << std::left << std::setw(28) << name << std::right << std::setw(6) << s["poses"].get<int>() << std::fixed
              << std::setprecision(4) << std::setw(10) << s["mean_error"].get<double>() << std::setw(10)
              << s["median_error"].get<double>() << std::setw(10) << s["max_error"].get<double>() << std::setprecision(1)
              << std::setw(10) << s["mean_joint_error_mm"].get<double>() << "\n";
  };
  std::cout << model.type << " " << a.model << ": N = " << j["N"] << ", D = " << j["D"] << ", d = " << j["latent_dim"]
            << ", jumps " << j["jumps"] << ", learned in " << model.context.learn_seconds << " s\n"
            << "  source                       poses      mean    median       max   mean mm\n";
  for (const auto& f : files) line(f["file"].get<std::string>(), f);
  if (j.contains("training")) line("(training poses)", j["training"]);
}

void add_eval_prior(CLI::App& app) {
  auto o = std::make_shared<EvalPriorCliOptions>();
  auto* sub = app.add_subcommand("eval-prior", "Reconstruction errors of held-out poses under a learned prior (ch. 7.1.2)");
  sub->add_option("--model", o->args.model, "model file (sgplvm, gpdm, bgpdm or pca-motion)")->required();
  sub->add_option("files", o->args.files, "test motion files (FILE or FILE:START:END)");
  sub->add_flag("--json", o->args.json, "print JSON");
  sub->add_flag("--training", o->training, "GP models: also evaluate the model's own training poses");
  sub->add_option("--subsample", o->subsample, "GP models: evaluate every k-th frame of each file (default 1)");
  sub->add_option("--csv", o->csv, "GP models: per-pose errors as CSV");
  o->args.input.add_to(sub);
  sub->callback([o] { run_eval_prior(*o); });
}

}  // namespace
PRIORTRACK_COMMAND("eval-prior", 56, add_eval_prior);
}  // namespace priortrack::cli
