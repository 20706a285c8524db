// priortrack recognize --model MODEL [--json] [--knn k] [--obs OBS.json]... [--sigma-e px]
//   [--plot PNG] [--asf SKEL] FILES... — who moves: each motion file's cycles are projected
// onto the PCA motion model (eq. 4.17) and classified from their mean coefficients by the
// eigenvalue-weighted distance d_m of eq. 4.18 (nearest class mean, or k nearest training
// vectors); observation files are first fitted with one coefficient set for the whole
// sequence (thesis ch. 4.4.3). JSON: {"predictions": [{file, label, distance, classes}]} in
// input order (files, then --obs), distance = d_m to the predicted class's mean.
//
// priortrack recognize --leave-one-out [--samples M] [--variance q | --dims d] [--param P]
//   [--labels CSV] [--knn k] [--json] FILES... — leave-one-cycle-out accuracy of a database
// built from FILES (each cycle held out in turn, PCA relearned from the others).
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "pca_options.h"
#include "command_registry.h"
#include "priortrack/core/error.h"
#include "priortrack/pca/motion_sources.h"
#include "priortrack/pca/pca_tracker.h"
#include "priortrack/pca/recognition.h"

namespace priortrack::cli {
namespace {

struct RecognizeOptions {
  std::string model, plot, labels;
  bool leave_one_out = false;
  PcaModelCliOptions pca_model;  ///< --leave-one-out's database and model
  std::vector<std::string> files, obs;
  bool json = false;
  int knn = 0;
  double sigma_e = 10.0;
  MotionInputOptions input;
};

void run_leave_one_out(const RecognizeOptions& o, const pca::RecognitionOptions& ro) {
  pca::MotionSourceOptions so;
  so.asf = o.input.asf_path();
  so.bvh = o.input.bvh();
  so.labels_csv = o.labels;
  const pca::MotionDatabaseOptions dbo = o.pca_model.database();
  const pca::MotionDatabase db = pca::database_from_files(o.files, so, dbo);
  const pca::MotionPcaOptions po = o.pca_model.model();
  const pca::CrossValidationResult cv = pca::leave_one_out(db, po, ro);
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& h : cv.results)
    rows.push_back({{"source", h.source}, {"label", h.label}, {"predicted", h.predicted}, {"distance", h.distance},
                    {"recognisable", h.recognisable}, {"correct", h.correct}});
  if (o.json) {
    std::cout << nlohmann::json{{"leave_one_out", {{"vectors", db.num_vectors()}, {"recognisable", cv.recognisable}, {"correct", cv.correct},
                                                   {"accuracy", cv.accuracy()}, {"results", rows}}}}
                     .dump(2)
              << "\n";
    return;
  }
  for (const auto& h : cv.results)
    std::cout << h.source << " [" << h.label << "] -> " << h.predicted << " (d_m " << h.distance << ")"
              << (h.recognisable ? (h.correct ? "" : "  WRONG") : "  (only cycle of its class)") << "\n";
  std::cout << "leave-one-cycle-out accuracy: " << cv.correct << " / " << cv.recognisable << " = " << cv.accuracy() << " ("
            << db.num_vectors() - cv.recognisable << " cycles were the only one of their class)\n";
}

void run_recognize(const RecognizeOptions& o) {
  pca::RecognitionOptions loo;
  if (o.knn > 0) loo.classifier = pca::Classifier::KNearest, loo.k = o.knn;
  if (o.leave_one_out) return run_leave_one_out(o, loo);
  if (o.model.empty()) throw InvalidArgument("recognize: --model MODEL is required (or --leave-one-out FILES...)");
  if (o.files.empty() && o.obs.empty()) throw InvalidArgument("recognize: expected motion files or --obs files, found none");
  const pca::MotionPca model = pca::read_motion_pca(o.model);
  const pca::Recognizer rec(model);
  pca::RecognitionOptions ro;
  if (o.knn > 0) {
    ro.classifier = pca::Classifier::KNearest;
    ro.k = o.knn;
  }
  pca::MotionSourceOptions so;
  so.asf = o.input.asf_path();
  so.bvh = o.input.bvh();
  std::vector<std::pair<std::string, Eigen::VectorXd>> queries;
  for (const pca::MotionSource& s : pca::load_motion_sources(o.files, so)) queries.emplace_back(s.name, pca::motion_coefficients(model, s));
  for (const std::string& path : o.obs) {
    pca::PcaTrackerOptions to;
    to.sigma_e = o.sigma_e;
    const pca::SequenceFit fit = pca::fit_sequence(model, read_observations(path), to);
    queries.emplace_back(path, fit.coefficients);
  }
  nlohmann::json predictions = nlohmann::json::array();
  std::vector<pca::QueryPoint> points;
  for (const auto& [name, x] : queries) {
    const pca::Prediction p = rec.classify(x, ro);
    nlohmann::json classes = nlohmann::json::object();
    for (const auto& [label, d] : p.class_distances) classes[label] = d;
    predictions.push_back({{"file", name},
                           {"label", p.label},
                           {"distance", p.distance},
                           {"classes", classes},
                           {"coefficients", std::vector<double>(x.data(), x.data() + x.size())}});
    points.push_back({std::filesystem::path(name).filename().string(), x});
    if (!o.json) std::cout << name << ": " << p.label << " (d_m " << p.distance << ")\n";
  }
  if (!o.plot.empty()) pca::write_coefficient_plot(o.plot, model, points);
  if (o.json) std::cout << nlohmann::json{{"model", o.model}, {"classifier", o.knn > 0 ? "knn" : "nearest-mean"}, {"predictions", predictions}}.dump(2)
                        << "\n";
}

void add_recognize(CLI::App& app) {
  auto o = std::make_shared<RecognizeOptions>();
  auto* sub = app.add_subcommand("recognize", "Classify the subject (or activity) of motions from their PCA motion coefficients (eq. 4.18)");
  sub->add_option("--model", o->model, "pca-motion model file");
  sub->add_flag("--leave-one-out", o->leave_one_out, "leave-one-cycle-out accuracy of a database built from FILES");
  o->pca_model.add_to(sub, "--leave-one-out: ", true);
  sub->add_option("--labels", o->labels, "--leave-one-out: CSV file,label (default: CMU subject ids)");
  sub->add_option("files", o->files, "motion files (FILE[:START:END])");
  sub->add_option("--obs", o->obs, "observation files: fit one coefficient set per sequence (ch. 4.4.3), then classify");
  sub->add_option("--sigma-e", o->sigma_e, "image noise for --obs fits, px")->check(CLI::PositiveNumber);
  sub->add_option("--knn", o->knn, "k nearest training vectors instead of the nearest class mean")->check(CLI::NonNegativeNumber);
  sub->add_option("--plot", o->plot, "PNG of the first coefficients, training vectors by class, queries as triangles");
  sub->add_flag("--json", o->json, "print JSON with key 'predictions'");
  o->input.add_to(sub);
  sub->callback([o] { run_recognize(*o); });
}

}  // namespace
PRIORTRACK_COMMAND("recognize", 90, add_recognize);
}  // namespace priortrack::cli
