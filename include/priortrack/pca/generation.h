// priortrack/pca/generation.h — a new person's motion at another motion parameter (thesis
// ch. 4.5.3) and its cross-validation (ch. 4.5.4.2, fig. 4.33).
//
// Database: the model's training vectors y^{p,s} with coefficients x^{p,s} (eq. 4.17), person
// p = the vector's label, s = its motion parameter (normalised walking speed v / L by default,
// or given per motion). Per person, the cycles of one source motion are averaged (one point
// per trial) and the coefficients are interpolated across s by a natural cubic spline
// ("to produce smooth transitions between motion parameters, we take the x~ coefficients to be
// Cubic Spline Interpolations"); with two trials the spline is a line, with one a constant.
// Outside a person's range of s the curve continues linearly with its end slope (constant for
// one trial): that is extrapolation, and generate() says so.
//
// Generation from a new motion's coefficients x^{x,s1} (eq. 4.17 of its cycle(s)):
//     d_p = d_m(x^{x,s1}, x^p(s1))                                                 (eq. 4.18)
//     w_p = d_p^-1 / sum_q d_q^-1                                                  (eq. 4.19)
//     x~^{x,s2} = sum_p w_p x^p(s2),   y~ = Theta_0 + sum_i x~_i Theta_i            (eq. 4.20)
// (a person at distance 0 takes all the weight). The generated motion plays at the cycle
// duration interpolated the same way, with the root advancing s2 L T per cycle (a walking speed
// of s2 leg lengths per second; pca/synthesis.h), "the root node translation ... multiplied by
// the hip joint height H_i of the subject to animate".
//
// Cross-validation (ch. 4.5.4.2), for each database person p in turn: PCA relearned without
// p's vectors; then, in that PCA,
//   interpolation error = mean over ordered pairs of p's trials (s1 != s2) of
//                         d_m(x~^{p,s2} from p's s1 trial, x^{p,s2} of each s2 cycle);
//                         when p has a single trial, s2 = s1 (generation at the same parameter
//                         against the trial's own cycles), flagged same_parameter_only;
//   intra-variability   = mean d_m between different cycles of the same trial of p;
//   inter-variability   = mean d_m between p's cycles and every other person's cycles.
// "Note that the interpolation error is consistently larger than the intra-variability but
// much smaller than the inter-variability in the three databases."
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "priortrack/motion/motion.h"
#include "priortrack/pca/motion_database.h"
#include "priortrack/pca/motion_pca.h"

namespace priortrack::pca {

/// One person's coefficients (and cycle durations) as functions of the motion parameter.
class ParameterCurve {
 public:
  ParameterCurve() = default;
  /// `parameters` strictly increasing after sorting (duplicates averaged); rows of `values`
  /// one per parameter.
  ParameterCurve(std::vector<double> parameters, Eigen::MatrixXd values);
  Eigen::VectorXd at(double s) const;
  double min() const { return s_.front(); }
  double max() const { return s_.back(); }
  bool inside(double s, double tolerance = 1e-9) const { return s >= min() - tolerance && s <= max() + tolerance; }
  int size() const { return static_cast<int>(s_.size()); }

 private:
  std::vector<double> s_;
  Eigen::MatrixXd v_, second_;
};

struct PersonCurve {
  std::string label;
  ParameterCurve coefficients;  ///< x^p(s)
  ParameterCurve duration;      ///< cycle duration (s) as a function of s
};

struct Generated {
  Eigen::VectorXd coefficients;                            ///< x~^{x,s2}
  double duration_s = 0;                                   ///< weighted cycle duration at s2
  std::vector<std::pair<std::string, double>> weights;     ///< w_p (eq. 4.19)
  std::vector<std::pair<std::string, double>> distances;   ///< d_p (eq. 4.18)
  std::vector<std::string> warnings;                       ///< extrapolation notes
};

class MotionGenerator {
 public:
  /// Curves of every labelled person of the model's training set.
  explicit MotionGenerator(const MotionPca& model);
  /// Curves from given coefficients / infos (rows of `coefficients` match `info`).
  MotionGenerator(const MotionPca& model, const Eigen::MatrixXd& coefficients, const std::vector<MotionVectorInfo>& info);

  const std::vector<PersonCurve>& persons() const noexcept { return persons_; }
  /// Eqs. 4.18-4.20. Throws InvalidArgument for a coefficient vector of the wrong size.
  Generated generate(const Eigen::VectorXd& x_new, double s1, double s2) const;

 private:
  const MotionPca* model_;
  std::vector<PersonCurve> persons_;
};

/// The generated motion on the model's skeleton (or `leg_length_mm` of the animated subject):
/// `cycles` cycles of x~ at the generated duration, the root advancing s2 L T per cycle when
/// the parameter is a normalised speed (parameters given by the user keep the mean advance).
Motion generated_motion(const MotionPca& model, const Generated& g, double s2, int cycles = 3, double leg_length_mm = 0,
                        bool parameter_is_speed = true);

struct GenerationValidation {
  std::string label;
  int trials = 0, cycles = 0;
  double intra_variability = 0;     ///< NaN when no trial has two cycles
  double inter_variability = 0;
  double interpolation_error = 0;
  int pairs = 0;
  bool same_parameter_only = false;
};

/// Ch. 4.5.4.2 per held-out person (see header). Persons without vectors of their own left
/// after removal are skipped; needs >= 2 persons.
std::vector<GenerationValidation> cross_validate_generation(const MotionDatabase& database,
                                                            const MotionPcaOptions& pca_options);

}  // namespace priortrack::pca
