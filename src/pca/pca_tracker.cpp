#include "priortrack/pca/pca_tracker.h"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>

#include "pca/pca_costs.h"
#include "pca/root_pose.h"
#include "priortrack/body/joint_sets.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "priortrack/core/statistics.h"
#include "priortrack/track/noise_estimate.h"
#include "priortrack/track/root_direction_cost.h"
#include "track/views.h"
#include "priortrack/track/body_model.h"
#include "priortrack/track/orientation_smoothness_cost.h"
#include "priortrack/track/second_difference_cost.h"
#include "priortrack/track/stereo_cost.h"
#include "track/image_terms.h"

namespace priortrack::pca {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Per-frame variables; addresses must stay fixed while a problem refers to them.
struct FrameVars {
  double mu = 0;
  double z[3] = {0, 0, 0};
  double phi[3] = {0, 0, 0};
  Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();
};

void recentre(FrameVars& v) {
  v.Q = so3_exp(Eigen::Vector3d(v.phi[0], v.phi[1], v.phi[2])) * v.Q;
  const Eigen::Quaterniond q(v.Q);  // keep Q orthonormal over thousands of updates
  v.Q = q.normalized().toRotationMatrix();
  v.phi[0] = v.phi[1] = v.phi[2] = 0;
}

bool finite(const FrameVars& v) {
  return std::isfinite(v.mu) && std::isfinite(v.z[0]) && std::isfinite(v.z[1]) && std::isfinite(v.z[2]) &&
         std::isfinite(v.phi[0]) && std::isfinite(v.phi[1]) && std::isfinite(v.phi[2]) && v.Q.allFinite();
}

// The observed joints of one frame, matched to skeleton joints.
struct FrameObservations {
  std::vector<int> joints;             // skeleton joint indices
  std::vector<Eigen::Vector2d> pixels;
  std::vector<double> weights;         // sqrt(c) / sigma_e
};

// Everything a tracking run shares: model, body, observations, per-frame variables.
class Session {
 public:
  Session(const MotionPca& model, const ObservationSequence& obs, const PcaTrackerOptions& o, const ImageCues& cues = {})
      : model_(model),
        obs_(obs),
        o_(o),
        body_(model.layout(), Eigen::VectorXd::Zero(model.skeleton().num_dofs()), obs.camera, nullptr),
        vars_(static_cast<size_t>(obs.num_frames())) {
    const std::vector<int> joint_of_column = map_columns();
    // sigma_e = 0 (automatic) is resolved by track_pca's two passes; the other entry points
    // (initial_state, fit_sequence) keep the thesis's 10 px.
    const double sigma_e = o.sigma_e > 0 ? o.sigma_e : 10.0;
    for (int t = 0; t < obs.num_frames(); ++t) {
      FrameObservations f;
      for (int k = 0; k < obs.num_joints(); ++k) {
        const int j = joint_of_column[static_cast<size_t>(k)];
        if (j < 0 || !obs.observed(t, k)) continue;
        f.joints.push_back(j);
        f.pixels.emplace_back(obs.u(t, k), obs.v(t, k));
        f.weights.push_back(std::sqrt(obs.confidence(t, k)) / sigma_e);
      }
      frames_.push_back(std::move(f));
    }
    if (o.robust != RobustLoss::None) {
      const double a = (o.robust_scale_px > 0 ? o.robust_scale_px : 3 * sigma_e) / sigma_e;
      robust_scale_ = a;
    }
    std::size_t points = 0;
    for (const StereoSequence& c : cues.stereo) points += c.num_points();
    if (points > 0 && o.stereo_weight > 0 && o.stereo_points > 0) {
      volume_ = priortrack::costs::stereo_volume(default_body_volume(model.skeleton()), o.stereo_sharpness);
      volume_joints_ = priortrack::costs::volume_joints(volume_);
      std::vector<int> frames(static_cast<size_t>(obs.num_frames()));
      for (int t = 0; t < obs.num_frames(); ++t) frames[static_cast<size_t>(t)] = t;
      stereo_order_ = priortrack::costs::shuffled_stereo_points(cues.stereo, frames, o.stereo_seed);
    }
    // The image terms of the one view: the body volume of the model's skeleton, the pixel
    // samples of each mask (fixed seed per frame, as the GP tracker's) and the grey frames.
    const bool masks = priortrack::detail::silhouette_term_runs(cues.silhouettes, o);
    const bool flow = priortrack::detail::flow_term_runs(cues.frames, o);
    if (masks || flow) {
      image_volume_ = default_body_volume(model.skeleton());
      image_joints_ = priortrack::costs::volume_joints(image_volume_);
    }
    if (masks) {
      samples_.resize(static_cast<size_t>(obs.num_frames()));
      for (int t = 0; t < obs.num_frames(); ++t)
        samples_[static_cast<size_t>(t)] =
            priortrack::detail::silhouette_samples_of(cues.silhouettes.front().frames[static_cast<size_t>(t)], o, t, 0);
    }
    if (flow) {
      grey_ = &cues.frames.front();
      flow_.resize(static_cast<size_t>(obs.num_frames()));
    }
    // The root terms, from the training root's statistics (per frame of their own rate).
    const std::string source = "the pca-motion model's root statistics";
    const double stats_dt = model.root_statistics_frame_time();
    if (stats_dt > 0) {
      model_frames_per_frame_ = obs.fps > 0 ? 1.0 / (obs.fps * stats_dt) : 1.0;
      if (o.root_up_weight > 0) {
        const auto up = parse_root_statistics(model.root_statistics(), "root_up", source);
        if (up && up->directed()) {
          root_up_ = priortrack::costs::RootDirectionModel::from(*up, o.root_up_min_sd);
          world_up_ = priortrack::detail::world_up(o.world_up, std::span<const ObservationSequence>(&obs, 1));
        }
      }
      if (root_up_ && o.root_up_given_pose)
        root_up_given_pose_ = parse_root_up_given_pose(model.root_statistics(), model.layout().size(), source);
      if (o.root_turn_weight > 0)
        if (const auto turn = parse_root_statistics(model.root_statistics(), "root_turn", source))
          root_turn_ = priortrack::costs::RootTurnModel::from(*turn, o.root_turn_min_sd);
    }
  }

  bool root_up_term() const { return root_up_.has_value(); }
  bool root_turn_term() const { return root_turn_.has_value(); }

  /// The root terms of frame j: up on phi_j (its mean from the pose psi(mu_j; x) at the window's
  /// start when the model has the regression, as the GP tracker's), turn on (phi_{j-1}, phi_j)
  /// for j >= 1.
  void add_root_terms(ceres::Problem* problem, int j, const Eigen::VectorXd& x) {
    FrameVars& v = vars(j);
    if (root_up_) {
      priortrack::costs::RootDirectionModel up = *root_up_;
      if (root_up_given_pose_) {
        Eigen::VectorXd pose;
        model_.pose_at(v.mu, x, &pose);
        up = priortrack::costs::RootDirectionModel::at_pose(*root_up_, *root_up_given_pose_, pose, o_.root_up_min_sd);
      }
      problem->AddResidualBlock(priortrack::costs::make_root_direction_cost(up, &v.Q, world_up_, 1.0, o_.root_up_weight), nullptr,
                                v.phi);
    }
    if (root_turn_ && j >= 1) {
      FrameVars& b = vars(j - 1);
      problem->AddResidualBlock(
          priortrack::costs::make_root_turn_cost(*root_turn_, &b.Q, &v.Q, model_frames_per_frame_, o_.root_turn_weight),
          new ceres::CauchyLoss(o_.root_turn_cauchy), b.phi, v.phi);
    }
  }

  const MotionPca& model() const { return model_; }
  const PcaTrackerOptions& options() const { return o_; }
  FrameVars& vars(int t) { return vars_[static_cast<size_t>(t)]; }
  const FrameObservations& frame(int t) const { return frames_[static_cast<size_t>(t)]; }
  int num_frames() const { return static_cast<int>(vars_.size()); }

  // Owns the per-frame caches of one problem.
  struct ProblemParts {
    std::vector<std::unique_ptr<priortrack::costs::FrameKinematics>> kinematics;
    std::vector<std::unique_ptr<detail::FramePose>> poses;
  };

  /// The stereo term of frame t (gated around its current root position). Returns the points used.
  int add_stereo(ceres::Problem* problem, ProblemParts* parts, int t, double* x, double* mu, double* z, double* phi,
                 const Eigen::Matrix3d* Q) {
    if (stereo_order_.empty()) return 0;
    std::vector<Eigen::Vector3d> pts = priortrack::costs::gated_stereo_points(
        stereo_order_[static_cast<size_t>(t)], Eigen::Vector3d(z[0], z[1], z[2]), o_.stereo_gate_mm, o_.stereo_points);
    if (pts.empty()) return 0;
    const int n = static_cast<int>(pts.size());
    parts->kinematics.push_back(std::make_unique<priortrack::costs::FrameKinematics>(body_, volume_joints_, Q));
    parts->poses.push_back(std::make_unique<detail::FramePose>(model_));
    auto inner = std::make_unique<priortrack::costs::StereoCost>(parts->kinematics.back().get(), &volume_, std::move(pts),
                                                                  priortrack::detail::stereo_cost_options(o_));
    problem->AddResidualBlock(new detail::PcaChainCost(parts->poses.back().get(), std::move(inner)), nullptr, x, mu, z, phi);
    return n;
  }

  /// The silhouette term of frame t (its pixel samples). Returns the block (nullptr: none).
  ceres::ResidualBlockId add_silhouette(ceres::Problem* problem, ProblemParts* parts, int t, double* x, double* mu, double* z,
                                        double* phi, const Eigen::Matrix3d* Q) {
    if (samples_.empty() || samples_[static_cast<size_t>(t)].foreground.empty()) return nullptr;
    const SilhouetteSamples& ps = samples_[static_cast<size_t>(t)];
    parts->kinematics.push_back(std::make_unique<priortrack::costs::FrameKinematics>(body_, image_joints_, Q));
    parts->poses.push_back(std::make_unique<detail::FramePose>(model_));
    auto inner = std::make_unique<priortrack::costs::SilhouetteCost>(parts->kinematics.back().get(), &image_volume_, &obs_.camera,
                                                                      ps.foreground, ps.background,
                                                                      priortrack::detail::silhouette_cost_options(o_));
    return problem->AddResidualBlock(new detail::PcaChainCost(parts->poses.back().get(), std::move(inner)), nullptr, x, mu, z, phi);
  }

  /// The silhouette term's e (mm, track/silhouette_cost.h) of frame t's samples at its current
  /// estimate with coefficients x; empty without a mask.
  std::vector<double> silhouette_gaps(int t, const Eigen::VectorXd& x) {
    if (samples_.empty() || samples_[static_cast<size_t>(t)].foreground.empty()) return {};
    const SilhouetteSamples& ps = samples_[static_cast<size_t>(t)];
    FrameVars& v = vars(t);
    priortrack::costs::FrameKinematics kin(body_, image_joints_, &v.Q);
    Eigen::VectorXd pose;
    model_.pose_at(v.mu, x, &pose);
    const priortrack::costs::SilhouetteCost cost(&kin, &image_volume_, &obs_.camera, ps.foreground, ps.background,
                                                 priortrack::detail::silhouette_cost_options(o_));
    return cost.gaps(v.z, v.phi, pose.data());
  }

  /// The correspondences of frame t (t >= 1): the body of frame t - 1 at its current (final)
  /// estimate with coefficients x, its textured pixels followed into frame t. Made once per frame.
  void match_flow(int t, const Eigen::VectorXd& x) {
    if (flow_.empty() || t < 1 || flow_[static_cast<size_t>(t)]) return;
    const FrameVars& prev = vars(t - 1);
    priortrack::costs::FrameKinematics kin(body_, image_joints_, &prev.Q);
    Eigen::VectorXd pose;
    model_.pose_at(prev.mu, x, &pose);
    flow_[static_cast<size_t>(t)].emplace();
    if (!kin.update(prev.z, prev.phi, pose.data(), false)) return;
    std::vector<Eigen::Isometry3d> frames;
    kin.world_frames(&frames);
    *flow_[static_cast<size_t>(t)] =
        priortrack::detail::match_flow_points(pose_volume(image_volume_, frames), obs_.camera,
                                              grey_->frames[static_cast<size_t>(t - 1)], grey_->frames[static_cast<size_t>(t)],
                                              priortrack::detail::flow_match_options(o_))
            .points;
  }

  /// The correspondence term of frame t (after match_flow). Returns the block (nullptr: none).
  ceres::ResidualBlockId add_flow(ceres::Problem* problem, ProblemParts* parts, int t, double* x, double* mu, double* z,
                                  double* phi, const Eigen::Matrix3d* Q, int* points) {
    *points = 0;
    if (flow_.empty() || !flow_[static_cast<size_t>(t)] || flow_[static_cast<size_t>(t)]->empty()) return nullptr;
    const std::vector<priortrack::costs::FlowPoint>& pts = *flow_[static_cast<size_t>(t)];
    *points = static_cast<int>(pts.size());
    parts->kinematics.push_back(std::make_unique<priortrack::costs::FrameKinematics>(body_, image_joints_, Q));
    parts->poses.push_back(std::make_unique<detail::FramePose>(model_));
    auto inner = std::make_unique<priortrack::costs::FlowCost>(parts->kinematics.back().get(), &obs_.camera, pts,
                                                                priortrack::detail::flow_cost_options(o_));
    return problem->AddResidualBlock(new detail::PcaChainCost(parts->poses.back().get(), std::move(inner)), nullptr, x, mu, z, phi);
  }

  ceres::LossFunction* loss() const {
    if (o_.robust == RobustLoss::Huber) return new ceres::HuberLoss(robust_scale_);
    if (o_.robust == RobustLoss::Cauchy) return new ceres::CauchyLoss(robust_scale_);
    return nullptr;
  }

  /// Observation terms of frame t with the given parameter blocks. Returns the number added.
  int add_observations(ceres::Problem* problem, ProblemParts* parts, int t, double* x, double* mu, double* z, double* phi,
                       const Eigen::Matrix3d* Q, std::vector<ceres::ResidualBlockId>* ids = nullptr) {
    const FrameObservations& f = frame(t);
    if (f.joints.empty()) return 0;
    parts->kinematics.push_back(std::make_unique<priortrack::costs::FrameKinematics>(body_, f.joints, Q));
    parts->poses.push_back(std::make_unique<detail::FramePose>(model_));
    for (size_t k = 0; k < f.joints.size(); ++k) {
      const ceres::ResidualBlockId id = problem->AddResidualBlock(
          new detail::PcaJointObservationCost(parts->poses.back().get(), parts->kinematics.back().get(), static_cast<int>(k),
                                              f.pixels[k], f.weights[k]),
          loss(), x, mu, z, phi);
      if (ids) ids->push_back(id);
    }
    return static_cast<int>(f.joints.size());
  }

  /// Smoothness of frame j (needs j >= 2) on its own and its two predecessors' blocks.
  void add_smoothness(ceres::Problem* problem, int j) {
    FrameVars &a = vars(j - 2), &b = vars(j - 1), &c = vars(j);
    problem->AddResidualBlock(new priortrack::costs::SecondDifferenceCost(3, o_.sigma_z), nullptr, a.z, b.z, c.z);
    problem->AddResidualBlock(priortrack::costs::make_orientation_smoothness(&a.Q, &b.Q, &c.Q, o_.sigma_o), nullptr, a.phi,
                              b.phi, c.phi);
    problem->AddResidualBlock(new priortrack::costs::SecondDifferenceCost(1, o_.sigma_mu), nullptr, &a.mu, &b.mu, &c.mu);
  }

  /// Phase-rate prior between frames j-1 and j (see pca_tracker.h); `rate` from the initial phases.
  void add_phase_rate(ceres::Problem* problem, int j, double rate) {
    if (o_.phase_rate_sigma <= 0 || !(std::abs(rate) > 0)) return;
    problem->AddResidualBlock(new detail::PhaseRateCost(rate, o_.phase_rate_sigma * std::abs(rate)), nullptr, &vars(j - 1).mu,
                              &vars(j).mu);
  }

  /// Mean image distance of frame t's observed joints at the current estimate.
  double reprojection(int t, const Eigen::VectorXd& x) {
    const FrameObservations& f = frame(t);
    if (f.joints.empty()) return 0.0;
    FrameVars& v = vars(t);
    priortrack::costs::FrameKinematics fk(body_, f.joints, &v.Q);
    Eigen::VectorXd pose;
    model_.pose_at(v.mu, x, &pose);
    if (!fk.update(v.z, v.phi, pose.data(), false)) return std::numeric_limits<double>::infinity();
    double sum = 0;
    for (size_t k = 0; k < f.joints.size(); ++k)
      sum += (obs_.camera.project(fk.positions().col(static_cast<Eigen::Index>(k))) - f.pixels[k]).norm();
    return sum / static_cast<double>(f.joints.size());
  }

  /// The motion of the current estimates (pose per frame from its own coefficients).
  Motion motion(const Eigen::MatrixXd& coefficients) const {
    const Skeleton& s = model_.skeleton();
    Motion m;
    m.skeleton = s;
    m.frame_time = obs_.fps > 0 ? 1.0 / obs_.fps : model_.frame_time();
    m.source = "pca-motion tracking of " + (obs_.source.empty() ? std::string("observations") : obs_.source);
    m.frames.resize(num_frames(), s.num_dofs());
    Eigen::VectorXd dofs = Eigen::VectorXd::Zero(s.num_dofs()), pose;
    for (int t = 0; t < num_frames(); ++t) {
      const FrameVars& v = vars_[static_cast<size_t>(t)];
      model_.pose_at(v.mu, coefficients.row(t).transpose(), &pose);
      dofs = model_.layout().decode(pose, dofs);
      const Eigen::Matrix3d R = so3_exp(Eigen::Vector3d(v.phi[0], v.phi[1], v.phi[2])) * v.Q;
      pca::detail::set_root_dofs(s, R, Eigen::Vector3d(v.z[0], v.z[1], v.z[2]), &dofs);
      m.frames.row(t) = dofs.transpose();
    }
    return m;
  }

  const ObservationSequence& observations() const { return obs_; }
  const priortrack::costs::BodyModel& body() const { return body_; }

 private:
  std::vector<int> map_columns() const {
    const SkeletonKeypoints k = resolve_keypoints(model_.skeleton());
    const auto keys = obs_.keypoints();
    std::vector<int> out(keys.size(), -1);
    int matched = 0;
    for (size_t i = 0; i < keys.size(); ++i)
      if (keys[i] && k.has(*keys[i])) out[i] = k[*keys[i]], ++matched;
    if (matched == 0)
      throw InvalidArgument("PCA tracking: the observations of " + obs_.source + " (joint set " + obs_.joint_set +
                            ") share no keypoint with skeleton '" + model_.skeleton().name + "'");
    return out;
  }

  const MotionPca& model_;
  const ObservationSequence& obs_;
  PcaTrackerOptions o_;
  priortrack::costs::BodyModel body_;
  std::vector<FrameVars> vars_;
  std::vector<FrameObservations> frames_;
  double robust_scale_ = 1.0;
  BodyVolume volume_;
  std::vector<int> volume_joints_;
  std::vector<std::vector<Eigen::Vector3d>> stereo_order_;  ///< per frame (empty: no stereo term)
  BodyVolume image_volume_;                 ///< the silhouette and flow terms' body
  std::vector<int> image_joints_;
  std::vector<SilhouetteSamples> samples_;  ///< per frame (empty: no silhouette term)
  const GreyFrames* grey_ = nullptr;        ///< the view's frames (flow term)
  std::vector<std::optional<std::vector<priortrack::costs::FlowPoint>>> flow_;  ///< per frame, once matched (empty: no flow term)
  std::optional<priortrack::costs::RootDirectionModel> root_up_;  ///< the up term, when on
  std::optional<priortrack::costs::RootTurnModel> root_turn_;     ///< the turn term, when on
  std::optional<RootUpGivenPose> root_up_given_pose_;             ///< the up term's pose regression, when on
  Eigen::Vector3d world_up_ = Eigen::Vector3d::UnitY();
  double model_frames_per_frame_ = 1.0;  ///< the statistics' frames per observation frame
};

ceres::Solver::Options solver_options(int max_iterations, bool sparse) {
  ceres::Solver::Options s;
  s.minimizer_type = ceres::TRUST_REGION;
  s.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  s.linear_solver_type = sparse ? ceres::SPARSE_NORMAL_CHOLESKY : ceres::DENSE_QR;
  s.max_num_iterations = max_iterations;
  s.num_threads = 1;
  s.logging_type = ceres::SILENT;
  s.minimizer_progress_to_stdout = false;
  s.function_tolerance = 1e-8;
  s.parameter_tolerance = 1e-10;
  return s;
}

// Centroid and RMS spread (px) of frame t's observed joints.
bool image_spread(const FrameObservations& f, Eigen::Vector2d* centroid, double* rms) {
  if (f.pixels.size() < 2) return false;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : f.pixels) c += p;
  c /= static_cast<double>(f.pixels.size());
  double s = 0;
  for (const auto& p : f.pixels) s += (p - c).squaredNorm();
  *centroid = c;
  *rms = std::sqrt(s / static_cast<double>(f.pixels.size()));
  return *rms > 1e-6;
}

struct InitialPose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d z = Eigen::Vector3d::Zero();
  double cost = std::numeric_limits<double>::infinity();
};

// Fits one global pose (z, o) shared by frames [0, n) with x and the phases held fixed.
InitialPose fit_initial_pose(Session& session, const std::vector<double>& phases, const Eigen::VectorXd& x0,
                             const Eigen::Matrix3d& R_start, const Eigen::Vector3d* z_given, int n) {
  const MotionPca& model = session.model();
  const ObservationSequence& obs = session.observations();
  const PinholeCamera& cam = obs.camera;
  InitialPose out;
  out.R = R_start;
  // Depth from the 3D / 2D spread of the first observed frame.
  int first = -1;
  for (int t = 0; t < n && first < 0; ++t)
    if (session.frame(t).pixels.size() >= 2) first = t;
  if (first < 0) return out;
  if (z_given) {
    out.z = *z_given;
  } else {
    Eigen::Vector2d c2;
    double rms2 = 0;
    image_spread(session.frame(first), &c2, &rms2);
    FrameVars probe;
    probe.Q = R_start;
    priortrack::costs::FrameKinematics fk(session.body(), session.frame(first).joints, &probe.Q);
    Eigen::VectorXd pose;
    model.pose_at(phases[static_cast<size_t>(first)], x0, &pose);
    if (!fk.update(probe.z, probe.phi, pose.data(), false)) return out;
    const Eigen::Matrix3Xd& p = fk.positions();  // root at the origin
    const Eigen::Vector3d c3 = p.rowwise().mean();
    double rms3 = 0;
    for (Eigen::Index k = 0; k < p.cols(); ++k) {
      const Eigen::Vector3d q = cam.camera_R_world * (p.col(k) - c3);
      rms3 += q.head<2>().squaredNorm();
    }
    rms3 = std::sqrt(rms3 / static_cast<double>(p.cols()));
    const double depth = 0.5 * (cam.fx + cam.fy) * rms3 / rms2;
    const Eigen::Vector3d pc((c2.x() - cam.cx) / cam.fx * depth, (c2.y() - cam.cy) / cam.fy * depth, depth);
    const Eigen::Vector3d world_c = cam.camera_R_world.transpose() * (pc - cam.camera_t_world);
    out.z = world_c - c3;
  }
  FrameVars g;
  g.Q = R_start;
  for (int i = 0; i < 3; ++i) g.z[i] = out.z[i];
  std::vector<double> mus(phases.begin(), phases.begin() + n);
  Eigen::VectorXd x = x0;
  ceres::Problem::Options po;
  ceres::Problem problem(po);
  Session::ProblemParts parts;
  int terms = 0;
  for (int t = 0; t < n; ++t) terms += session.add_observations(&problem, &parts, t, x.data(), &mus[static_cast<size_t>(t)], g.z, g.phi, &g.Q);
  if (terms == 0) return out;
  problem.SetParameterBlockConstant(x.data());
  for (int t = 0; t < n; ++t) problem.SetParameterBlockConstant(&mus[static_cast<size_t>(t)]);
  if (z_given) problem.SetParameterBlockConstant(g.z);
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(30, false), &problem, &summary);
  if (!finite(g) || !std::isfinite(summary.final_cost)) return out;
  recentre(g);
  out.R = g.Q;
  out.z = Eigen::Vector3d(g.z[0], g.z[1], g.z[2]);
  out.cost = summary.final_cost;
  return out;
}

Eigen::Matrix3d upright_rotation(const MotionPca& model) {
  const Eigen::RowVectorXd q = model.root_trajectory().rotation.row(0);
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

// Chooses the initial phases and frame-0 global pose; fills the vars of every frame with them.
InitialState initialise(Session& session, const Eigen::VectorXd& x0) {
  const MotionPca& model = session.model();
  const PcaTrackerOptions& o = session.options();
  const int T = session.num_frames();
  const int n = std::min(T, o.window);
  const auto candidates = phase_candidates(model, session.observations(), o.phase);
  std::vector<Eigen::Matrix3d> rotations;
  std::optional<Eigen::Vector3d> z_given;
  if (o.initial_motion) {
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    pca::detail::root_of_dofs(o.initial_motion->skeleton, o.initial_motion->frame(0), &R, &p);
    rotations.push_back(R);
    z_given = p;
  } else {
    const Eigen::Vector3d up = model.up().normalized();
    const Eigen::Matrix3d base = upright_rotation(model);
    for (int k = 0; k < o.yaw_candidates; ++k)
      rotations.push_back(so3_exp(up * (2 * M_PI * k / o.yaw_candidates)) * base);
  }
  InitialPose best;
  size_t best_candidate = 0;
  for (size_t c = 0; c < candidates.size(); ++c) {
    for (const Eigen::Matrix3d& R : rotations) {
      const InitialPose p = fit_initial_pose(session, candidates[c], x0, R, z_given ? &*z_given : nullptr, n);
      if (p.cost < best.cost) {
        best = p;
        best_candidate = c;
      }
    }
  }
  if (!std::isfinite(best.cost))
    throw InvalidArgument("PCA tracking: no joint of the first " + std::to_string(n) + " frames of " +
                          session.observations().source + " is observed; cannot place the body");
  const std::vector<double>& phases = candidates[best_candidate];
  for (int t = 0; t < T; ++t) {
    FrameVars& v = session.vars(t);
    v.mu = phases[static_cast<size_t>(t)];
    v.Q = best.R;
    for (int i = 0; i < 3; ++i) v.z[i] = best.z[i];
  }
  return InitialState{phases, best.R, best.z, best.cost};
}

// Zero-acceleration extrapolation of frame j from j-1, j-2 (phase: like the initial schedule).
void extrapolate(Session& session, int j, const std::vector<double>& initial_phase) {
  FrameVars& v = session.vars(j);
  const FrameVars& a = session.vars(j - 1);
  v.mu = a.mu + (initial_phase[static_cast<size_t>(j)] - initial_phase[static_cast<size_t>(j - 1)]);
  if (j < 2) {
    v.Q = a.Q;
    for (int i = 0; i < 3; ++i) v.z[i] = a.z[i];
    return;
  }
  const FrameVars& b = session.vars(j - 2);
  for (int i = 0; i < 3; ++i) v.z[i] = 2 * a.z[i] - b.z[i];
  v.Q = a.Q * b.Q.transpose() * a.Q;
  const Eigen::Quaterniond q(v.Q);
  v.Q = q.normalized().toRotationMatrix();
  v.phi[0] = v.phi[1] = v.phi[2] = 0;
}

}  // namespace

bool PcaTrackerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (!(sigma_e >= 0) || !(sigma_z > 0) || !(sigma_o > 0) || !(sigma_mu > 0) || !(sigma_x > 0))
    return fail("sigma_e (0 = automatic), sigma_z, sigma_o, sigma_mu and sigma_x must be > 0");
  if (!(sigma_e_min > 0) || !(sigma_e_max >= sigma_e_min)) return fail("sigma_e_min and sigma_e_max must satisfy 0 < min <= max");
  if (!(prior_sigma >= 0)) return fail("prior_sigma must be >= 0 (0 = no prior)");
  if (!(phase_rate_sigma >= 0)) return fail("phase_rate_sigma must be >= 0 (0 = off)");
  if (window < 1) return fail("window (tau + 1) must be >= 1, found " + std::to_string(window));
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(robust_scale_px >= 0)) return fail("robust_scale_px must be >= 0 (0 = 3 sigma_e)");
  if (yaw_candidates < 1) return fail("yaw_candidates must be >= 1");
  if (!(root_up_weight >= 0) || !(root_turn_weight >= 0) || !std::isfinite(root_up_weight) || !std::isfinite(root_turn_weight))
    return fail("root_up_weight and root_turn_weight must be >= 0 (0: off)");
  if (!(root_turn_cauchy > 0) || !(root_up_min_sd > 0) || !(root_turn_min_sd > 0))
    return fail("root_turn_cauchy, root_up_min_sd and root_turn_min_sd must be positive");
  if (!world_up.allFinite()) return fail("world_up must be finite (zero: the camera's image-up)");
  std::string why;
  if (!phase.IsValid(&why)) return fail("phase: " + why);
  return ImageTermOptions::IsValid(error);
}

double PcaTrackResult::mean_iterations() const {
  if (frames.empty()) return 0;
  double s = 0;
  for (const auto& f : frames) s += f.iterations;
  return s / static_cast<double>(frames.size());
}

double PcaTrackResult::mean_cost() const {
  if (frames.empty()) return 0;
  double s = 0;
  for (const auto& f : frames) s += f.cost;
  return s / static_cast<double>(frames.size());
}

InitialState initial_state(const MotionPca& model, const ObservationSequence& obs, const PcaTrackerOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw InvalidArgument("PCA tracking: " + why);
  obs.validate();
  if (obs.num_frames() == 0) throw InvalidArgument("PCA tracking: " + obs.source + " has no frames");
  pca::detail::require_free_root(model.skeleton(), "PCA tracking");
  Session session(model, obs, o);
  return initialise(session, o.initial_coefficients.value_or(Eigen::VectorXd::Zero(model.dims())));
}

MotionPca model_on_skeleton(const MotionPca& model, const Skeleton& skeleton) {
  return MotionPca(layout_for_skeleton(model.layout(), skeleton), model.parts());
}

namespace {
PcaTrackResult track_pca_pass(const MotionPca& model, const ObservationSequence& obs, const ImageCues& cues,
                              const PcaTrackerOptions& o, const PcaTrackProgress& progress);
}  // namespace

PcaTrackResult track_pca(const MotionPca& model, const ObservationSequence& obs, const PcaTrackerOptions& o,
                         const PcaTrackProgress& progress) {
  return track_pca(model, obs, ImageCues{}, o, progress);
}

PcaTrackResult track_pca(const MotionPca& model, const ObservationSequence& obs, std::span<const StereoSequence> stereo,
                         const PcaTrackerOptions& o, const PcaTrackProgress& progress) {
  ImageCues cues;
  cues.stereo = stereo;
  return track_pca(model, obs, cues, o, progress);
}

namespace {
PcaTrackResult track_pca_all(const MotionPca& model, const ObservationSequence& obs, const ImageCues& cues,
                             const PcaTrackerOptions& o, const PcaTrackProgress& progress) {
  for (const StereoSequence& c : cues.stereo) check_stereo_clouds(c, obs);
  if (cues.silhouettes.size() > 1 || cues.frames.size() > 1)
    throw InvalidArgument("PCA tracking: one view is tracked; found " + std::to_string(cues.silhouettes.size()) +
                          " silhouette and " + std::to_string(cues.frames.size()) + " video sequences for " + obs.source);
  if (!cues.silhouettes.empty() && cues.silhouettes.front().num_frames() > 0) check_silhouettes(cues.silhouettes.front(), obs);
  if (!cues.frames.empty() && cues.frames.front().num_frames() > 0) check_grey_frames(cues.frames.front(), obs);
  const bool auto_silhouette = priortrack::detail::silhouette_term_runs(cues.silhouettes, o) && o.automatic_silhouette_sigma();
  if (o.sigma_e != 0.0 && !auto_silhouette) {
    PcaTrackResult r = track_pca_pass(model, obs, cues, o, progress);
    r.sigma_e = o.sigma_e;
    r.silhouette_sigma_first_mm = r.silhouette_sigma_mm;
    return r;
  }
  // Automatic sigma_e (track/noise_estimate.h): a first pass from the tracks' own noise, then
  // the noise of its residuals (per frame the mean distance, Rayleigh mean sigma sqrt(pi / 2)).
  // Automatic sigma_s likewise: the first pass at silhouette_sigma_first_mm, then the RMS of its
  // silhouette residuals (silhouette_noise_mm).
  PcaTrackerOptions first = o;
  if (o.sigma_e == 0.0) {
    first.sigma_e = std::clamp(track_noise_px(obs), o.sigma_e_min, o.sigma_e_max);
    if (!(first.sigma_e > 0)) first.sigma_e = o.sigma_e_max;
  }
  const PcaTrackResult r1 = track_pca_pass(model, obs, cues, first, {});
  std::vector<double> per_frame;
  for (const PcaFrameReport& f : r1.frames)
    if (f.observed > 0 && !f.failed && std::isfinite(f.reprojection_px)) per_frame.push_back(f.reprojection_px);
  PcaTrackerOptions second = o;
  if (o.sigma_e == 0.0)
    second.sigma_e = per_frame.empty() ? first.sigma_e
                                       : std::clamp(percentile(per_frame, 0.5) / std::sqrt(M_PI / 2.0), o.sigma_e_min, o.sigma_e_max);
  if (auto_silhouette && r1.silhouette_rms_mm > 0)
    second.silhouette_sigma_mm = std::clamp(r1.silhouette_rms_mm, o.silhouette_sigma_min_mm, o.silhouette_sigma_max_mm);
  PcaTrackResult r = track_pca_pass(model, obs, cues, second, progress);
  r.sigma_e = second.sigma_e;
  r.silhouette_sigma_first_mm = r1.silhouette_sigma_mm;
  r.seconds += r1.seconds;
  return r;
}
}  // namespace

PcaTrackResult track_pca(const MotionPca& model, const ObservationSequence& obs, const ImageCues& cues,
                         const PcaTrackerOptions& o, const PcaTrackProgress& progress) {
  // A person who is not in the picture yet: track from the first frame that sees 3 of their
  // joints (the cues shortened alike); the frames before hold that frame's state.
  obs.validate();
  const int lead = priortrack::detail::leading_unobserved_frames(model.skeleton(), std::span<const ObservationSequence>(&obs, 1));
  if (lead == 0) return track_pca_all(model, obs, cues, o, progress);
  const int n = obs.num_frames();
  if (lead >= n)
    throw InvalidArgument("PCA tracking: " + (obs.source.empty() ? std::string("(in memory)") : obs.source) + ": no frame of the " +
                          std::to_string(n) + " has 3 observed joints of the model's skeleton; cannot place the body");
  const ObservationSequence later = priortrack::detail::drop_leading_frames(obs, lead);
  const priortrack::detail::LaterCues later_cues = priortrack::detail::drop_leading_frames(cues, lead);
  PcaTrackProgress shifted;
  if (progress) shifted = [&](int f, int total, const PcaFrameReport& rep) { progress(f + lead, total + lead, rep); };
  PcaTrackResult r = track_pca_all(model, later, later_cues.cues(), o, shifted);
  priortrack::detail::hold_first_row(&r.motion.frames, lead);
  priortrack::detail::hold_first_row(&r.coefficients, lead);
  if (!r.phase.empty()) r.phase.insert(r.phase.begin(), static_cast<size_t>(lead), r.phase.front());
  r.frames.insert(r.frames.begin(), static_cast<size_t>(lead), PcaFrameReport{});
  r.leading_frames = lead;
  return r;
}

namespace {
PcaTrackResult track_pca_pass(const MotionPca& model, const ObservationSequence& obs, const ImageCues& cues,
                              const PcaTrackerOptions& o, const PcaTrackProgress& progress) {
  std::string why;
  if (!o.IsValid(&why)) throw InvalidArgument("PCA tracking: " + why);
  if (!(o.sigma_e > 0)) throw InvalidArgument("PCA tracking: the pass needs sigma_e > 0");
  obs.validate();
  if (obs.num_frames() == 0) throw InvalidArgument("PCA tracking: " + obs.source + " has no frames");
  pca::detail::require_free_root(model.skeleton(), "PCA tracking");
  const int d = model.dims();
  Eigen::VectorXd x = o.initial_coefficients.value_or(Eigen::VectorXd::Zero(d));
  if (x.size() != d)
    throw InvalidArgument("PCA tracking: initial coefficients have " + std::to_string(x.size()) + " entries, expected " +
                          std::to_string(d));
  const auto t0 = Clock::now();
  Session session(model, obs, o, cues);
  const int T = session.num_frames();
  PcaTrackResult result;
  result.initial_phase = initialise(session, x).phase;
  result.init_seconds = since(t0);
  result.coefficients.resize(T, d);
  result.frames.resize(static_cast<size_t>(T));
  const Eigen::VectorXd lambda = model.retained_eigenvalues();
  std::optional<Eigen::VectorXd> previous_x;

  for (int t = 0; t < T; ++t) {
    const auto tf = Clock::now();
    const int end = std::min(T, t + o.window);
    if (t > 0 && end == t + o.window) extrapolate(session, end - 1, result.initial_phase);  // the new last frame
    std::vector<FrameVars> backup;
    for (int j = t; j < end; ++j) backup.push_back(session.vars(j));
    const Eigen::VectorXd x_backup = x;

    ceres::Problem problem;
    Session::ProblemParts parts;
    int terms = 0;
    session.match_flow(t, x);  // frame t - 1 is final
    std::vector<ceres::ResidualBlockId> joint_blocks;
    ceres::ResidualBlockId silhouette_block = nullptr, flow_block = nullptr;
    for (int j = t; j < end; ++j) {
      FrameVars& v = session.vars(j);
      terms += session.add_observations(&problem, &parts, j, x.data(), &v.mu, v.z, v.phi, &v.Q, j == t ? &joint_blocks : nullptr);
      const int points = session.add_stereo(&problem, &parts, j, x.data(), &v.mu, v.z, v.phi, &v.Q);
      if (j == t) result.frames[static_cast<size_t>(t)].stereo_points = points;
      terms += points;
      const ceres::ResidualBlockId sil = session.add_silhouette(&problem, &parts, j, x.data(), &v.mu, v.z, v.phi, &v.Q);
      if (sil) ++terms;
      if (j == t) {
        silhouette_block = sil;
        int flow_points = 0;
        flow_block = session.add_flow(&problem, &parts, j, x.data(), &v.mu, v.z, v.phi, &v.Q, &flow_points);
        result.frames[static_cast<size_t>(t)].flow_points = flow_points;
        terms += flow_points;
      }
    }
    PcaFrameReport& report = result.frames[static_cast<size_t>(t)];
    report.observed = static_cast<int>(session.frame(t).joints.size());
    if (terms > 0) {
      for (int j = std::max(t, 2); j < end; ++j) session.add_smoothness(&problem, j);
      for (int j = t; j < end; ++j) session.add_root_terms(&problem, j, x);
      for (int j = std::max(t, 1); j < end; ++j)
        session.add_phase_rate(&problem, j, result.initial_phase[static_cast<size_t>(j)] - result.initial_phase[static_cast<size_t>(j - 1)]);
      for (int j = std::max(0, t - 2); j < t; ++j) {
        FrameVars& v = session.vars(j);
        for (double* block : {&v.mu, v.z, v.phi})
          if (problem.HasParameterBlock(block)) problem.SetParameterBlockConstant(block);
      }
      if (previous_x && !o.fix_coefficients)
        problem.AddResidualBlock(new detail::CoefficientCost(*previous_x, lambda, o.sigma_x), nullptr, x.data());
      if (o.prior_sigma > 0 && !o.fix_coefficients)
        problem.AddResidualBlock(new detail::CoefficientCost(Eigen::VectorXd::Zero(d), lambda, o.prior_sigma), nullptr, x.data());
      if (o.fix_coefficients) problem.SetParameterBlockConstant(x.data());
      ceres::Solver::Summary summary;
      ceres::Solve(solver_options(o.max_iterations, false), &problem, &summary);
      bool ok = summary.termination_type != ceres::FAILURE && std::isfinite(summary.final_cost) && x.allFinite();
      for (int j = t; j < end && ok; ++j) ok = finite(session.vars(j));
      report.iterations = static_cast<int>(summary.iterations.size()) - 1;
      if (ok) {
        report.cost = summary.final_cost;
        auto block_cost = [&](ceres::ResidualBlockId id) {
          double c = 0;
          return id && problem.EvaluateResidualBlock(id, true, &c, nullptr, nullptr) ? c : 0.0;
        };
        for (ceres::ResidualBlockId id : joint_blocks) report.joint_cost += block_cost(id);
        report.silhouette_cost = block_cost(silhouette_block);
        report.flow_cost = block_cost(flow_block);
        for (int j = t; j < end; ++j) recentre(session.vars(j));
      } else {
        report.failed = true;
        report.message = summary.message;
        for (int j = t; j < end; ++j) session.vars(j) = backup[static_cast<size_t>(j - t)];
        x = x_backup;
        ++result.failed_frames;
      }
    }
    previous_x = x;
    result.coefficients.row(t) = x.transpose();
    report.reprojection_px = session.reprojection(t, x);
    report.seconds = since(tf);
    if (progress) progress(t, T, report);
  }
  result.phase.resize(static_cast<size_t>(T));
  for (int t = 0; t < T; ++t) result.phase[static_cast<size_t>(t)] = session.vars(t).mu;
  result.motion = session.motion(result.coefficients);
  result.root_up_term = session.root_up_term();
  result.root_turn_term = session.root_turn_term();
  std::vector<double> gaps;
  for (int t = 0; t < T; ++t) {
    const std::vector<double> e = session.silhouette_gaps(t, result.coefficients.row(t).transpose());
    gaps.insert(gaps.end(), e.begin(), e.end());
  }
  result.silhouette_rms_mm = silhouette_noise_mm(gaps);
  result.silhouette_sigma_mm = gaps.empty() ? 0.0 : o.silhouette_sigma_of_pass();
  result.seconds = since(t0);
  return result;
}
}  // namespace

SequenceFit fit_sequence(const MotionPca& model, const ObservationSequence& obs, const PcaTrackerOptions& options,
                         int max_iterations) {
  const auto t0 = Clock::now();
  SequenceFit fit;
  PcaTrackerOptions step1 = options;
  step1.fix_coefficients = true;
  fit.mean_track = track_pca(model, obs, step1);

  // Step 2: one problem over all frames, a single x.
  const int d = model.dims();
  Session session(model, obs, options);
  const int T = session.num_frames();
  for (int t = 0; t < T; ++t) {
    FrameVars& v = session.vars(t);
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    pca::detail::root_of_dofs(fit.mean_track.motion.skeleton, fit.mean_track.motion.frame(t), &R, &p);
    v.mu = fit.mean_track.phase[static_cast<size_t>(t)];
    v.Q = R;
    for (int i = 0; i < 3; ++i) v.z[i] = p[i];
  }
  Eigen::VectorXd x = options.initial_coefficients.value_or(Eigen::VectorXd::Zero(d));
  ceres::Problem problem;
  Session::ProblemParts parts;
  int terms = 0;
  for (int t = 0; t < T; ++t) {
    FrameVars& v = session.vars(t);
    terms += session.add_observations(&problem, &parts, t, x.data(), &v.mu, v.z, v.phi, &v.Q);
  }
  for (int t = 2; t < T; ++t) session.add_smoothness(&problem, t);
  for (int t = 1; t < T; ++t)
    session.add_phase_rate(&problem, t, fit.mean_track.initial_phase[static_cast<size_t>(t)] - fit.mean_track.initial_phase[static_cast<size_t>(t - 1)]);
  if (options.prior_sigma > 0)
    problem.AddResidualBlock(new detail::CoefficientCost(Eigen::VectorXd::Zero(d), model.retained_eigenvalues(), options.prior_sigma),
                             nullptr, x.data());
  ceres::Solver::Summary summary;
  if (terms > 0) {
    ceres::Solve(solver_options(max_iterations, true), &problem, &summary);
    fit.iterations = static_cast<int>(summary.iterations.size()) - 1;
    fit.cost = summary.final_cost;
  }
  bool ok = x.allFinite() && std::isfinite(fit.cost);
  for (int t = 0; t < T && ok; ++t) ok = finite(session.vars(t));
  if (!ok) {
    fit.coefficients = Eigen::VectorXd::Zero(d);
    fit.track = fit.mean_track;
    fit.track.failed_frames = T;
    fit.seconds = since(t0);
    return fit;
  }
  for (int t = 0; t < T; ++t) recentre(session.vars(t));
  fit.coefficients = x;
  fit.track.coefficients = x.transpose().replicate(T, 1);
  fit.track.phase.resize(static_cast<size_t>(T));
  fit.track.frames.resize(static_cast<size_t>(T));
  for (int t = 0; t < T; ++t) {
    fit.track.phase[static_cast<size_t>(t)] = session.vars(t).mu;
    fit.track.frames[static_cast<size_t>(t)].observed = static_cast<int>(session.frame(t).joints.size());
    fit.track.frames[static_cast<size_t>(t)].reprojection_px = session.reprojection(t, x);
  }
  fit.track.initial_phase = fit.mean_track.phase;
  fit.track.motion = session.motion(fit.track.coefficients);
  fit.seconds = since(t0);
  fit.track.seconds = fit.seconds;
  return fit;
}

std::string pca_track_report_json(const PcaTrackResult& r, const PcaTrackerOptions& o) {
  nlohmann::json j;
  j["model_type"] = kPcaModelType;
  j["window"] = o.window;
  j["sigma_e"] = r.sigma_e;
  j["sigma_e_automatic"] = o.sigma_e == 0.0;
  priortrack::detail::write_silhouette_sigma(&j, r.silhouette_sigma_mm, r.silhouette_sigma_first_mm, o.automatic_silhouette_sigma(),
                                             r.silhouette_rms_mm);
  j["frames"] = r.frames.size();
  j["fps"] = r.fps();
  j["seconds"] = r.seconds;
  j["init_seconds"] = r.init_seconds;
  j["seconds_per_frame"] = r.seconds_per_frame();
  j["iterations_per_frame"] = r.mean_iterations();
  j["cost_per_frame"] = r.mean_cost();
  j["failed_frames"] = r.failed_frames;
  j["leading_unobserved_frames"] = r.leading_frames;
  j["root_up_term"] = r.root_up_term;
  j["root_turn_term"] = r.root_turn_term;
  nlohmann::json it = nlohmann::json::array(), cost = nlohmann::json::array(), sec = nlohmann::json::array(),
                 re = nlohmann::json::array(), coeff = nlohmann::json::array(), joint = nlohmann::json::array(),
                 sil = nlohmann::json::array(), flow = nlohmann::json::array(), flow_points = nlohmann::json::array(),
                 stereo_points = nlohmann::json::array();
  double joint_total = 0, sil_total = 0, flow_total = 0;
  for (const auto& f : r.frames) {
    it.push_back(f.iterations);
    cost.push_back(f.cost);
    sec.push_back(f.seconds);
    joint.push_back(f.joint_cost);
    sil.push_back(f.silhouette_cost);
    flow.push_back(f.flow_cost);
    flow_points.push_back(f.flow_points);
    stereo_points.push_back(f.stereo_points);
    joint_total += f.joint_cost, sil_total += f.silhouette_cost, flow_total += f.flow_cost;
    re.push_back(std::isfinite(f.reprojection_px) ? nlohmann::json(f.reprojection_px) : nlohmann::json(nullptr));
  }
  for (Eigen::Index t = 0; t < r.coefficients.rows(); ++t) {
    std::vector<double> row(static_cast<size_t>(r.coefficients.cols()));
    for (Eigen::Index i = 0; i < r.coefficients.cols(); ++i) row[static_cast<size_t>(i)] = r.coefficients(t, i);
    coeff.push_back(row);
  }
  j["iterations"] = it;
  j["cost"] = cost;
  j["frame_seconds"] = sec;
  j["phase"] = r.phase;
  j["reprojection_px"] = re;
  const double n = r.frames.empty() ? 1.0 : static_cast<double>(r.frames.size());
  j["cost_terms_per_frame"] = {{"joints", joint_total / n}, {"silhouette", sil_total / n}, {"flow", flow_total / n}};
  j["joint_cost"] = joint;
  j["silhouette_cost"] = sil;
  j["flow_cost"] = flow;
  j["flow_points"] = flow_points;
  j["stereo_points"] = stereo_points;
  j["coefficients"] = coeff;
  return j.dump(1);
}

}  // namespace priortrack::pca
