// priortrack learn --model sgplvm|gpdm|bgpdm|pca-motion --out MODEL FILES... — learn a prior.
//
//   --latent-dim d [--active-set m] [--param expmap|quat|euler|cossin|position]
//   [--init pca|isomap|lle|laplacian|circle] [--subsample k] [--iters n] [--optimizer lbfgs|scg]
//   [--replicate-first] [--cycles-only] [--report LEARN.json] [--asf SKEL]
//   or, instead of motion files, --matrix FILE.txt [--sequence-lengths n1,n2,...]
//
// GP priors (thesis ch. 5.1 SGPLVM, ch. 6.1 GPDM and Balanced GPDM). From motion files (steps 1-3:
// io/training_set.h load_training_set):
//  1. every file (FILE or FILE:START:END) is loaded and its root canonicalised
//     (io/convert.h canonicalize_root), so that the two iClone root layouts give one pose
//     vector; files whose skeleton differs from the first file's (another subject with the
//     same joint names) are transferred onto the first file's skeleton (transfer_to_skeleton);
//     every file must have the same frame rate;
//  2. --cycles-only keeps the detected complete gait cycles (motion/cycles.h), each run of
//     consecutive cycles one sequence; otherwise each file is one sequence;
//  3. --subsample k keeps frames 0, k, 2k, ... of each sequence (the model's rate is the
//     source rate / k);
//  4. the pose layout (motion/pose_layout.h; joint angles without the root's global pose,
//     ch. 5.2) drops the entries that never vary (ch. 5.1.2) and stores the mean;
//  5. the model is learned and written with its model context (io/model_context.h): the
//     canonical skeleton, the layout, template DOFs = the first training frame, the rate, the
//     training files and sequence lengths, the learning time, and in "extra" the options and
//     the mean root velocity that `sample` uses.
// From --matrix: one pose per row (whitespace-separated numbers; blank lines and lines
// starting with '#' are skipped); constant columns are removed (and listed in the report); the
// model has no skeleton or layout, so `sample`, `eval-prior` and `track` refuse it.
//
// Progress (iteration, objective, gradient norm, ETA) goes to stderr about 20 times per run when
// stderr is a terminal or with --progress, never with --quiet; LEARN.json
// has seconds, iterations, objective, converged and the details listed in write_report().
#include <algorithm>
#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

#include "cli_common.h"
#include "command_registry.h"
#include "model_commands.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/gpdm.h"
#include "priortrack/gp/sequences.h"
#include "priortrack/gp/sgplvm.h"
#include "priortrack/io/convert.h"
#include "priortrack/io/model_context.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/io/training_set.h"
#include "priortrack/motion/root_statistics.h"
#include "priortrack/motion/cycles.h"
#include "priortrack/motion/normalize.h"
#include "priortrack/motion/pose_layout.h"
#include "priortrack/motion/resample.h"

namespace priortrack::cli {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// ---- plain matrices ------------------------------------------------------------------------

struct NumericMatrix {
  Eigen::MatrixXd values;
};

NumericMatrix read_numeric_matrix(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open matrix file '" + path + "'");
  std::vector<std::vector<double>> rows;
  std::string line;
  int line_number = 0;
  int first_row_line = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string token;
    std::vector<double> row;
    while (ss >> token) {
      if (row.empty() && token[0] == '#') break;  // comment line
      try {
        size_t used = 0;
        const double v = std::stod(token, &used);
        if (used != token.size()) throw std::invalid_argument(token);
        if (!std::isfinite(v)) throw ParseError(path, line_number, "a finite number", priortrack::quoted(token));
        row.push_back(v);
      } catch (const std::logic_error&) {
        throw ParseError(path, line_number, "a number (one pose per row, whitespace separated)", priortrack::quoted(token));
      }
    }
    if (row.empty()) continue;
    if (!rows.empty() && row.size() != rows.front().size())
      throw ParseError(path, line_number,
                       std::to_string(rows.front().size()) + " numbers per row (as on line " + std::to_string(first_row_line) + ")",
                       std::to_string(row.size()));
    if (rows.empty()) first_row_line = line_number;
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw ParseError(path, line_number, "at least one row of numbers", "no numbers");
  NumericMatrix m;
  m.values.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows.front().size()));
  for (size_t i = 0; i < rows.size(); ++i)
    for (size_t j = 0; j < rows[i].size(); ++j) m.values(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = rows[i][j];
  return m;
}

std::vector<int> parse_lengths(const std::string& text) {
  std::vector<int> out;
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, ',');) {
    try {
      size_t used = 0;
      const int v = std::stoi(part, &used);
      if (used != part.size() || v < 1) throw std::invalid_argument(part);
      out.push_back(v);
    } catch (const std::logic_error&) {
      throw InvalidArgument("--sequence-lengths: expected positive integers n1,n2,..., found '" + part + "'");
    }
  }
  return out;
}

// ---- motion files ----------------------------------------------------------------------------

TrainingSet load_training_motions(const LearnArgs& a) {
  TrainingSetOptions options;
  options.subsample = a.subsample;
  options.cycles_only = a.cycles_only;
  return load_training_set(a.files, options, a.input.asf_path(), a.input.bvh());
}

// ---- learning ----------------------------------------------------------------------------------

// Progress goes to stderr when it is a terminal (or with --progress), never with --quiet.
struct ProgressMode {
  bool quiet = false;
  bool force = false;
  bool enabled() const { return !quiet && (force || ::isatty(STDERR_FILENO)); }
};
ProgressMode& progress_mode() {
  static ProgressMode mode;
  return mode;
}
void learn_progress(const std::string& line) {
  if (progress_mode().enabled()) progress(line);
}

gp::OptimizerOptions optimizer_options(const LearnArgs& a) {
  gp::OptimizerOptions o;
  o.method = gp::parse_optimizer_method(a.optimizer);
  o.max_iterations = a.iters;
  if (!progress_mode().enabled()) return o;
  const int every = std::max(1, a.iters / 20);
  auto last_print = std::make_shared<double>(-1e9);
  const int total = a.iters;
  o.progress = [every, last_print, total](const gp::IterationReport& r) {
    if (r.iteration == 1 || r.iteration % every == 0 || r.seconds - *last_print > 10.0) {
      *last_print = r.seconds;
      // Iterations cost about the same: the remaining ones at the mean rate so far (an upper
      // bound when the optimiser converges before the limit).
      const double eta = r.iteration > 0 ? r.seconds / r.iteration * std::max(0, total - r.iteration) : 0.0;
      std::ostringstream line;
      line << "learn: iteration " << std::setw(5) << r.iteration << "/" << total << "  objective " << std::setprecision(10)
           << r.objective << "  |gradient| " << std::setprecision(4) << r.gradient_norm << "  " << std::fixed
           << std::setprecision(1) << r.seconds << " s, ETA " << eta << " s";
      progress(line.str());
    }
  };
  return o;
}

struct Learned {
  std::string type;
  gp::LearnSummary summary;
  double seconds = 0;
  int jumps = 0;
  int closed = -1;  ///< gpdm / bgpdm: sequences closed into loops (-1: no dynamics)
  int rows = 0, dim = 0;
  std::vector<int> lengths;  ///< as learned (with replicas)
  nlohmann::json details;
  std::function<void(const gp::ModelMetadata&)> save;
};

Learned learn_gp(const LearnArgs& a, const Eigen::MatrixXd& poses, const std::vector<int>& lengths) {
  Learned out;
  out.type = a.model;
  const gp::LatentInit init = gp::parse_latent_init(a.init);
  const auto t0 = Clock::now();
  if (a.model == "sgplvm") {
    if (a.replicate_first) throw InvalidArgument("learn: --replicate-first is for gpdm / bgpdm (an sgplvm has no dynamics)");
    if (a.sparse > 0) throw InvalidArgument("learn: --sparse is for gpdm / bgpdm (an sgplvm uses --active-set)");
    gp::SgplvmOptions o;
    o.latent_dim = a.latent_dim;
    o.init = init;
    o.active_set_size = a.active_set;
    o.optimizer = optimizer_options(a);
    auto model = std::make_shared<gp::Sgplvm>(gp::Sgplvm::learn(poses, lengths, o, &out.summary));
    out.seconds = seconds_since(t0);
    out.jumps = gp::count_jumps(model->latent_positions(), model->sequence_lengths());
    out.rows = model->size();
    out.dim = model->pose_dim();
    out.lengths = model->sequence_lengths();
    out.details["active_set"] = model->active_set().size();
    out.details["pose_kernel"] = {{"beta1", model->kernel().beta1}, {"beta2", model->kernel().beta2}, {"beta3", model->kernel().beta3}};
    out.save = [model, path = a.out](const gp::ModelMetadata& meta) { model->save(path, meta); };
    return out;
  }
  if (a.model != "gpdm" && a.model != "bgpdm")
    throw InvalidArgument("learn: --model must be sgplvm, gpdm, bgpdm or pca-motion, found '" + a.model + "'");
  if (a.active_set > 0) throw InvalidArgument("learn: --active-set is for --model sgplvm (a GPDM uses every pose)");
  gp::GpdmOptions o;
  o.latent_dim = a.latent_dim;
  o.init = init;
  o.balanced = a.model == "bgpdm";
  o.data.replicate_first_pose = a.replicate_first;
  o.data.close_cycles = gp::parse_close_cycles(a.close_cycles);
  o.optimizer = optimizer_options(a);
  o.inducing = a.sparse;
  o.threads = a.threads;
  auto model = std::make_shared<gp::Gpdm>(gp::Gpdm::learn(poses, lengths, o, &out.summary));
  out.seconds = seconds_since(t0);
  out.jumps = gp::count_jumps(model->latent_positions(), model->sequence_lengths());
  out.rows = model->size();
  out.dim = model->pose_dim();
  out.lengths = model->sequence_lengths();
  out.closed = static_cast<int>(std::count(model->closed_sequences().begin(), model->closed_sequences().end(), true));
  out.details["closed_sequences"] = out.closed;
  nlohmann::json ratios = nlohmann::json::array();  // |last - first| / median step per learned sequence (training_data.h)
  for (double r : gp::closure_ratios(model->training_poses(), model->sequence_lengths()))
    ratios.push_back(std::isfinite(r) ? nlohmann::json(r) : nlohmann::json(nullptr));
  out.details["closure_ratios"] = ratios;
  const gp::GpdmObjective::Terms terms = model->learning_terms();
  out.details["dynamics_weight"] = model->dynamics_weight();
  out.details["terms"] = {{"reconstruction", terms.reconstruction},
                          {"dynamics", terms.dynamics},
                          {"start_prior", terms.start_prior},
                          {"hyper_prior", terms.hyper_prior}};
  const gp::RbfKernel& b = model->pose_kernel();
  const gp::LinearRbfKernel& k = model->dynamics_kernel();
  out.details["pose_kernel"] = {{"beta1", b.beta1}, {"beta2", b.beta2}, {"beta3", b.beta3}};
  out.details["dynamics_kernel"] = {{"alpha1", k.alpha1}, {"alpha2", k.alpha2}, {"alpha3", k.alpha3}, {"alpha4", k.alpha4}};
  out.save = [model, path = a.out](const gp::ModelMetadata& meta) { model->save(path, meta); };
  return out;
}

void write_report(const LearnArgs& a, const Learned& l, const nlohmann::json& data, double total_seconds) {
  nlohmann::json j;
  j["model_type"] = l.type;
  j["seconds"] = l.seconds;  // the learning call itself
  j["total_seconds"] = total_seconds;  // loading, encoding, learning and writing
  j["iterations"] = l.summary.iterations;
  j["evaluations"] = l.summary.evaluations;
  j["objective"] = l.summary.final_objective;
  j["initial_objective"] = l.summary.initial_objective;
  j["gradient_norm"] = l.summary.gradient_norm;
  j["converged"] = l.summary.converged;
  j["message"] = l.summary.message;
  j["optimizer"] = gp::optimizer_method_name(l.summary.method);
  j["N"] = l.rows;
  j["D"] = l.dim;
  j["latent_dim"] = a.latent_dim;
  j["sequence_lengths"] = l.lengths;
  j["jumps"] = l.jumps;
  j["ms_per_iteration"] = 1e3 * l.seconds / std::max(1, l.summary.iterations);
  j["model"] = l.details;
  for (auto it = data.begin(); it != data.end(); ++it) j[it.key()] = it.value();
  write_file_atomic(a.report, j.dump(2) + "\n");
}

void run_learn(LearnArgs a) {
  if (a.model == "pca-motion") {
    learn_pca_motion(a);
    return;
  }
  const auto t0 = Clock::now();
  if (a.out.empty()) throw InvalidArgument("learn: --out MODEL is required");
  if (a.latent_dim < 1) throw InvalidArgument("learn: --latent-dim must be >= 1, found " + std::to_string(a.latent_dim));
  if (a.subsample < 1) throw InvalidArgument("learn: --subsample must be >= 1, found " + std::to_string(a.subsample));
  if (a.iters < 1) throw InvalidArgument("learn: --iters must be >= 1, found " + std::to_string(a.iters));
  if (a.active_set < 0) throw InvalidArgument("learn: --active-set must be >= 0, found " + std::to_string(a.active_set));
  if (a.pose_dims < 0) throw InvalidArgument("learn: --pose-dims must be >= 0 (0: every varying entry), found " + std::to_string(a.pose_dims));
  if (a.pose_dims > 0 && !a.matrix.empty()) throw InvalidArgument("learn: --pose-dims goes with motion files, not --matrix");
  if (a.param.empty()) a.param = std::string(parameterization_name(PoseLayoutOptions{}.parameterization));
  if (a.model != "sgplvm" && a.model != "gpdm" && a.model != "bgpdm")
    throw InvalidArgument("learn: --model must be sgplvm, gpdm, bgpdm or pca-motion, found '" + a.model + "'");
  gp::parse_optimizer_method(a.optimizer);  // fail before loading anything
  gp::parse_latent_init(a.init);

  ModelContext context;
  nlohmann::json data;  // report entries about the training data
  nlohmann::json extra;
  Eigen::MatrixXd poses;
  std::vector<int> lengths;
  if (!a.matrix.empty()) {
    if (!a.files.empty()) throw InvalidArgument("learn: give either --matrix or motion files, not both");
    if (a.cycles_only) throw InvalidArgument("learn: --cycles-only needs motion files, not --matrix");
    const NumericMatrix m = read_numeric_matrix(a.matrix);
    std::vector<int> given = a.sequence_lengths.empty() ? std::vector<int>{static_cast<int>(m.values.rows())}
                                                        : parse_lengths(a.sequence_lengths);
    long total = 0;
    for (int n : given) total += n;
    if (total != m.values.rows())
      throw InvalidArgument("learn: --sequence-lengths sum to " + std::to_string(total) + ", expected the " +
                            std::to_string(m.values.rows()) + " rows of " + a.matrix);
    // Subsample each sequence.
    std::vector<Eigen::Index> rows;
    long offset = 0;
    for (int n : given) {
      int kept = 0;
      for (int i = 0; i < n; i += a.subsample, ++kept) rows.push_back(offset + i);
      if (kept < 2) throw InvalidArgument("learn: a sequence of " + std::to_string(n) + " rows keeps " + std::to_string(kept) +
                                          " after --subsample " + std::to_string(a.subsample) + ", expected at least 2");
      lengths.push_back(kept);
      offset += n;
    }
    Eigen::MatrixXd kept_rows(static_cast<Eigen::Index>(rows.size()), m.values.cols());
    for (size_t i = 0; i < rows.size(); ++i) kept_rows.row(static_cast<Eigen::Index>(i)) = m.values.row(rows[i]);
    const std::vector<int> constant = gp::constant_columns(kept_rows);
    if (static_cast<Eigen::Index>(constant.size()) == kept_rows.cols())
      throw InvalidArgument("learn: every column of " + a.matrix + " is constant: nothing to learn");
    poses = gp::remove_columns(kept_rows, constant);
    data["source"] = "matrix";
    data["columns"] = m.values.cols();
    data["removed_columns"] = constant;
    data["removed_entries"] = constant.size();
    extra["matrix"] = a.matrix;
    extra["removed_columns"] = constant;
    context.training_files = {a.matrix};
    learn_progress("learn: " + a.matrix + ": " + std::to_string(m.values.rows()) + " x " + std::to_string(m.values.cols()) +
             " matrix, " + std::to_string(poses.rows()) + " rows kept, " + std::to_string(constant.size()) +
             " constant column(s) removed");
  } else {
    if (a.files.empty()) throw InvalidArgument("learn: expected motion files (or --matrix FILE), found none");
    if (!a.sequence_lengths.empty()) throw InvalidArgument("learn: --sequence-lengths goes with --matrix (each motion file is one sequence)");
    const TrainingSet t = load_training_motions(a);
    const std::vector<Motion> motions = t.motions();
    const Parameterization parameterization = parse_parameterization(a.param);
    TrainingPoses training = encode_training_motions(motions, parameterization, a.pose_dims);
    poses = std::move(training.poses);
    context = std::move(training.context);
    context.training_files = a.files;
    lengths = context.sequence_lengths;
    const PoseLayout& layout = *context.layout;
    const int removed = layout.full_size() - layout.size();
    std::vector<std::string> removed_names;
    for (int i = 0; i < layout.full_size(); ++i)
      if (layout.dropped_value(i)) removed_names.push_back(layout.full_entries()[static_cast<size_t>(i)].name);

    const Eigen::Vector3d up = detect_up_axis(t.sequences.front().motion);
    const Eigen::Vector3d velocity = training_root_velocity(t, up);
    nlohmann::json seqs = nlohmann::json::array();
    for (const TrainingSequence& s : t.sequences)
      seqs.push_back({{"file", s.file}, {"start", s.start}, {"end", s.end}, {"poses", s.motion.num_frames()}});
    extra["sequences"] = seqs;
    extra["source_fps"] = t.source_fps;
    extra["up"] = {up.x(), up.y(), up.z()};
    extra["root_velocity_mm_per_frame"] = {velocity.x(), velocity.y(), velocity.z()};
    for (const auto& [key, text] : root_statistics_members(motions, up, poses)) extra[key] = nlohmann::json::parse(text);
    extra["transferred_files"] = t.transferred_files;
    data["source"] = "motion";
    data["full_entries"] = layout.full_size();
    data["removed_entries"] = removed;
    data["removed_entry_names"] = removed_names;
    data["sequences"] = seqs;
    data["fps"] = context.fps;
    data["source_fps"] = t.source_fps;
    data["transferred_files"] = t.transferred_files;
    data["max_transfer_residual_rad"] = t.max_transfer_residual_rad;
    learn_progress("learn: " + std::to_string(t.sequences.size()) + " sequence(s), " + std::to_string(poses.rows()) + " poses at " +
             std::to_string(context.fps) + " Hz, " + std::string(parameterization_name(parameterization)) + " layout: " +
             std::to_string(layout.size()) + " of " + std::to_string(layout.full_size()) + " entries (" + std::to_string(removed) +
             " constant" + (a.pose_dims > 0 ? " or low-variance" : "") + " ones removed)");
  }
  context.sequence_lengths = lengths;
  extra["model"] = a.model;
  extra["latent_dim"] = a.latent_dim;
  extra["param"] = a.matrix.empty() ? a.param : "matrix";
  extra["init"] = a.init;
  extra["subsample"] = a.subsample;
  extra["iters"] = a.iters;
  extra["optimizer"] = a.optimizer;
  extra["replicate_first"] = a.replicate_first;
  extra["close_cycles"] = a.close_cycles;
  extra["cycles_only"] = a.cycles_only;
  extra["pose_dims"] = a.pose_dims;
  extra["active_set"] = a.active_set;

  learn_progress("learn: " + a.model + ", d = " + std::to_string(a.latent_dim) + ", " + a.optimizer + ", at most " +
           std::to_string(a.iters) + " iterations, " + a.init + " start");
  Learned l = learn_gp(a, poses, lengths);
  context.learn_seconds = l.seconds;
  extra["jumps"] = l.jumps;
  context.extra_json = extra.dump();
  l.save(gp::ModelMetadata{model_context_layout_json(context), model_context_skeleton_json(context)});
  const double total = seconds_since(t0);
  std::cout << a.model << " model: N = " << l.rows << " poses, D = " << l.dim << ", d = " << a.latent_dim << "\n  "
            << l.summary.brief() << "\n  jumps: " << l.jumps << " (steps > 5x the median latent step)\n"
            << (l.closed >= 0 ? "  closed cycles: " + std::to_string(l.closed) + " of " + std::to_string(l.lengths.size()) +
                                    " sequences (their last pose loops back to their first)\n"
                              : std::string())
            << "wrote " << a.out << " (learning " << std::fixed << std::setprecision(2) << l.seconds << " s, total " << total
            << " s)\n";
  if (!a.report.empty()) write_report(a, l, data, total);
}

void add_learn(CLI::App& app) {
  auto a = std::make_shared<LearnArgs>();
  auto* sub = app.add_subcommand("learn", "Learn a pose / motion prior: sgplvm, gpdm, bgpdm (GPs) or pca-motion");
  sub->add_option("files", a->files, "training motion files (FILE or FILE:START:END), one sequence each");
  sub->add_option("--model", a->model, "sgplvm | gpdm | bgpdm | pca-motion")->required();
  sub->add_option("--out", a->out, "model file to write")->required();
  sub->add_option("--report", a->report, "LEARN.json: seconds, iterations, objective, converged, N, D, jumps ...");
  sub->add_option("--param", a->param, "pose parameterisation: expmap (GP default) | quat | euler | cossin | position");
  sub->add_option("--pose-dims", a->pose_dims,
                  "GP models: a lower-dimensional pose vector (thesis sec. 7.2.2, its 20D models): keep the N rotation entries "
                  "of largest training variance, hold the others at their training mean (default 0: every varying entry)");
  sub->add_option("--latent-dim", a->latent_dim, "latent dimension d (default 3)");
  sub->add_option("--active-set", a->active_set, "sgplvm: active-set size m (0 = every pose)");
  sub->add_option("--init", a->init, "latent initialisation: pca | isomap | lle | laplacian | circle");
  sub->add_option("--subsample", a->subsample, "keep every k-th frame (model rate = source rate / k)");
  sub->add_option("--iters", a->iters, "optimiser iterations (sgplvm with --active-set: per round; GPDMs run to this limit: eq. 6.12 has no minimum)");
  sub->add_option("--optimizer", a->optimizer, "scg (default: scaled conjugate gradients, as the reference code; its GPDM dynamics stay near the data when sampled) | lbfgs");
  sub->add_option("--sparse", a->sparse, "gpdm/bgpdm: learn with M inducing points (O(N M^2); the model keeps M points, tracking cost independent of N); 0 = full GP")->check(CLI::NonNegativeNumber);
  sub->add_option("--threads", a->threads, "gpdm/bgpdm: learning threads (results identical for any count)")->check(CLI::PositiveNumber);
  sub->add_flag("--replicate-first", a->replicate_first, "gpdm/bgpdm: append each sequence's first pose (cyclic motions, ch. 6.1.3)");
  sub->add_option("--close-cycles", a->close_cycles,
                  "gpdm/bgpdm: loop the dynamics of complete cycles back to their start: auto (default: a sequence whose last pose "
                  "is within 3 median steps of its first, e.g. a cycle of `priortrack cycles`), always, never")
      ->check(CLI::IsMember({"auto", "always", "never"}));
  sub->add_flag("--cycles-only", a->cycles_only, "keep only the detected complete gait cycles of each file");
  sub->add_option("--matrix", a->matrix, "learn from a plain numeric matrix (one pose per row) instead of motion files");
  sub->add_option("--sequence-lengths", a->sequence_lengths, "with --matrix: rows per sequence n1,n2,...");
  a->pca_model.add_to(sub, "pca-motion: ", false);
  sub->add_option("--labels", a->labels, "pca-motion: CSV file,label");
  sub->add_option("--speeds", a->speeds, "pca-motion: CSV file,speed");
  a->input.add_to(sub);
  sub->add_flag("--quiet", progress_mode().quiet, "no progress output");
  sub->add_flag("--progress", progress_mode().force, "progress on stderr even when it is not a terminal");
  sub->callback([a] { run_learn(*a); });
}

}  // namespace
PRIORTRACK_COMMAND("learn", 50, add_learn);
}  // namespace priortrack::cli
