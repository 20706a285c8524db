// priortrack recognize --model MODEL [--json] [--knn k] [--obs OBS.json]... [--sigma-e px]
//   [--plot PNG] [--asf SKEL] FILES... — who moves: each motion file's cycles are projected
// onto the PCA motion model (eq. 4.17) and classified from their mean coefficients by the
// eigenvalue-weighted distance d_m of eq. 4.18 (nearest class mean, or k nearest training
// vectors); observation files are first fitted with one coefficient set for the whole
// sequence (thesis ch. 4.4.3). JSON: {"predictions": [{file, label, distance, classes}]} in
// input order (files, then --obs), distance = d_m to the predicted class's mean.
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "command_registry.h"
#include "priortrack/core/error.h"
#include "priortrack/pca/motion_sources.h"
#include "priortrack/pca/pca_tracker.h"
#include "priortrack/pca/recognition.h"

namespace priortrack::cli {
namespace {

struct RecognizeOptions {
  std::string model, plot;
  std::vector<std::string> files, obs;
  bool json = false;
  int knn = 0;
  double sigma_e = 10.0;
  MotionInputOptions input;
};

void run_recognize(const RecognizeOptions& o) {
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
  sub->add_option("--model", o->model, "pca-motion model file")->required();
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
