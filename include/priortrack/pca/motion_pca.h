// priortrack/pca/motion_pca.h — the PCA motion model: mean motion, eigen-motions, phase
// evaluation with derivatives, projection, the eigenvalue-weighted distance, model files.
//
// Thesis ch. 4.1.1. Given N motion vectors y_j (pca/motion_database.h), PCA gives
//
//     y ~ Theta_0 + sum_{i=1..d} x_i Theta_i = Theta_0 + B x                         (eq. 4.4)
//     Q(d) = sum_{i<=d} lambda_i / sum_i lambda_i                                      (eq. 4.5)
//
// Theta_0 the mean motion, Theta_i the unit-norm eigenvectors of the sample covariance
// (1 / (N - 1)) sum (y_j - Theta_0)(y_j - Theta_0)^T with eigenvalues lambda_1 >= lambda_2 ...
// (computed from the thin SVD of the centred N x (M D) data matrix), and d the smallest
// dimension with Q(d) >= 0.9 unless given ("we typically choose m so that Q(d) > 0.9"). The sign
// of every eigen-motion is fixed (its largest-magnitude entry positive) so that models learned
// twice from the same data are identical.
//
// Projection (eq. 4.17): x_i = (y - Theta_0) . Theta_i. Distance (eq. 4.18):
//     d_m(x, x') = sqrt( sum_{i<=d} lambda_i (x_i - x'_i)^2 / sum_{i<=d} lambda_i ).
//
// Phase (eq. 4.3, 4.9): every component Theta_c, c = 0..d, is M poses of D entries; the pose
// at a phase mu is interpolated by a cubic spline through those poses (pca/phase_spline.h:
// periodic for cyclic models, natural for acyclic ones), so that
//     psi(mu; x)  = Theta_0(mu) + sum_i x_i Theta_i(mu)
//     d psi / d x_i = Theta_i(mu)                     ("d theta_j / d x_i reduces to Theta_ij")
//     d psi / d mu  = Theta_0'(mu) + sum_i x_i Theta_i'(mu)
// exactly (the thesis stores finite differences of Theta_i; the spline derivative is exact and
// tested against central differences). psi is a reduced pose vector of layout(); decode it with
// the layout (joint angles; the root's channels come from elsewhere: the tracker's g).
//
// Model file: the CBOR envelope of gp/model_file.h with model_type "pca-motion"; the payload
// holds the sizes, Theta_0, B, all eigenvalues, the training coefficients with their labels,
// sources and motion parameters (for recognition and generation), the mean root trajectory and
// the frame time; the envelope's layout / skeleton slots hold the pose layout and skeleton.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "priortrack/motion/pose_layout.h"
#include "priortrack/pca/motion_database.h"
#include "priortrack/pca/phase_spline.h"

namespace priortrack::pca {

inline constexpr const char* kPcaModelType = "pca-motion";

struct MotionPcaOptions {
  double variance = 0.9;  ///< Q(d) target (thesis: 0.9 for walking, 0.95 for running)
  int dims = 0;           ///< d; 0 = the smallest d with Q(d) >= variance, and at least min_dims
  /// With dims = 0: at least this many eigen-motions (fewer when the vectors give fewer
  /// non-zero eigenvalues). The thesis's walking, running and multi-activity models have d = 5
  /// (Fig. 4.3(d), 144 motion vectors of many subjects and speeds); from a few subjects' cycles
  /// the first components are the differences between the subjects, so that 90% of the variance
  /// can leave two components, too few for the style of one of them (docs/results/generalise.md:
  /// 07 + 35_01 gives d = 2 at 90%). 0: the variance target alone.
  int min_dims = 5;

  bool IsValid(std::string* error) const;
};

class MotionPca {
 public:
  /// PCA of the database's motion vectors (eq. 4.4). Throws InvalidArgument for invalid
  /// options, fewer than 2 vectors, identical vectors, or dims above the number of non-zero
  /// eigenvalues (N - 1 at most).
  static MotionPca learn(const MotionDatabase& database, const MotionPcaOptions& options = {});

  // ---- sizes and components -------------------------------------------------------------
  int samples() const noexcept { return p_.samples; }                     ///< M
  int pose_size() const noexcept { return layout_.size(); }             ///< D (reduced pose entries)
  int dims() const noexcept { return static_cast<int>(p_.basis.cols()); } ///< d
  MotionKind kind() const noexcept { return p_.kind; }
  const PoseLayout& layout() const noexcept { return layout_; }
  const Skeleton& skeleton() const noexcept { return layout_.skeleton(); }
  const Eigen::VectorXd& mean() const noexcept { return p_.mean; }           ///< Theta_0, M D
  const Eigen::MatrixXd& basis() const noexcept { return p_.basis; }         ///< [Theta_1 .. Theta_d], M D x d
  const Eigen::VectorXd& eigenvalues() const noexcept { return p_.eigenvalues; }  ///< every non-zero lambda_i, decreasing
  /// lambda_1 .. lambda_d.
  Eigen::VectorXd retained_eigenvalues() const { return p_.eigenvalues.head(dims()); }
  /// Q(d) of eq. 4.5 (0 for d = 0, 1 for d >= the number of eigenvalues).
  double q_of_d(int d) const;
  /// Q(1), Q(2), ..., Q(number of eigenvalues).
  Eigen::VectorXd q_curve() const;
  double variance_target() const noexcept { return p_.variance_target; }

  // ---- the training database ----------------------------------------------------------
  /// Coefficients x of every training motion vector (eq. 4.17), N x d.
  const Eigen::MatrixXd& training_coefficients() const noexcept { return p_.coefficients; }
  const std::vector<MotionVectorInfo>& training_info() const noexcept { return p_.info; }
  const RootTrajectory& root_trajectory() const noexcept { return p_.root; }
  const Eigen::Vector3d& up() const noexcept { return p_.up; }
  /// The training root's statistics (a JSON object, parse_root_statistics of
  /// motion/root_statistics.h) per frame of root_statistics_frame_time() s ("{}", 0: none).
  const std::string& root_statistics() const noexcept { return p_.root_statistics; }
  double root_statistics_frame_time() const noexcept { return p_.root_statistics_frame_time; }
  const std::vector<double>& legs_together_phases() const noexcept { return p_.legs_together_phases; }
  /// Source frame time of the training data (s) and mean segment duration (s).
  double frame_time() const noexcept { return p_.frame_time; }
  double mean_duration_s() const;
  /// The database options the model was learned with (M, parameterisation, kind, speeds).
  const MotionDatabaseOptions& database_options() const noexcept { return p_.database_options; }

  // ---- projection and distance (eqs. 4.16-4.18) ----------------------------------------
  /// x = B^T (y - Theta_0); y of size M D. Throws InvalidArgument on a wrong size.
  Eigen::VectorXd project(const Eigen::VectorXd& y) const;
  /// Theta_0 + B x.
  Eigen::VectorXd reconstruct(const Eigen::VectorXd& x) const;
  /// d_m of eq. 4.18 over the d retained components.
  double distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const;

  // ---- phase evaluation (eq. 4.9) -------------------------------------------------------
  /// D x (d + 1) matrix [Theta_0(mu), Theta_1(mu), ..., Theta_d(mu)] and, when not null, its
  /// derivative with respect to mu.
  void components_at(double mu, Eigen::MatrixXd* values, Eigen::MatrixXd* derivatives = nullptr) const;
  /// psi(mu; x) and, when not null, d psi / d mu (D) and d psi / d x (D x d).
  void pose_at(double mu, const Eigen::VectorXd& x, Eigen::VectorXd* pose, Eigen::VectorXd* dpose_dmu = nullptr,
               Eigen::MatrixXd* dpose_dx = nullptr) const;
  /// The phase the spline evaluates (mu modulo 1 for cyclic models, clamped for acyclic).
  double reduce_phase(double mu) const noexcept { return spline_.reduce_phase(mu); }

  // ---- sampling (figs. 4.8, 4.9) --------------------------------------------------------
  /// Coefficients at Mahalanobis radius `sigma` (sum x_i^2 / lambda_i = sigma^2) in a uniformly
  /// random direction of the subspace Gaussian N(0, diag(lambda_1..d)); sigma = 0 is the mean motion.
  Eigen::VectorXd sample_coefficients(std::mt19937_64& rng, double sigma) const;

  // ---- construction from stored parts (model files) ------------------------------------
  struct Parts {
    int samples = 0;
    MotionKind kind = MotionKind::Cyclic;
    MotionDatabaseOptions database_options;
    double variance_target = 0.9;
    Eigen::VectorXd mean;
    Eigen::MatrixXd basis;
    Eigen::VectorXd eigenvalues;
    Eigen::MatrixXd coefficients;
    std::vector<MotionVectorInfo> info;
    RootTrajectory root;
    Eigen::Vector3d up = Eigen::Vector3d::UnitY();
    std::vector<double> legs_together_phases;
    double frame_time = 1.0 / 120.0;
    /// MotionDatabase::root_statistics and its frame time ("{}" and 0 in files learned before).
    std::string root_statistics = "{}";
    double root_statistics_frame_time = 0;
  };
  /// Checks every size against the layout; throws InvalidArgument naming the part.
  MotionPca(PoseLayout layout, Parts parts);
  const Parts& parts() const noexcept { return p_; }

 private:
  void build_spline();

  PoseLayout layout_;
  Parts p_;
  PhaseSpline spline_;  ///< M x D (d + 1): component c in columns [c D, (c + 1) D)
};

/// CBOR payload of the model (the envelope's payload), and back.
std::vector<std::uint8_t> encode_motion_pca_payload(const MotionPca& model);
MotionPca decode_motion_pca(const std::vector<std::uint8_t>& payload, const std::string& layout_json,
                            const std::string& skeleton_json, const std::string& source);
/// Model files (gp/model_file.h envelope, model_type "pca-motion"); atomic write. Reading
/// throws ParseError naming the file for anything malformed or of another model type.
void write_motion_pca(const std::filesystem::path& path, const MotionPca& model);
MotionPca read_motion_pca(const std::filesystem::path& path);

}  // namespace priortrack::pca
