// priortrack/pca/recognition.h — who is moving, from the motion-model coefficients (thesis
// ch. 4.1.4, 4.4.3, figs. 4.3, 4.26, 4.27).
//
// "The motion style is encoded by the subspace coefficients in (4.4) ... the intra-subject
// variation in both models is much smaller than the inter-subject variation" (ch. 4.1.4). A
// motion (or a tracked sequence, ch. 4.4.3: one coefficient set for the whole sequence) is
// classified from its coefficients x with the eigenvalue-weighted distance of eq. 4.18,
//     d_m(x, x') = sqrt( sum_i lambda_i (x_i - x'_i)^2 / sum_i lambda_i ),
// either against the class means (nearest class mean) or against the training vectors
// (k nearest neighbours, majority vote, ties broken by the smaller summed distance). Classes
// are the labels of the training vectors (subjects by default; activities where a model holds
// several). A motion file of several cycles is represented by the mean of its cycles'
// coefficients (eq. 4.17 per cycle). The reported distance is d_m to the predicted class's
// mean, so that a motion far from every class shows a large distance.
//
// Leave-one-cycle-out: every motion vector in turn is removed, the PCA relearned from the
// others (same options), the held-out vector projected and classified. A vector whose class
// has no other member cannot be recognised; it is counted separately.
//
// Coefficient plot (figs. 4.3, 4.26): PNG with the first two coefficients (and, when d >= 3,
// a second panel with coefficients 2 and 3), training vectors coloured by class with a legend,
// optional query points as black triangles with their names.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "priortrack/pca/motion_database.h"
#include "priortrack/pca/motion_pca.h"

namespace priortrack::pca {

enum class Classifier : unsigned char { NearestMean, KNearest };

struct RecognitionOptions {
  Classifier classifier = Classifier::NearestMean;
  int k = 3;  ///< neighbours for KNearest
  bool IsValid(std::string* error) const;
};

struct ClassSummary {
  std::string label;
  Eigen::VectorXd mean;  ///< mean coefficients
  int count = 0;
};

struct Prediction {
  std::string label;
  double distance = 0;  ///< d_m to the predicted class's mean
  std::vector<std::pair<std::string, double>> class_distances;  ///< d_m to every class mean, nearest first
};

class Recognizer {
 public:
  /// Classes from the model's own training coefficients and labels.
  explicit Recognizer(const MotionPca& model);
  /// Classes from given coefficients (rows, d columns) and labels of one model.
  Recognizer(const MotionPca& model, Eigen::MatrixXd coefficients, std::vector<std::string> labels);

  Prediction classify(const Eigen::VectorXd& x, const RecognitionOptions& options = {}) const;
  const std::vector<ClassSummary>& classes() const noexcept { return classes_; }

 private:
  const MotionPca* model_;
  Eigen::MatrixXd coefficients_;
  std::vector<std::string> labels_;
  std::vector<ClassSummary> classes_;
};

/// Coefficients of a motion: mean of the projections of its segments (cycles). Throws
/// InvalidArgument when it has no segment.
Eigen::VectorXd motion_coefficients(const MotionPca& model, const MotionSource& source);

struct HeldOutResult {
  std::string source, label, predicted;
  double distance = 0;
  bool recognisable = true;  ///< its class had another member
  bool correct = false;
};

struct CrossValidationResult {
  std::vector<HeldOutResult> results;
  int recognisable = 0;
  int correct = 0;
  double accuracy() const { return recognisable ? static_cast<double>(correct) / recognisable : 0.0; }
};

/// Leave-one-cycle-out accuracy on a database (see header).
CrossValidationResult leave_one_out(const MotionDatabase& database, const MotionPcaOptions& pca_options,
                                    const RecognitionOptions& options = {});

/// The database restricted to some rows (same layout, options and root trajectory).
MotionDatabase select_vectors(const MotionDatabase& database, const std::vector<int>& rows);

struct QueryPoint {
  std::string name;
  Eigen::VectorXd coefficients;
};

/// Writes the coefficient plot (see header) atomically. Throws InvalidArgument for d < 2.
void write_coefficient_plot(const std::filesystem::path& path, const MotionPca& model,
                            const std::vector<QueryPoint>& queries = {}, int panel_size = 420);

}  // namespace priortrack::pca
