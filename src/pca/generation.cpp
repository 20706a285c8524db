#include "priortrack/pca/generation.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "priortrack/core/error.h"
#include "priortrack/motion/normalize.h"
#include "priortrack/pca/recognition.h"
#include "priortrack/pca/synthesis.h"

namespace priortrack::pca {

namespace {

// Trials of one person: per source, mean coefficients / duration / parameter of its cycles.
struct Trial {
  int source = 0;
  double parameter = 0, duration = 0;
  Eigen::VectorXd x;
  std::vector<int> rows;
};

std::map<std::string, std::vector<Trial>> trials_by_person(const Eigen::MatrixXd& coefficients,
                                                           const std::vector<MotionVectorInfo>& info) {
  std::map<std::string, std::map<int, Trial>> acc;
  for (size_t i = 0; i < info.size(); ++i) {
    Trial& t = acc[info[i].label][info[i].source_index];
    if (t.rows.empty()) t.x = Eigen::VectorXd::Zero(coefficients.cols()), t.source = info[i].source_index;
    t.rows.push_back(static_cast<int>(i));
    t.x += coefficients.row(static_cast<Eigen::Index>(i)).transpose();
    t.parameter += info[i].parameter;
    t.duration += info[i].duration_s;
  }
  std::map<std::string, std::vector<Trial>> out;
  for (auto& [label, trials] : acc)
    for (auto& [src, t] : trials) {
      const double n = static_cast<double>(t.rows.size());
      t.x /= n, t.parameter /= n, t.duration /= n;
      out[label].push_back(t);
    }
  return out;
}

std::vector<PersonCurve> curves_of(const Eigen::MatrixXd& coefficients, const std::vector<MotionVectorInfo>& info) {
  std::vector<PersonCurve> out;
  for (const auto& [label, trials] : trials_by_person(coefficients, info)) {
    std::vector<double> s;
    Eigen::MatrixXd x(static_cast<Eigen::Index>(trials.size()), coefficients.cols()), dur(static_cast<Eigen::Index>(trials.size()), 1);
    for (size_t i = 0; i < trials.size(); ++i) {
      s.push_back(trials[i].parameter);
      x.row(static_cast<Eigen::Index>(i)) = trials[i].x.transpose();
      dur(static_cast<Eigen::Index>(i), 0) = trials[i].duration;
    }
    out.push_back({label, ParameterCurve(s, x), ParameterCurve(s, dur)});
  }
  return out;
}

}  // namespace

ParameterCurve::ParameterCurve(std::vector<double> parameters, Eigen::MatrixXd values) {
  if (parameters.empty() || values.rows() != static_cast<Eigen::Index>(parameters.size()))
    throw InvalidArgument("parameter curve: expected one row of values per parameter, found " +
                          std::to_string(values.rows()) + " rows for " + std::to_string(parameters.size()) + " parameters");
  std::vector<size_t> order(parameters.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return parameters[a] < parameters[b]; });
  // Merge parameters closer than 1e-9 relative (the same speed twice): average their values.
  std::vector<Eigen::VectorXd> rows;
  std::vector<int> counts;
  for (size_t i : order) {
    const double s = parameters[i];
    if (!s_.empty() && std::abs(s - s_.back()) <= 1e-9 * std::max(1.0, std::abs(s))) {
      rows.back() += values.row(static_cast<Eigen::Index>(i)).transpose();
      ++counts.back();
      continue;
    }
    s_.push_back(s);
    rows.push_back(values.row(static_cast<Eigen::Index>(i)).transpose());
    counts.push_back(1);
  }
  const int n = static_cast<int>(s_.size());
  v_.resize(n, values.cols());
  for (int i = 0; i < n; ++i) v_.row(i) = (rows[static_cast<size_t>(i)] / counts[static_cast<size_t>(i)]).transpose();
  second_ = Eigen::MatrixXd::Zero(n, values.cols());
  if (n > 2) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n - 2, n - 2), r(n - 2, values.cols());
    for (int i = 1; i < n - 1; ++i) {
      const double h0 = s_[static_cast<size_t>(i)] - s_[static_cast<size_t>(i - 1)], h1 = s_[static_cast<size_t>(i + 1)] - s_[static_cast<size_t>(i)];
      a(i - 1, i - 1) = (h0 + h1) / 3.0;
      if (i > 1) a(i - 1, i - 2) = h0 / 6.0;
      if (i < n - 2) a(i - 1, i) = h1 / 6.0;
      r.row(i - 1) = (v_.row(i + 1) - v_.row(i)) / h1 - (v_.row(i) - v_.row(i - 1)) / h0;
    }
    second_.middleRows(1, n - 2) = a.partialPivLu().solve(r);
  }
}

Eigen::VectorXd ParameterCurve::at(double s) const {
  const int n = static_cast<int>(s_.size());
  if (n == 1) return v_.row(0).transpose();
  auto slope = [&](int i, bool at_end) -> Eigen::VectorXd {
    const double h = s_[static_cast<size_t>(i + 1)] - s_[static_cast<size_t>(i)];
    const Eigen::VectorXd lin = (v_.row(i + 1) - v_.row(i)).transpose() / h;
    return at_end ? Eigen::VectorXd(lin + h * (second_.row(i) + 2 * second_.row(i + 1)).transpose() / 6.0)
                  : Eigen::VectorXd(lin - h * (2 * second_.row(i) + second_.row(i + 1)).transpose() / 6.0);
  };
  if (s <= s_.front()) return v_.row(0).transpose() + (s - s_.front()) * slope(0, false);
  if (s >= s_.back()) return v_.row(n - 1).transpose() + (s - s_.back()) * slope(n - 2, true);
  int i = static_cast<int>(std::upper_bound(s_.begin(), s_.end(), s) - s_.begin()) - 1;
  i = std::clamp(i, 0, n - 2);
  const double h = s_[static_cast<size_t>(i + 1)] - s_[static_cast<size_t>(i)];
  const double b = (s - s_[static_cast<size_t>(i)]) / h, a = 1 - b;
  return (a * v_.row(i) + b * v_.row(i + 1) + ((a * a * a - a) * second_.row(i) + (b * b * b - b) * second_.row(i + 1)) * h * h / 6.0)
      .transpose();
}

MotionGenerator::MotionGenerator(const MotionPca& model)
    : MotionGenerator(model, model.training_coefficients(), model.training_info()) {}

MotionGenerator::MotionGenerator(const MotionPca& model, const Eigen::MatrixXd& coefficients,
                                 const std::vector<MotionVectorInfo>& info)
    : model_(&model), persons_(curves_of(coefficients, info)) {
  if (persons_.empty()) throw InvalidArgument("motion generation: the database holds no labelled motion");
}

Generated MotionGenerator::generate(const Eigen::VectorXd& x_new, double s1, double s2) const {
  if (x_new.size() != model_->dims())
    throw InvalidArgument("motion generation: " + std::to_string(x_new.size()) + " coefficients, expected " +
                          std::to_string(model_->dims()));
  if (!std::isfinite(s1) || !std::isfinite(s2)) throw InvalidArgument("motion generation: parameters must be finite");
  Generated g;
  std::vector<double> inv;
  int exact = -1;
  for (size_t p = 0; p < persons_.size(); ++p) {
    const PersonCurve& c = persons_[p];
    const double d = model_->distance(x_new, c.coefficients.at(s1));  // eq. 4.18
    g.distances.emplace_back(c.label, d);
    if (d <= 1e-12 && exact < 0) exact = static_cast<int>(p);
    inv.push_back(d > 1e-12 ? 1.0 / d : 0.0);
    for (double s : {s1, s2})
      if (!c.coefficients.inside(s))
        g.warnings.push_back("person " + c.label + ": parameter " + number_text(s) + " outside its recorded range [" +
                             number_text(c.coefficients.min()) + ", " + number_text(c.coefficients.max()) + "]" +
                             (c.coefficients.size() == 1 ? " (one trial: held constant)" : " (extrapolated linearly)"));
  }
  double total = 0;
  for (double v : inv) total += v;
  g.coefficients = Eigen::VectorXd::Zero(model_->dims());
  for (size_t p = 0; p < persons_.size(); ++p) {
    const double w = exact >= 0 ? (static_cast<int>(p) == exact ? 1.0 : 0.0) : inv[p] / total;  // eq. 4.19
    g.weights.emplace_back(persons_[p].label, w);
    g.coefficients += w * persons_[p].coefficients.at(s2);  // eq. 4.20
    g.duration_s += w * persons_[p].duration.at(s2)[0];
  }
  if (!(g.duration_s > 0)) {
    g.warnings.push_back("interpolated cycle duration " + number_text(g.duration_s) + " s is not positive; the model mean is used");
    g.duration_s = model_->mean_duration_s();
  }
  return g;
}

Motion generated_motion(const MotionPca& model, const Generated& g, double s2, int cycles, double leg_length_mm,
                        bool parameter_is_speed) {
  if (cycles < 1) throw InvalidArgument("generated motion: cycles must be >= 1");
  SynthesisOptions o;
  o.duration_s = g.duration_s;
  o.leg_length_mm = leg_length_mm;
  const bool cyclic = model.kind() == MotionKind::Cyclic;
  o.frames = std::max(2, static_cast<int>(std::lround((cyclic ? cycles : 1) * g.duration_s / model.frame_time())) + 1);
  if (parameter_is_speed && cyclic) o.advance_legs = s2 * g.duration_s;  // V [L/s] x T [s] leg lengths per cycle
  return synthesize_motion(model, g.coefficients, o);
}

std::vector<GenerationValidation> cross_validate_generation(const MotionDatabase& db, const MotionPcaOptions& pca_options) {
  std::vector<std::string> persons;
  for (const auto& i : db.info)
    if (std::find(persons.begin(), persons.end(), i.label) == persons.end()) persons.push_back(i.label);
  if (persons.size() < 2)
    throw InvalidArgument("generation cross-validation: needs at least 2 persons, found " + std::to_string(persons.size()));
  std::vector<GenerationValidation> out;
  for (const std::string& p : persons) {
    std::vector<int> rest, own;
    for (int r = 0; r < db.num_vectors(); ++r) (db.info[static_cast<size_t>(r)].label == p ? own : rest).push_back(r);
    if (rest.size() < 2) continue;
    MotionPcaOptions po = pca_options;
    if (po.dims > 0) po.dims = std::min(po.dims, static_cast<int>(rest.size()) - 1);
    const MotionPca model = MotionPca::learn(select_vectors(db, rest), po);
    const MotionGenerator gen(model);
    Eigen::MatrixXd x_own(static_cast<Eigen::Index>(own.size()), model.dims());
    std::vector<MotionVectorInfo> own_info;
    for (size_t i = 0; i < own.size(); ++i) {
      x_own.row(static_cast<Eigen::Index>(i)) = model.project(db.vectors.row(own[i]).transpose()).transpose();
      own_info.push_back(db.info[static_cast<size_t>(own[i])]);
    }
    const auto trials = trials_by_person(x_own, own_info)[p];
    GenerationValidation v;
    v.label = p;
    v.trials = static_cast<int>(trials.size());
    v.cycles = static_cast<int>(own.size());
    // Intra-variability: different cycles of the same trial.
    double intra = 0;
    int n_intra = 0;
    for (const Trial& t : trials)
      for (size_t a = 0; a < t.rows.size(); ++a)
        for (size_t b = a + 1; b < t.rows.size(); ++b)
          intra += model.distance(x_own.row(t.rows[a]).transpose(), x_own.row(t.rows[b]).transpose()), ++n_intra;
    v.intra_variability = n_intra ? intra / n_intra : std::numeric_limits<double>::quiet_NaN();
    // Inter-variability: p's cycles against every other person's cycles.
    double inter = 0;
    int n_inter = 0;
    for (Eigen::Index a = 0; a < x_own.rows(); ++a)
      for (Eigen::Index b = 0; b < model.training_coefficients().rows(); ++b)
        inter += model.distance(x_own.row(a).transpose(), model.training_coefficients().row(b).transpose()), ++n_inter;
    v.inter_variability = n_inter ? inter / n_inter : std::numeric_limits<double>::quiet_NaN();
    // Interpolation error.
    double err = 0;
    int n_err = 0;
    v.same_parameter_only = trials.size() < 2;
    for (const Trial& from : trials)
      for (const Trial& to : trials) {
        if (&from == &to && !v.same_parameter_only) continue;
        const Generated g = gen.generate(from.x, from.parameter, to.parameter);
        for (int r : to.rows) err += model.distance(g.coefficients, x_own.row(r).transpose()), ++n_err;
        ++v.pairs;
      }
    v.interpolation_error = n_err ? err / n_err : std::numeric_limits<double>::quiet_NaN();
    out.push_back(v);
  }
  return out;
}

}  // namespace priortrack::pca
