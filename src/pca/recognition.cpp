#include "priortrack/pca/recognition.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"

namespace priortrack::pca {

namespace {

std::vector<ClassSummary> summarise(const Eigen::MatrixXd& coefficients, const std::vector<std::string>& labels) {
  std::map<std::string, std::pair<Eigen::VectorXd, int>> sums;
  for (size_t i = 0; i < labels.size(); ++i) {
    auto& e = sums[labels[i]];
    if (e.second == 0) e.first = Eigen::VectorXd::Zero(coefficients.cols());
    e.first += coefficients.row(static_cast<Eigen::Index>(i)).transpose();
    ++e.second;
  }
  std::vector<ClassSummary> out;
  for (const auto& [label, e] : sums) out.push_back({label, e.first / e.second, e.second});
  return out;
}

std::vector<std::string> labels_of(const MotionPca& m) {
  std::vector<std::string> l;
  for (const auto& i : m.training_info()) l.push_back(i.label);
  return l;
}

}  // namespace

bool RecognitionOptions::IsValid(std::string* error) const {
  if (k >= 1) return true;
  if (error) *error = "k must be >= 1, found " + std::to_string(k);
  return false;
}

Recognizer::Recognizer(const MotionPca& model) : Recognizer(model, model.training_coefficients(), labels_of(model)) {}

Recognizer::Recognizer(const MotionPca& model, Eigen::MatrixXd coefficients, std::vector<std::string> labels)
    : model_(&model), coefficients_(std::move(coefficients)), labels_(std::move(labels)) {
  if (coefficients_.cols() != model.dims() || coefficients_.rows() != static_cast<Eigen::Index>(labels_.size()) ||
      labels_.empty())
    throw InvalidArgument("recognizer: expected one label per coefficient row and " + std::to_string(model.dims()) +
                          " columns, found " + std::to_string(coefficients_.rows()) + " x " +
                          std::to_string(coefficients_.cols()) + " with " + std::to_string(labels_.size()) + " labels");
  classes_ = summarise(coefficients_, labels_);
}

Prediction Recognizer::classify(const Eigen::VectorXd& x, const RecognitionOptions& options) const {
  std::string why;
  if (!options.IsValid(&why)) throw InvalidArgument("recognition: " + why);
  Prediction p;
  for (const ClassSummary& c : classes_) p.class_distances.emplace_back(c.label, model_->distance(x, c.mean));
  std::sort(p.class_distances.begin(), p.class_distances.end(),
            [](const auto& a, const auto& b) { return a.second < b.second || (a.second == b.second && a.first < b.first); });
  if (options.classifier == Classifier::NearestMean) {
    p.label = p.class_distances.front().first;
  } else {
    std::vector<std::pair<double, int>> d;
    for (Eigen::Index i = 0; i < coefficients_.rows(); ++i)
      d.emplace_back(model_->distance(x, coefficients_.row(i).transpose()), static_cast<int>(i));
    std::sort(d.begin(), d.end());
    const size_t k = std::min(d.size(), static_cast<size_t>(options.k));
    std::map<std::string, std::pair<int, double>> votes;
    for (size_t i = 0; i < k; ++i) {
      auto& v = votes[labels_[static_cast<size_t>(d[i].second)]];
      ++v.first;
      v.second += d[i].first;
    }
    auto best = votes.begin();
    for (auto it = votes.begin(); it != votes.end(); ++it)
      if (it->second.first > best->second.first ||
          (it->second.first == best->second.first && it->second.second < best->second.second))
        best = it;
    p.label = best->first;
  }
  for (const auto& [label, dist] : p.class_distances)
    if (label == p.label) p.distance = dist;
  return p;
}

Eigen::VectorXd motion_coefficients(const MotionPca& model, const MotionSource& source) {
  const EncodedMotion e = encode_motion(source, model.layout(), model.database_options());
  if (e.vectors.rows() == 0)
    throw InvalidArgument("recognition: no " + std::string(motion_kind_name(model.kind())) + " segment found in " +
                          (source.name.empty() ? source.motion.source : source.name));
  Eigen::VectorXd x = Eigen::VectorXd::Zero(model.dims());
  for (Eigen::Index i = 0; i < e.vectors.rows(); ++i) x += model.project(e.vectors.row(i).transpose());
  return x / static_cast<double>(e.vectors.rows());
}

MotionDatabase select_vectors(const MotionDatabase& db, const std::vector<int>& rows) {
  MotionDatabase out{db.layout, db.options, Eigen::MatrixXd(static_cast<Eigen::Index>(rows.size()), db.vectors.cols()), {}, db.root, db.up,
                     db.legs_together_phases};
  for (size_t i = 0; i < rows.size(); ++i) {
    const int r = rows[i];
    if (r < 0 || r >= db.num_vectors())
      throw InvalidArgument("select vectors: row " + std::to_string(r) + " outside [0, " + std::to_string(db.num_vectors()) + ")");
    out.vectors.row(static_cast<Eigen::Index>(i)) = db.vectors.row(r);
    out.info.push_back(db.info[static_cast<size_t>(r)]);
  }
  return out;
}

CrossValidationResult leave_one_out(const MotionDatabase& db, const MotionPcaOptions& pca_options,
                                    const RecognitionOptions& options) {
  CrossValidationResult out;
  std::map<std::string, int> count;
  for (const auto& i : db.info) ++count[i.label];
  for (int h = 0; h < db.num_vectors(); ++h) {
    std::vector<int> rest;
    for (int r = 0; r < db.num_vectors(); ++r)
      if (r != h) rest.push_back(r);
    HeldOutResult res;
    res.source = db.info[static_cast<size_t>(h)].source;
    res.label = db.info[static_cast<size_t>(h)].label;
    res.recognisable = count[res.label] > 1;
    if (rest.size() < 2) continue;
    MotionPcaOptions po = pca_options;
    const MotionDatabase train = select_vectors(db, rest);
    // The held-out PCA has one vector less: cap a fixed d at what the rest supports.
    if (po.dims > 0) po.dims = std::min(po.dims, static_cast<int>(rest.size()) - 1);
    const MotionPca model = MotionPca::learn(train, po);
    const Prediction p = Recognizer(model).classify(model.project(db.vectors.row(h).transpose()), options);
    res.predicted = p.label;
    res.distance = p.distance;
    res.correct = p.label == res.label;
    if (res.recognisable) {
      ++out.recognisable;
      out.correct += res.correct;
    }
    out.results.push_back(res);
  }
  return out;
}

// ---- plot --------------------------------------------------------------------------------

void write_coefficient_plot(const std::filesystem::path& path, const MotionPca& model, const std::vector<QueryPoint>& queries,
                            int panel) {
  if (model.dims() < 2)
    throw InvalidArgument("coefficient plot: needs at least 2 coefficients, the model has " + std::to_string(model.dims()));
  if (panel < 100) throw InvalidArgument("coefficient plot: panel size must be >= 100 px");
  const std::vector<std::pair<int, int>> panels =
      model.dims() >= 3 ? std::vector<std::pair<int, int>>{{0, 1}, {1, 2}} : std::vector<std::pair<int, int>>{{0, 1}};
  const std::vector<std::string> labels = labels_of(model);
  std::vector<std::string> classes;
  for (const auto& l : labels)
    if (std::find(classes.begin(), classes.end(), l) == classes.end()) classes.push_back(l);
  static const cv::Scalar palette[] = {{200, 60, 40},  {40, 150, 40},  {30, 30, 220},  {200, 0, 200},
                                       {0, 160, 200},  {120, 80, 0},   {0, 110, 255},  {160, 160, 0}};
  const int legend = 130, margin = 40;
  cv::Mat img(panel + 2 * margin, static_cast<int>(panels.size()) * (panel + margin) + margin + legend, CV_8UC3,
              cv::Scalar(255, 255, 255));
  const Eigen::MatrixXd& X = model.training_coefficients();
  for (size_t pi = 0; pi < panels.size(); ++pi) {
    const auto [a, b] = panels[pi];
    double lo_a = X.col(a).minCoeff(), hi_a = X.col(a).maxCoeff(), lo_b = X.col(b).minCoeff(), hi_b = X.col(b).maxCoeff();
    for (const auto& q : queries) {
      lo_a = std::min(lo_a, q.coefficients[a]), hi_a = std::max(hi_a, q.coefficients[a]);
      lo_b = std::min(lo_b, q.coefficients[b]), hi_b = std::max(hi_b, q.coefficients[b]);
    }
    const double pad_a = 0.1 * std::max(hi_a - lo_a, 1e-9), pad_b = 0.1 * std::max(hi_b - lo_b, 1e-9);
    lo_a -= pad_a, hi_a += pad_a, lo_b -= pad_b, hi_b += pad_b;
    const int x0 = margin + static_cast<int>(pi) * (panel + margin), y0 = margin;
    auto px = [&](double va, double vb) {
      return cv::Point(x0 + static_cast<int>((va - lo_a) / (hi_a - lo_a) * panel),
                       y0 + panel - static_cast<int>((vb - lo_b) / (hi_b - lo_b) * panel));
    };
    cv::rectangle(img, cv::Rect(x0, y0, panel, panel), cv::Scalar(0, 0, 0), 1);
    if (lo_a < 0 && hi_a > 0) cv::line(img, px(0, lo_b), px(0, hi_b), cv::Scalar(210, 210, 210), 1);
    if (lo_b < 0 && hi_b > 0) cv::line(img, px(lo_a, 0), px(hi_a, 0), cv::Scalar(210, 210, 210), 1);
    std::ostringstream title;
    title << "x" << a + 1 << " (horizontal) vs x" << b + 1;
    cv::putText(img, title.str(), cv::Point(x0, y0 - 12), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      const size_t c = static_cast<size_t>(std::find(classes.begin(), classes.end(), labels[static_cast<size_t>(i)]) - classes.begin());
      cv::circle(img, px(X(i, a), X(i, b)), 4, palette[c % 8], cv::FILLED, cv::LINE_AA);
    }
    for (const auto& q : queries) {
      const cv::Point p = px(q.coefficients[a], q.coefficients[b]);
      std::vector<cv::Point> tri = {p + cv::Point(0, -7), p + cv::Point(-6, 5), p + cv::Point(6, 5)};
      cv::fillConvexPoly(img, tri, cv::Scalar(0, 0, 0), cv::LINE_AA);
      cv::putText(img, q.name, p + cv::Point(8, 4), cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
  }
  const int lx = img.cols - legend + 10;
  for (size_t c = 0; c < classes.size(); ++c) {
    const cv::Point p(lx, margin + 14 + static_cast<int>(c) * 18);
    cv::circle(img, p, 5, palette[c % 8], cv::FILLED, cv::LINE_AA);
    cv::putText(img, classes[c], p + cv::Point(10, 4), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", img, png)) throw IoError("coefficient plot: PNG encoding failed for " + path.string());
  write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace priortrack::pca
