// priortrack generate --model MODEL --example FILE --speed VALUE --out new.bvh [--example-speed s1]
//   [--cycles n] [--json] [--asf SKEL] — a new person's motion at another motion parameter
// (thesis ch. 4.5.3): the example's cycles are projected (eq. 4.17), weighted against the
// database persons at the example's own parameter (eqs. 4.18-4.19) and re-synthesised at VALUE
// (eq. 4.20, cubic splines across parameters), on the example's own skeleton. The parameter is
// the normalised walking speed (leg lengths per second) unless the model was learned with
// given parameters; a VALUE outside the database's range extrapolates, with a warning.
//
// priortrack generate --cross-validate [--samples M] [--variance q | --dims d] [--labels CSV]
//   [--speeds CSV] [--json] FILES... — the ch. 4.5.4.2 table (fig. 4.33): per held-out person,
// interpolation error, intra- and inter-variability (d_m of eq. 4.18).
#include <algorithm>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "pca_options.h"
#include "command_registry.h"
#include "priortrack/core/error.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/pca/generation.h"
#include "priortrack/pca/motion_sources.h"
#include "priortrack/pca/pca_tracker.h"
#include "priortrack/pca/recognition.h"

namespace priortrack::cli {
namespace {

struct GenerateOptions {
  std::string model, example, out, labels, speeds;
  std::vector<std::string> files;
  bool cross_validate = false;
  PcaModelCliOptions pca_model{.samples = 100};  ///< --cross-validate's database (thesis: M = 100 for generation)
  double param = 0;
  bool have_param = false;
  std::optional<double> example_param;
  int cycles = 3;
  bool json = false;
  MotionInputOptions input;
};

void run_cross_validation(const GenerateOptions& o) {
  pca::MotionSourceOptions so;
  so.asf = o.input.asf_path();
  so.bvh = o.input.bvh();
  so.labels_csv = o.labels;
  so.parameters_csv = o.speeds;
  const pca::MotionDatabaseOptions dbo = o.pca_model.database();
  const pca::MotionDatabase db = pca::database_from_files(o.files, so, dbo);
  const pca::MotionPcaOptions po = o.pca_model.model();
  const auto rows = pca::cross_validate_generation(db, po);
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j = nlohmann::json::array();
  for (const auto& r : rows)
    j.push_back({{"label", r.label}, {"trials", r.trials}, {"cycles", r.cycles}, {"intra_variability", number(r.intra_variability)},
                 {"inter_variability", number(r.inter_variability)}, {"interpolation_error", number(r.interpolation_error)},
                 {"pairs", r.pairs}, {"same_parameter_only", r.same_parameter_only}});
  if (o.json) {
    std::cout << nlohmann::json{{"cross_validation", j}}.dump(2) << "\n";
    return;
  }
  std::cout << "held-out | trials | cycles | intra-variability | inter-variability | interpolation error\n";
  for (const auto& r : rows)
    std::cout << r.label << " | " << r.trials << " | " << r.cycles << " | " << r.intra_variability << " | " << r.inter_variability << " | "
              << r.interpolation_error << (r.same_parameter_only ? " (same parameter only)" : "") << "\n";
}

void run_generate(const GenerateOptions& o) {
  if (o.cross_validate) return run_cross_validation(o);
  if (o.model.empty() || o.example.empty() || o.out.empty() || !o.have_param)
    throw InvalidArgument("generate: --model, --example, --speed and --out are required (or --cross-validate FILES...)");
  const pca::MotionPca database = pca::read_motion_pca(o.model);
  pca::MotionSourceOptions so;
  so.asf = o.input.asf_path();
  so.bvh = o.input.bvh();
  pca::MotionSource example = pca::load_motion_sources({o.example}, so).front();
  if (o.example_param) example.parameter = *o.example_param;
  const pca::MotionPca model = pca::model_on_skeleton(database, example.motion.skeleton);
  const pca::EncodedMotion e = pca::encode_motion(example, model.layout(), model.database_options());
  if (e.vectors.rows() == 0)
    throw InvalidArgument("generate: no " + std::string(pca::motion_kind_name(model.kind())) + " segment in " + o.example);
  double s1 = 0;
  for (const auto& i : e.info) s1 += i.parameter;
  s1 /= static_cast<double>(e.info.size());
  const Eigen::VectorXd x = pca::motion_coefficients(model, example);
  const pca::MotionGenerator gen(model);
  pca::Generated g = gen.generate(x, s1, o.param);
  double lo = 1e300, hi = -1e300;
  bool given = false;
  for (const auto& i : model.training_info()) lo = std::min(lo, i.parameter), hi = std::max(hi, i.parameter), given |= i.parameter_given;
  if (o.param < lo || o.param > hi)
    g.warnings.insert(g.warnings.begin(), "--speed " + std::to_string(o.param) + " is outside the database's parameters [" +
                                              std::to_string(lo) + ", " + std::to_string(hi) + "]: extrapolating");
  const Motion m = pca::generated_motion(model, g, o.param, o.cycles, leg_length(example.motion.skeleton).mean_mm, !given);
  save_motion(o.out, m);
  for (const std::string& w : g.warnings) std::cerr << "priortrack: warning: " << w << "\n";
  if (o.json) {
    nlohmann::json weights = nlohmann::json::object(), distances = nlohmann::json::object();
    for (const auto& [l, w] : g.weights) weights[l] = w;
    for (const auto& [l, d] : g.distances) distances[l] = d;
    std::cout << nlohmann::json{{"example", o.example}, {"example_param", s1}, {"param", o.param}, {"weights", weights},
                                {"distances", distances}, {"cycle_duration_s", g.duration_s}, {"warnings", g.warnings},
                                {"frames", m.num_frames()}, {"out", o.out}}
                     .dump(2)
              << "\n";
    return;
  }
  std::cout << "example " << o.example << " at parameter " << s1 << " -> " << o.param << ": weights";
  for (const auto& [l, w] : g.weights) std::cout << " " << l << "=" << w;
  std::cout << ", cycle " << g.duration_s << " s\nwrote " << o.out << " (" << m.num_frames() << " frames)\n";
}

void add_generate(CLI::App& app) {
  auto o = std::make_shared<GenerateOptions>();
  auto* sub = app.add_subcommand("generate", "Synthesise a new person's motion at another speed (or motion parameter), ch. 4.5.3");
  sub->add_option("--model", o->model, "pca-motion model file (the motion database)");
  sub->add_option("--example", o->example, "one motion of the new person (FILE[:START:END])");
  sub->add_option("--speed", o->param, "target motion parameter (normalised speed, leg lengths per second)")
      ->each([o](const std::string&) { o->have_param = true; });
  sub->add_flag("--cross-validate", o->cross_validate, "the ch. 4.5.4.2 cross-validation table of a database built from FILES");
  sub->add_option("files", o->files, "--cross-validate: motion files of the database");
  o->pca_model.add_to(sub, "--cross-validate: ", true);
  sub->add_option("--labels", o->labels, "--cross-validate: CSV file,label");
  sub->add_option("--speeds", o->speeds, "--cross-validate: CSV file,parameter (default: normalised walking speed)");
  sub->add_option("--example-speed", o->example_param, "the example's parameter (default: its measured normalised speed)");
  sub->add_option("--cycles", o->cycles, "cycles to synthesise (cyclic models)")->check(CLI::PositiveNumber);
  sub->add_option("--out", o->out, "generated motion (.bvh or .amc)");
  sub->add_flag("--json", o->json, "print JSON (weights, distances, warnings)");
  o->input.add_to(sub);
  sub->callback([o] { run_generate(*o); });
}

}  // namespace
PRIORTRACK_COMMAND("generate", 95, add_generate);
}  // namespace priortrack::cli
