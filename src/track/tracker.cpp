#include "priortrack/track/tracker.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <numeric>
#include <span>

#include "priortrack/body/joint_sets.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "priortrack/io/convert.h"
#include "priortrack/motion/resample.h"
#include "priortrack/track/body_model.h"
#include "priortrack/track/dynamics_window_cost.h"
#include "priortrack/track/flow_cost.h"
#include "priortrack/track/joint_limit_cost.h"
#include "priortrack/track/joint_observation_cost.h"
#include "priortrack/track/latent_term_cost.h"
#include "priortrack/track/orientation_smoothness_cost.h"
#include "priortrack/track/root_direction_cost.h"
#include "priortrack/track/pose_prior_cost.h"
#include "priortrack/track/pose_pieces.h"
#include "priortrack/track/second_difference_cost.h"
#include "priortrack/track/silhouette_cost.h"
#include "priortrack/track/stereo_cost.h"
#include "priortrack/track/flow_matching.h"
#include "image_terms.h"
#include <random>
#include "tracker_init.h"
#include "tracker_state.h"
#include "views.h"
#include "proportion_fit.h"
#include "priortrack/track/noise_estimate.h"

namespace priortrack {

namespace {

/// Which root terms (track/root_direction_cost.h) a run of `prior` on `views` views has: the
/// engine builds exactly these, and the report says so.
struct RootTerms {
  bool velocity = false, up = false, turn = false;
};
RootTerms root_terms(const TrackingPrior& prior, const TrackerOptions& o, size_t views) {
  RootTerms t;
  t.velocity = o.root_velocity_weight > 0 && prior.root_velocity && prior.root_velocity->directed();
  t.up = o.root_up_weight_for(views) > 0 && prior.root_up && prior.root_up->directed();
  t.turn = o.root_turn_weight_for(views) > 0 && prior.root_turn.has_value();
  return t;
}

}  // namespace

bool TrackerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(sigma_e >= 0) || !std::isfinite(sigma_e)) return fail("sigma_e must be positive (px), or 0 for automatic");
  if (!(sigma_e_min > 0) || !(sigma_e_max >= sigma_e_min) || !std::isfinite(sigma_e_max))
    return fail("sigma_e_min and sigma_e_max must satisfy 0 < min <= max");
  for (size_t v = 0; v < sigma_e_per_view.size(); ++v)
    if (!(sigma_e_per_view[v] > 0) || !std::isfinite(sigma_e_per_view[v]))
      return fail("sigma_e_per_view[" + std::to_string(v) + "] must be positive (px), found " +
                  std::to_string(sigma_e_per_view[v]));
  if (!(proportion_sigma_scale > 0) || !(proportion_sigma_segment > 0))
    return fail("proportion prior sds must be positive");
  if (proportion_frames < 1) return fail("proportion_frames must be >= 1");
  if (keypoint_offsets < -1 || keypoint_offsets > 1) return fail("keypoint_offsets must be -1 (auto), 0 or 1");
  if (!(keypoint_offset_sigma_mm > 0)) return fail("keypoint_offset_sigma_mm must be positive");
  if (!(root_velocity_weight >= 0) || !std::isfinite(root_velocity_weight)) return fail("root_velocity_weight must be >= 0");
  if (!(root_up_weight >= 0 || root_up_weight == -1.0) || !std::isfinite(root_up_weight))
    return fail("root_up_weight must be >= 0 (0: off) or -1 (automatic)");
  if (!(root_velocity_cauchy > 0) || !std::isfinite(root_velocity_cauchy)) return fail("root_velocity_cauchy must be positive");
  if (!(root_velocity_min_sd > 0) || !std::isfinite(root_velocity_min_sd)) return fail("root_velocity_min_sd must be positive (mm per frame)");
  if (!(root_up_min_sd > 0) || !std::isfinite(root_up_min_sd)) return fail("root_up_min_sd must be positive");
  if (!(root_up_retry_ratio >= 0) || !std::isfinite(root_up_retry_ratio)) return fail("root_up_retry_ratio must be >= 0 (0: never)");
  if (!(root_turn_weight >= 0 || root_turn_weight == -1.0) || !std::isfinite(root_turn_weight))
    return fail("root_turn_weight must be >= 0 (0: off) or -1 (automatic)");
  if (!(root_turn_min_sd > 0) || !std::isfinite(root_turn_min_sd)) return fail("root_turn_min_sd must be positive");
  if (!(root_turn_cauchy > 0) || !std::isfinite(root_turn_cauchy)) return fail("root_turn_cauchy must be positive");
  if (!world_up.allFinite()) return fail("world_up must be finite (zero: automatic)");
  if (!(robust_prior_scale >= 0 || robust_prior_scale == -1.0) || !std::isfinite(robust_prior_scale))
    return fail("robust_prior_scale must be >= 0 (0: off) or -1 (automatic), found " + std::to_string(robust_prior_scale));
  if (!(focal_sigma_log > 0) || !std::isfinite(focal_sigma_log))
    return fail("focal_sigma_log must be positive and finite, found " + std::to_string(focal_sigma_log));
  if (window < 1 || window > 50) return fail("window must be 1..50 frames");
  if (!(dynamics_lambda > 0)) return fail("dynamics_lambda must be positive");
  if (!(dynamics_step_ratio >= 0)) return fail("dynamics_step_ratio must be >= 0");
  if (!(sigma_z > 0) || !(sigma_o > 0) || !(sigma_y > 0)) return fail("smoothness sigmas must be positive");
  if (alternations < 0 || alternations > 20) return fail("alternations must be 0..20");
  if (max_solver_iterations < 1) return fail("max_solver_iterations must be >= 1");
  if (!(joint_limit_sigma >= 0) || !std::isfinite(joint_limit_sigma)) return fail("joint_limit_sigma must be >= 0 (0: hard bounds)");
  if (frame_step < 0) return fail("frame_step must be >= 0 (0: automatic)");
  if (robust_scale_px < 0) return fail("robust_scale_px must be >= 0");
  if (init_candidates < 1) return fail("init_candidates must be >= 1");
  return ImageTermOptions::IsValid(error);
}

double TrackResult::mean_iterations() const {
  double sum = 0;
  int n = 0;
  for (const auto& f : frames)
    if (f.tracked) {
      sum += f.iterations;
      ++n;
    }
  return n ? sum / n : 0.0;
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
double mean_of(const std::vector<double>& x) {
  return x.empty() ? 0.0 : std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}

using detail::all_state_finite;
using detail::FrameObservations;
using detail::FrameVars;
using detail::recentre;

class Engine {
 public:
  /// `views`: one observation sequence per camera (at least one), same frames and rate.
  Engine(const TrackingPrior& prior, std::span<const ObservationSequence> views, const TrackerOptions& options,
         const ImageCues& cues = {})
      : prior_(prior),
        views_(views),
        silhouettes_(cues.silhouettes),
        stereo_(cues.stereo),
        frames_(cues.frames),
        obs_(views.front()),
        opt_(options),
        mean_pose_(options.mode == TrackMode::MeanPose),
        body_(*prior.layout, prior.template_dofs, views.front().camera, mean_pose_ ? &*prior.pose : nullptr),
        D_(prior.pose_dim()),
        d_(prior.latent_dim()) {
    if (mean_pose_ && prior.kind == PriorKind::None)
      throw InvalidArgument("track: mean-pose mode needs a GP prior (y = mu_Y(x)); the 'none' prior has none");
    for (size_t v = 0; v < views_.size(); ++v) sigma_view_.push_back(opt_.sigma_e_of_view(v));
    map_observations();
    step_ = opt_.frame_step > 0 ? opt_.frame_step
                                : (prior_.fps > 0 ? std::max(1, static_cast<int>(std::lround(obs_.fps / prior_.fps))) : 1);
    for (int f = 0; f < obs_.num_frames(); f += step_) tracked_.push_back(f);
    model_frames_per_step_ = prior_.fps > 0 && obs_.fps > 0 ? step_ * prior_.fps / obs_.fps : 1.0;
    const RootTerms terms = root_terms(prior_, opt_, views_.size());
    if (terms.velocity) root_velocity_ = costs::RootDirectionModel::from(*prior_.root_velocity, opt_.root_velocity_min_sd);
    if (terms.turn) root_turn_ = costs::RootTurnModel::from(*prior_.root_turn, opt_.root_turn_min_sd);
    if (terms.up) {
      root_up_ = costs::RootDirectionModel::from(*prior_.root_up, opt_.root_up_min_sd);
      world_up_ = detail::world_up(opt_.world_up, views_);
    }
    if (opt_.pool_observations && step_ > 1) pool_observations();
    vars_.resize(tracked_.size());
    prepare_silhouettes();
    prepare_stereo();
    prepare_flow();
    // One block per joint of y (pose_pieces.h) where every window term allows it: not with the
    // volume image terms, which read the whole pose.
    if (opt_.pose_pieces && !mean_pose_ && samples_.empty() && stereo_order_.empty() && flow_.empty() &&
        costs::sparse_cholesky_library())
      pieces_ = costs::PosePieces::from_layout(*prior_.layout);
    for (auto& v : vars_) {
      v.y = Eigen::VectorXd::Zero(D_);
      v.x = Eigen::VectorXd::Zero(d_);
    }
    if (prior_.pose) pose_ws_ = std::make_unique<gp::PosePrior::Workspace>(*prior_.pose);
    lambda_ = opt_.dynamics_lambda;
    if (prior_.dynamics && opt_.dynamics_step_ratio > 0) {
      const Eigen::MatrixXd steps = prior_.dynamics->outputs() - prior_.dynamics->inputs();
      std::vector<double> norms(static_cast<size_t>(steps.rows()));
      for (Eigen::Index i = 0; i < steps.rows(); ++i) norms[static_cast<size_t>(i)] = steps.row(i).norm();
      std::nth_element(norms.begin(), norms.begin() + static_cast<long>(norms.size() / 2), norms.end());
      const double step = norms[norms.size() / 2];
      const double allowed = opt_.dynamics_step_ratio * step;
      if (allowed > 0) lambda_ = std::min(lambda_, prior_.dynamics->kernel().noise_variance() / (allowed * allowed));
    }
    if (prior_.dynamics) dyn_ws_ = std::make_unique<gp::DynamicsPrior::Workspace>(*prior_.dynamics);
    // Joint limits of the reduced entries that are native angles (the `none` prior's Euler layout).
    lower_.assign(static_cast<size_t>(D_), -std::numeric_limits<double>::infinity());
    upper_.assign(static_cast<size_t>(D_), std::numeric_limits<double>::infinity());
    if (opt_.joint_limits && prior_.kind == PriorKind::None) {
      const auto limits = prior_.skeleton().dof_limits();
      for (int i = 0; i < D_; ++i) {
        const PoseEntry& e = prior_.layout->entry(i);
        if (e.dof >= 0 && e.kind == EntryKind::Rotation) {
          lower_[static_cast<size_t>(i)] = limits[static_cast<size_t>(e.dof)].lower;
          upper_[static_cast<size_t>(i)] = limits[static_cast<size_t>(e.dof)].upper;
        }
      }
    }
  }

  /// The first window's states for run(), instead of the automatic initialisation: another
  /// pass's over the same frames (latents, poses and global poses kept as they are). `states`
  /// must outlive run().
  void start_from(const std::vector<FrameVars>& states) { start_ = &states; }

  TrackResult run(const TrackProgress& progress) {
    const auto t0 = Clock::now();
    TrackResult result;
    result.frame_step = step_;
    result.frames.assign(static_cast<size_t>(obs_.num_frames()), FrameReport{});
    const int S = static_cast<int>(tracked_.size());
    const int W = std::min(opt_.window, S);
    initialise_first_window(W);
    result.init_seconds = seconds_since(t0);
    for (int s = 0; s < S; ++s) {
      const auto tf = Clock::now();
      const int end = std::min(s + W, S);
      for (int j = s; j < end; ++j)
        if (!vars_[static_cast<size_t>(j)].initialized) predict(j);
      FrameReport& rep = result.frames[static_cast<size_t>(tracked_[static_cast<size_t>(s)])];
      solve_window(s, end, &rep);
      rep.seconds = seconds_since(tf);
      rep.observed = obs_of(s).size();
      rep.reprojection_px = reprojection(s);
      if (progress) progress(tracked_[static_cast<size_t>(s)], obs_.num_frames(), rep);
    }
    result.motion = build_motion(&result);
    if (d_ > 0) {
      result.latent.resize(obs_.num_frames(), d_);
      for (int f = 0; f < obs_.num_frames(); ++f) {
        const double pos = std::min(static_cast<double>(f) / step_, static_cast<double>(S - 1));
        const int a = static_cast<int>(std::floor(pos)), b = std::min(a + 1, S - 1);
        const double w = pos - a;
        result.latent.row(f) = ((1 - w) * vars_[static_cast<size_t>(a)].x + w * vars_[static_cast<size_t>(b)].x).transpose();
      }
    }
    for (const auto& r : result.frames) result.failed_frames += r.failed;
    result.seconds = seconds_since(t0);
    return result;
  }

  // ---- what the calibration steps read after run() ----------------------------------------------
  const std::vector<FrameVars>& states() const { return vars_; }
  std::vector<const FrameObservations*> tracked_observations() const {
    std::vector<const FrameObservations*> out;
    for (size_t s = 0; s < tracked_.size(); ++s) out.push_back(&obs_of(static_cast<int>(s)));
    return out;
  }
  const costs::BodyModel& body() const { return body_; }
  /// Per skeleton joint: observed in some frame of some view.
  std::vector<char> seen_joints() const {
    std::vector<char> seen(static_cast<size_t>(prior_.skeleton().num_joints()), 0);
    for (const FrameObservations& fo : all_frame_obs_)
      for (int j : fo.joints) seen[static_cast<size_t>(j)] = 1;
    return seen;
  }
  /// Joints (not the root) of the observed keypoints where detectors and mocap skeletons
  /// disagree across the bone, not along it: the hips, shoulders, neck, head and chest. The
  /// limbs' keypoints (knees, elbows, ankles, wrists, feet) are left out: their placement along
  /// the limb is the segment's length, and across it a correction trades against the joint
  /// angles and their limits (measured: with them, a synthetic walk's ankles drifted 35 mm).
  std::vector<int> observed_keypoint_joints() const {
    const Skeleton& skeleton = prior_.skeleton();
    const std::vector<char> seen = seen_joints();
    std::vector<int> out;
    for (size_t j = 1; j < seen.size(); ++j) {
      if (!seen[j]) continue;
      const auto k = keypoint_of_joint(skeleton, static_cast<int>(j));
      if (k && (*k == Keypoint::LeftHip || *k == Keypoint::RightHip || *k == Keypoint::LeftShoulder ||
                *k == Keypoint::RightShoulder || *k == Keypoint::Neck || *k == Keypoint::Head || *k == Keypoint::Chest))
        out.push_back(static_cast<int>(j));
    }
    return out;
  }
  /// Whether the views see the torso's four corners (both hips and both shoulders). Without
  /// them the offsets of the chest, head and one shoulder trade against the torso's length and
  /// the global scale: on a synthetic two-view walk with the nine thesis points, whose keypoints
  /// are the skeleton's own joints, the batch moved the chest keypoint 33 mm down the spine and
  /// grew the body 4.4 % (root-aligned error 17.6 -> 28.9 mm); with every joint seen the offsets
  /// stayed harmless (7.8 -> 7.7 mm).
  bool observes_torso_corners() const {
    const Skeleton& skeleton = prior_.skeleton();
    const std::vector<char> seen = seen_joints();
    const SkeletonKeypoints k = resolve_keypoints(skeleton);
    for (Keypoint corner : {Keypoint::LeftHip, Keypoint::RightHip, Keypoint::LeftShoulder, Keypoint::RightShoulder}) {
      const int j = k[corner];
      if (j < 0 || !seen[static_cast<size_t>(j)]) return false;
    }
    return true;
  }
  /// Mean of y_t - mu_Y(x_t) over the tracked frames with observations (Full mode, GP priors):
  /// how the person's poses differ from the prior's manifold on average; empty otherwise.
  Eigen::VectorXd mean_pose_offset() {
    if (mean_pose_ || !prior_.pose) return {};
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(D_), mu(D_);
    int n = 0;
    for (size_t s = 0; s < tracked_.size(); ++s) {
      if (obs_of(static_cast<int>(s)).size() == 0) continue;
      prior_.pose->mean(vars_[s].x, *pose_ws_, mu);
      const Eigen::VectorXd r = vars_[s].y - mu;
      if (!r.allFinite()) continue;
      sum += r;
      ++n;
    }
    if (n == 0) return {};
    return sum / n;
  }
  const std::vector<double>& lower_bounds() const { return lower_; }
  const std::vector<double>& upper_bounds() const { return upper_; }
  /// The silhouette term's e (mm, before the loss: track/silhouette_cost.h) of every sample of
  /// every tracked frame and view at the current estimates; empty without silhouettes.
  std::vector<double> silhouette_gaps() {
    std::vector<double> out;
    if (samples_.empty()) return out;
    for (size_t s = 0; s < tracked_.size() && s < samples_.size(); ++s) {
      FrameVars& v = vars_[s];
      costs::FrameKinematics kin(body_, volume_joints_, &v.Q);
      for (size_t view = 0; view < samples_[s].size(); ++view) {
        const SilhouetteSamples& ps = samples_[s][view];
        if (ps.foreground.empty()) continue;
        const costs::SilhouetteCost cost(&kin, &volume_, &views_[view].camera, ps.foreground, ps.background,
                                         detail::silhouette_cost_options(opt_));
        const std::vector<double> e = cost.gaps(v.z, v.phi, mean_pose_ ? v.x.data() : v.y.data());
        out.insert(out.end(), e.begin(), e.end());
      }
    }
    return out;
  }
  /// Per view: the 2D distance of every observed joint of every tracked frame from its
  /// projection, times sqrt(confidence) (the noise model is sigma_v / sqrt(c) per coordinate).
  std::vector<std::vector<double>> normalised_residuals_per_view() {
    std::vector<std::vector<double>> out(views_.size());
    for (size_t s = 0; s < tracked_.size(); ++s) {
      const FrameObservations& fo = obs_of(static_cast<int>(s));
      if (fo.size() == 0) continue;
      FrameVars& v = vars_[s];
      costs::FrameKinematics kin(body_, fo.joints, &v.Q);
      const Eigen::VectorXd block = mean_pose_ ? v.x : v.y;
      if (!kin.update(v.z, v.phi, block.data(), false)) continue;
      for (int k = 0; k < fo.size(); ++k) {
        const double r = (camera_of(fo, k).project(kin.positions().col(k)) - fo.m[static_cast<size_t>(k)]).norm();
        if (std::isfinite(r)) out[static_cast<size_t>(fo.view_of(k))].push_back(r * std::sqrt(fo.confidence[static_cast<size_t>(k)]));
      }
    }
    return out;
  }

 private:
  // ---- observations -------------------------------------------------------------------------
  const PinholeCamera& camera_of(const FrameObservations& fo, int k) const {
    return fo.camera_or(k, *body_.camera);
  }

  void map_observations() {
    const SkeletonKeypoints kp = resolve_keypoints(prior_.skeleton());
    int matched = 0;
    column_joint_.assign(views_.size(), {});
    for (size_t v = 0; v < views_.size(); ++v) {
      const auto keys = views_[v].keypoints();
      std::vector<int>& joint_of_column = column_joint_[v];
      joint_of_column.assign(keys.size(), -1);
      for (size_t c = 0; c < keys.size(); ++c) {
        if (keys[c] && kp.has(*keys[c])) {
          joint_of_column[c] = kp[*keys[c]];
          ++matched;
        }
      }
    }
    if (matched == 0)
      throw InvalidArgument("track: none of the observed joints (" + obs_.joint_set + " set) exists in skeleton '" +
                            prior_.skeleton().name + "'");
    all_frame_obs_.resize(static_cast<size_t>(obs_.num_frames()));
    for (int f = 0; f < obs_.num_frames(); ++f) {
      FrameObservations& fo = all_frame_obs_[static_cast<size_t>(f)];
      for (size_t v = 0; v < views_.size(); ++v) {
        const ObservationSequence& o = views_[v];
        for (size_t c = 0; c < column_joint_[v].size(); ++c) {
          if (column_joint_[v][c] < 0 || !o.observed(f, static_cast<int>(c))) continue;
          fo.joints.push_back(column_joint_[v][c]);
          fo.m.emplace_back(o.u(f, static_cast<int>(c)), o.v(f, static_cast<int>(c)));
          fo.confidence.push_back(o.confidence(f, static_cast<int>(c)));
          fo.camera.push_back(&o.camera);
          fo.view.push_back(static_cast<int>(v));
        }
      }
    }
  }

  /// Observations faster than the prior: every tracked frame f uses the observations of frames
  /// f - step .. f + step, not f's alone. Per joint, a quadratic in time is fitted to the observed
  /// samples (weighted by confidence) and its value at f replaces the measurement; the
  /// confidence is the mean confidence of the samples. Needs at least 3 samples with one on
  /// each side of f, else f's own measurement is kept. For 2k + 1 samples of white noise the
  /// centre value of the quadratic has variance 3(3k^2 + 3k - 1) / ((2k + 3)(2k + 1)(2k - 1))
  /// sigma^2 (Savitzky–Golay): 0.26 sigma^2 for k = 4.
  void pool_observations() {
    const int h = step_;
    for (int f : tracked_) {
      FrameObservations pooled;
      for (size_t view = 0; view < views_.size(); ++view) {
        const ObservationSequence& o = views_[view];
        for (size_t c = 0; c < column_joint_[view].size(); ++c) {
        if (column_joint_[view][c] < 0) continue;
        const int col = static_cast<int>(c);
        Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
        Eigen::Matrix<double, 3, 2> b = Eigen::Matrix<double, 3, 2>::Zero();
        int n = 0, before = 0, after = 0;
        double conf = 0;
        for (int t = -h; t <= h; ++t) {
          const int g = f + t;
          if (g < 0 || g >= o.num_frames() || !o.observed(g, col)) continue;
          const double w = o.confidence(g, col);
          const Eigen::Vector3d phi(1.0, t, static_cast<double>(t) * t);
          A += w * phi * phi.transpose();
          b.col(0) += w * phi * o.u(g, col);
          b.col(1) += w * phi * o.v(g, col);
          conf += w;
          ++n;
          before += t < 0;
          after += t > 0;
        }
        Eigen::Vector2d m;
        double c_out = 0;
        const Eigen::LDLT<Eigen::Matrix3d> ldlt(A);
        if (n >= 3 && before > 0 && after > 0 && ldlt.info() == Eigen::Success && ldlt.isPositive() &&
            std::abs(ldlt.vectorD().minCoeff()) > 1e-9 * std::max(1.0, A.norm())) {
          const Eigen::Matrix<double, 3, 2> coef = ldlt.solve(b);
          m = coef.row(0).transpose();
          c_out = conf / n;
        } else if (o.observed(f, col)) {
          m = Eigen::Vector2d(o.u(f, col), o.v(f, col));
          c_out = o.confidence(f, col);
        } else {
          continue;
        }
        if (!m.allFinite()) continue;
        pooled.joints.push_back(column_joint_[view][c]);
        pooled.m.push_back(m);
        pooled.confidence.push_back(std::clamp(c_out, 0.0, 1.0));
        pooled.camera.push_back(&o.camera);
        pooled.view.push_back(static_cast<int>(view));
        }
      }
      all_frame_obs_[static_cast<size_t>(f)] = std::move(pooled);
    }
  }

  const FrameObservations& obs_of(int s) const { return all_frame_obs_[static_cast<size_t>(tracked_[static_cast<size_t>(s)])]; }

  // ---- state helpers --------------------------------------------------------------------------
  Eigen::VectorXd pose_of(const FrameVars& v) {
    if (!mean_pose_) return v.y;
    Eigen::VectorXd y(D_);
    prior_.pose->mean(v.x, *pose_ws_, y);
    return y;
  }

  void clamp_to_limits(Eigen::VectorXd& y) const {
    for (int i = 0; i < D_; ++i) y[i] = std::clamp(y[i], lower_[static_cast<size_t>(i)], upper_[static_cast<size_t>(i)]);
  }

  /// Mean prediction of a new frame from the two before it (Algorithm 1).
  void predict(int s) {
    FrameVars& v = vars_[static_cast<size_t>(s)];
    const FrameVars& a = vars_[static_cast<size_t>(s - 1)];
    const FrameVars* b = s >= 2 ? &vars_[static_cast<size_t>(s - 2)] : nullptr;
    for (int i = 0; i < 3; ++i) v.z[i] = b ? 2 * a.z[i] - b->z[i] : a.z[i];
    // Without observations the orientation is held (see OrientationSmoothnessFunctor).
    v.Q = b && obs_of(s).size() > 0 ? Eigen::Matrix3d(a.Q * b->Q.transpose() * a.Q) : a.Q;
    v.phi[0] = v.phi[1] = v.phi[2] = 0;
    recentre(v);
    switch (prior_.kind) {
      case PriorKind::Gpdm: {
        Eigen::VectorXd next(d_);
        prior_.dynamics->mean(a.x, *dyn_ws_, next);
        v.x = next;
        prior_.pose->mean(v.x, *pose_ws_, v.y);
        break;
      }
      case PriorKind::Sgplvm: {
        const Eigen::VectorXd ya = pose_of(a);
        const Eigen::VectorXd y_hat = b ? Eigen::VectorXd(2 * ya - pose_of(*b)) : ya;
        v.x = prior_.pose->fit_latent(y_hat, a.x).x;  // ch. 5.2.3: x = arg min L(x, y_hat)
        v.y = mean_pose_ ? pose_of(v) : y_hat;
        break;
      }
      case PriorKind::None:
        v.y = b ? Eigen::VectorXd(2 * a.y - b->y) : a.y;
        clamp_to_limits(v.y);
        break;
    }
    if (!all_state_finite(v)) {
      v = a;  // never propagate NaN: hold the previous frame
    }
    v.initialized = true;
  }

  /// y as one block, or one block per joint (pose_pieces.h).
  std::vector<std::pair<double*, int>> pose_blocks(FrameVars& v) const {
    return costs::pose_blocks(pieces_ ? &*pieces_ : nullptr, v.y);
  }

  // ---- initialisation: tracker_init.h ---------------------------------------------------------
  void initialise_first_window(int W) {
    if (start_ && start_->size() == vars_.size() &&
        std::all_of(start_->begin(), start_->begin() + W, [](const FrameVars& v) { return v.initialized; })) {
      std::copy(start_->begin(), start_->begin() + W, vars_.begin());
      return;
    }
    detail::InitProblem problem{&prior_, &body_, views_, &opt_, tracked_observations(), tracked_};
    detail::initialise_first_window(problem, W, &vars_);
  }

  // ---- the window problem -------------------------------------------------------------------------
  /// One window's problem: frames first..end-1 (first = s - 2: the two history frames, fixed).
  struct WindowProblem {
    int first = 0;
    std::vector<std::unique_ptr<costs::FrameKinematics>> kinematics;  ///< shared by the frames' blocks
    std::vector<std::unique_ptr<costs::PosePrediction>> predictions;  ///< per frame, with pose pieces
    ceres::Problem problem;  ///< after what its costs point to, so it is destroyed first
    std::vector<ceres::ResidualBlockId> joint_blocks, silhouette_blocks, stereo_blocks, flow_blocks;
    int stereo_points = 0, flow_points = 0;  ///< frame s's
  };

  /// Tracks frame s in the window s..end-1 (eq. 5.20 / 6.23): assembles the window's problem,
  /// solves it (Algorithm 1's alternation when there are latents), rolls back to the prediction
  /// when the solve fails, and reports each term's share.
  void solve_window(int s, int end, FrameReport* rep) {
    WindowProblem w;
    w.first = std::max(0, s - 2);
    assemble_window(s, end, &w);
    const bool failed = solve_with_rollback(s, end, &w, rep);
    if (mean_pose_)
      for (int j = s; j < end; ++j) vars_[static_cast<size_t>(j)].y = pose_of(vars_[static_cast<size_t>(j)]);
    if (!failed) report_shares(w, rep);
    rep->flow_points = w.flow_points;
  }

  /// Problem assembly: the parameter blocks of frames first..end-1, every term of frames s..end-1
  /// (image terms, joints, smoothness, pose prior, joint limits), the dynamics of the window's
  /// latents, and the history frames held fixed.
  void assemble_window(int s, int end, WindowProblem* wp) {
    WindowProblem& w = *wp;
    const int first = w.first;
    // The robust loss's scale in units of each view's sigma (3 sigma_v unless given in px).
    auto robust_scale = [&](int view) {
      return opt_.robust_scale_px > 0 ? opt_.robust_scale_px / sigma_view_[static_cast<size_t>(view)] : 3.0;
    };
    auto pose_param = [&](FrameVars& v) { return mean_pose_ ? v.x.data() : v.y.data(); };
    for (int j = first; j < end; ++j) {
      FrameVars& v = vars_[static_cast<size_t>(j)];
      w.problem.AddParameterBlock(v.z, 3);
      w.problem.AddParameterBlock(v.phi, 3);
      if (!mean_pose_)
        for (const auto& [p, n] : pose_blocks(v)) w.problem.AddParameterBlock(p, n);
      if (d_ > 0) w.problem.AddParameterBlock(v.x.data(), d_);
    }
    // The correspondences into frame s (frame s - 1 is final now: it is fixed in this window).
    if (!flow_.empty() && s >= 1) match_flow(s);
    // The velocity term's displacement: the final history's, frames s - 1 - k .. s - 1 (k <= 4),
    // the same for every frame of the window.
    std::optional<Eigen::Vector3d> history_displacement;
    if (root_velocity_ && s >= 2) {
      const int k = std::min(s - 1, kRootVelocityHistory);
      const FrameVars& last = vars_[static_cast<size_t>(s - 1)];
      const FrameVars& early = vars_[static_cast<size_t>(s - 1 - k)];
      const Eigen::Vector3d d = (Eigen::Vector3d(last.z[0], last.z[1], last.z[2]) - Eigen::Vector3d(early.z[0], early.z[1], early.z[2])) / k;
      if (d.allFinite()) history_displacement = d;
    }
    for (int j = s; j < end; ++j) {
      FrameVars& v = vars_[static_cast<size_t>(j)];
      const FrameObservations& fo = obs_of(j);
      bool image_evidence = false;  // a frame without joints but with clouds is not held (orientation smoothness)
      // One kinematics of the volume's joints per frame, shared by its image terms (FK and twists
      // are computed once per evaluation, as for the joints' blocks).
      costs::FrameKinematics* volume_kin = nullptr;
      auto volume_kinematics = [&]() {
        if (!volume_kin) {
          w.kinematics.push_back(std::make_unique<costs::FrameKinematics>(body_, volume_joints_, &v.Q));
          volume_kin = w.kinematics.back().get();
        }
        return volume_kin;
      };
      if (!stereo_order_.empty()) {
        std::vector<Eigen::Vector3d> pts = gated_stereo_points(j, Eigen::Vector3d(v.z[0], v.z[1], v.z[2]));
        if (j == s) w.stereo_points = static_cast<int>(pts.size());
        image_evidence = !pts.empty();
        if (!pts.empty()) {
          auto* cost = new costs::StereoCost(volume_kinematics(), &stereo_volume_, std::move(pts), detail::stereo_cost_options(opt_));
          w.stereo_blocks.push_back(w.problem.AddResidualBlock(cost, nullptr, v.z, v.phi, pose_param(v)));
        }
      }
      if (j == s && !flow_.empty()) {
        const costs::FlowCostOptions flo = detail::flow_cost_options(opt_);
        for (size_t view = 0; view < flow_[static_cast<size_t>(j)].size(); ++view) {
          std::vector<costs::FlowPoint>& points = flow_[static_cast<size_t>(j)][view];
          if (points.empty()) continue;
          w.flow_points += static_cast<int>(points.size());
          image_evidence = true;
          auto* cost = new costs::FlowCost(volume_kinematics(), &views_[view].camera, points, flo);
          w.flow_blocks.push_back(w.problem.AddResidualBlock(cost, nullptr, v.z, v.phi, pose_param(v)));
        }
      }
      if (has_silhouettes(j)) {
        image_evidence = true;
        const costs::SilhouetteCostOptions so = detail::silhouette_cost_options(opt_);
        for (size_t view = 0; view < samples_[static_cast<size_t>(j)].size(); ++view) {
          const SilhouetteSamples& ps = samples_[static_cast<size_t>(j)][view];
          if (ps.foreground.empty()) continue;
          auto* cost = new costs::SilhouetteCost(volume_kinematics(), &volume_, &views_[view].camera, ps.foreground, ps.background, so);
          w.silhouette_blocks.push_back(w.problem.AddResidualBlock(cost, nullptr, v.z, v.phi, pose_param(v)));
        }
      }
      if (fo.size() > 0) {
        if (!pieces_) w.kinematics.push_back(std::make_unique<costs::FrameKinematics>(body_, fo.joints, &v.Q));
        for (int k = 0; k < fo.size(); ++k) {
          const double weight = fo.weight(k, sigma_view_);
          ceres::LossFunction* loss = nullptr;
          if (opt_.robust == RobustLoss::Huber) loss = new ceres::HuberLoss(robust_scale(fo.view_of(k)));
          if (opt_.robust == RobustLoss::Cauchy) loss = new ceres::CauchyLoss(robust_scale(fo.view_of(k)));
          if (!pieces_) {
            auto* cost = new costs::JointObservationCost(w.kinematics.back().get(), k, fo.m[static_cast<size_t>(k)], weight,
                                                          false, &camera_of(fo, k));
            w.joint_blocks.push_back(w.problem.AddResidualBlock(cost, loss, v.z, v.phi, pose_param(v)));
            continue;
          }
          // Per joint blocks: the keypoint's own kinematics (its chain only) and the pieces of
          // its chain.
          const int joint = fo.joints[static_cast<size_t>(k)];
          w.kinematics.push_back(std::make_unique<costs::FrameKinematics>(body_, std::vector<int>{joint}, &v.Q));
          w.joint_blocks.push_back(costs::add_on_pieces(
              &w.problem, *pieces_,
              std::make_unique<costs::JointObservationCost>(w.kinematics.back().get(), 0, fo.m[static_cast<size_t>(k)], weight,
                                                            false, &camera_of(fo, k)),
              loss, v.z, v.phi, v.y, joint));
        }
      }
      if (history_displacement)
        w.problem.AddResidualBlock(costs::make_root_direction_cost(*root_velocity_, &v.Q, *history_displacement,
                                                                   model_frames_per_step_, opt_.root_velocity_weight),
                                   new ceres::CauchyLoss(opt_.root_velocity_cauchy), v.phi);
      if (root_up_)  // Gaussian: a lean far outside the training spread must cost more, not less (see tracker.h)
        w.problem.AddResidualBlock(costs::make_root_direction_cost(root_up_model(v), &v.Q, world_up_, 1.0,
                                                                   opt_.root_up_weight_for(views_.size())),
                                   nullptr, v.phi);
      if (root_turn_ && j >= 1) {
        FrameVars& b = vars_[static_cast<size_t>(j - 1)];
        w.problem.AddResidualBlock(costs::make_root_turn_cost(*root_turn_, &b.Q, &v.Q, model_frames_per_step_,
                                                              opt_.root_turn_weight_for(views_.size())),
                                   new ceres::CauchyLoss(opt_.root_turn_cauchy), b.phi, v.phi);
      }
      if (j >= 2) {
        FrameVars& a = vars_[static_cast<size_t>(j - 2)];
        FrameVars& b = vars_[static_cast<size_t>(j - 1)];
        w.problem.AddResidualBlock(new costs::SecondDifferenceCost(3, opt_.sigma_z), nullptr, a.z, b.z, v.z);
        w.problem.AddResidualBlock(costs::make_orientation_smoothness(&a.Q, &b.Q, &v.Q, opt_.sigma_o, fo.size() == 0 && !image_evidence), nullptr,
                                 a.phi, b.phi, v.phi);
        if (!mean_pose_ && prior_.kind != PriorKind::Gpdm) {
          if (!pieces_) {
            w.problem.AddResidualBlock(new costs::SecondDifferenceCost(D_, opt_.sigma_y), nullptr, a.y.data(), b.y.data(),
                                       v.y.data());
          } else {
            for (int p = 0; p < pieces_->num_pieces(); ++p) {  // separable: one block per piece
              const int off = pieces_->offset[static_cast<size_t>(p)];
              w.problem.AddResidualBlock(new costs::SecondDifferenceCost(pieces_->size[static_cast<size_t>(p)], opt_.sigma_y),
                                         nullptr, a.y.data() + off, b.y.data() + off, v.y.data() + off);
            }
          }
        }
      }
      if (prior_.pose) {
        if (mean_pose_) {
          w.problem.AddResidualBlock(new costs::LatentTermCost(*prior_.pose), nullptr, v.x.data());
        } else if (pieces_) {
          w.predictions.push_back(std::make_unique<costs::PosePrediction>(*prior_.pose));
          costs::add_pose_prior_on_pieces(&w.problem, *pieces_, w.predictions.back().get(), v.x.data(), v.y.data(),
                                          opt_.robust_prior_scale_for(prior_.dynamics.has_value()));
        } else {
          w.problem.AddResidualBlock(new costs::PosePriorCost(*prior_.pose), nullptr, v.x.data(), v.y.data());
        }
      }
      if (!mean_pose_) costs::add_joint_limits(&w.problem, pieces_ ? &*pieces_ : nullptr, v.y.data(), lower_, upper_, opt_.joint_limit_sigma);
    }
    if (prior_.dynamics) {
      std::vector<double*> blocks;
      const double* previous = nullptr;
      int first_new = s;
      if (s > 0) {
        previous = vars_[static_cast<size_t>(s - 1)].x.data();
      } else {
        blocks.push_back(vars_[0].x.data());
        first_new = 1;
      }
      for (int j = first_new; j < end; ++j) blocks.push_back(vars_[static_cast<size_t>(j)].x.data());
      const int T = end - first_new;
      if (T > 0)
        w.problem.AddResidualBlock(new costs::DynamicsWindowCost(*prior_.dynamics, T, lambda_, previous), nullptr,
                                 blocks);
    }
    // History frames are fixed (eqs. 5.20, 6.23).
    for (int j = first; j < s; ++j) {
      FrameVars& v = vars_[static_cast<size_t>(j)];
      for (double* p : {v.z, v.phi}) w.problem.SetParameterBlockConstant(p);
      if (!mean_pose_)
        for (const auto& b : pose_blocks(v)) w.problem.SetParameterBlockConstant(b.first);
      if (d_ > 0) w.problem.SetParameterBlockConstant(v.x.data());
    }
  }

  /// Solver configuration of a window (dense: a window has a few hundred parameters).
  ceres::Solver::Options window_solver_options() const {
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    so.max_num_iterations = opt_.max_solver_iterations;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    so.function_tolerance = opt_.function_tolerance;
    so.gradient_tolerance = 1e-10;
    so.parameter_tolerance = 1e-8;
    return so;
  }

  /// Solves the window, alternating latents-only and full solves when there are latents
  /// (Algorithm 1); when a solve fails or leaves a non-finite state, the window's states are
  /// restored to what they were before (the prediction) and the frame is reported failed.
  /// Returns whether it failed.
  bool solve_with_rollback(int s, int end, WindowProblem* wp, FrameReport* rep) {
    WindowProblem& w = *wp;
    std::vector<FrameVars> backup(vars_.begin() + w.first, vars_.begin() + end);
    ceres::Solver::Options so = window_solver_options();
    int iterations = 0;
    double final_cost = 0;
    bool failed = false;
    std::string failure_message;
    auto run = [&](bool latents_only) {
      for (int j = s; j < end; ++j) {
        FrameVars& v = vars_[static_cast<size_t>(j)];
        std::vector<double*> non_latent = {v.z, v.phi};
        if (!mean_pose_)
          for (const auto& b : pose_blocks(v)) non_latent.push_back(b.first);
        for (double* p : non_latent) {
          if (latents_only) w.problem.SetParameterBlockConstant(p);
          else w.problem.SetParameterBlockVariable(p);
        }
      }
      if (pieces_ && !latents_only) {
        // Block-sparse normal equations (pose_pieces.h).
        so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
        so.sparse_linear_algebra_library_type = *costs::sparse_cholesky_library();
        so.linear_solver_ordering.reset();
      } else if (!mean_pose_ && prior_.kind == PriorKind::Gpdm && !latents_only) {
        // The pose blocks y_j meet only their own frame's (z, phi, x): eliminate them first
        // (Schur complement), leaving a small system in the global poses and latents. Ceres
        // prunes the ordering it is given, so it is rebuilt for every solve.
        auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
        for (int j = w.first; j < end; ++j) {
          FrameVars& v = vars_[static_cast<size_t>(j)];
          ordering->AddElementToGroup(v.y.data(), 0);
          for (double* p : {v.z, v.phi, v.x.data()}) ordering->AddElementToGroup(p, 1);
        }
        so.linear_solver_type = ceres::DENSE_SCHUR;
        so.linear_solver_ordering = ordering;
      } else {
        so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
        so.linear_solver_ordering.reset();
      }
      ceres::Solver::Summary summary;
      ceres::Solve(so, &w.problem, &summary);
      iterations += static_cast<int>(summary.iterations.size());
      final_cost = summary.final_cost;
      if (summary.termination_type == ceres::FAILURE || !std::isfinite(summary.final_cost)) {
        failed = true;
        failure_message = summary.message;
      }
      for (int j = s; j < end; ++j) recentre(vars_[static_cast<size_t>(j)]);
    };
    // Algorithm 1 (latents-only and full solves, `alternations` times, then latents-only) needs
    // latents. The full solve here moves the latents with the rest of the state, so with
    // alternations = 0 one full solve reaches what the alternation does (TrackerOptions).
    if (d_ > 0 && opt_.alternations > 0) {
      for (int n = 0; n < opt_.alternations; ++n) {
        run(true);
        run(false);
      }
      run(true);
    } else {
      run(false);
    }
    for (int j = s; j < end; ++j)
      if (!all_state_finite(vars_[static_cast<size_t>(j)])) failed = true;
    if (failed) {
      std::copy(backup.begin(), backup.end(), vars_.begin() + w.first);
      rep->failed = true;
      rep->message = "solver failed (" + (failure_message.empty() ? std::string("non-finite state") : failure_message) +
                     "); the prediction was kept";
    }
    rep->iterations = iterations;
    rep->cost = final_cost;
    return failed;
  }

  /// The share of each term at the final state (the history frames are fixed, so only this
  /// window's blocks vary).
  void report_shares(WindowProblem& w, FrameReport* rep) {
    const double final_cost = rep->cost;
    auto block_sum = [&](const std::vector<ceres::ResidualBlockId>& ids) {
      double sum = 0;
      for (ceres::ResidualBlockId id : ids) {
        double c = 0;
        if (w.problem.EvaluateResidualBlock(id, true, &c, nullptr, nullptr)) sum += c;
      }
      return sum;
    };
    rep->joint_cost = block_sum(w.joint_blocks);
    rep->silhouette_cost = block_sum(w.silhouette_blocks);
    rep->stereo_cost = block_sum(w.stereo_blocks);
    rep->stereo_points = w.stereo_points;
    rep->flow_cost = block_sum(w.flow_blocks);
    rep->prior_cost = std::max(0.0, final_cost - rep->joint_cost - rep->silhouette_cost - rep->stereo_cost - rep->flow_cost);
  }

  double reprojection(int s) {
    const FrameObservations& fo = obs_of(s);
    if (fo.size() == 0) return 0.0;
    FrameVars& v = vars_[static_cast<size_t>(s)];
    costs::FrameKinematics kin(body_, fo.joints, &v.Q);
    const Eigen::VectorXd block = mean_pose_ ? v.x : v.y;
    if (!kin.update(v.z, v.phi, block.data(), false)) return std::numeric_limits<double>::quiet_NaN();
    double sum = 0;
    for (int k = 0; k < fo.size(); ++k)
      sum += (camera_of(fo, k).project(kin.positions().col(k)) - fo.m[static_cast<size_t>(k)]).norm();
    return sum / fo.size();
  }

  // ---- output -----------------------------------------------------------------------------------
  Eigen::VectorXd dofs_of(const FrameVars& v, const Eigen::VectorXd& reference) const {
    Eigen::VectorXd dofs = prior_.layout->decode(v.y, reference);
    const Joint& root = prior_.skeleton().joint(0);
    const Eigen::Matrix3d M = root.dof_frame.transpose() * v.Q * root.dof_frame;
    std::vector<int> axes;
    std::vector<double> ref;
    for (int c : root.composition) {
      axes.push_back(channel_axis(root.channels[static_cast<size_t>(c)]));
      ref.push_back(reference[root.first_dof + c]);
    }
    if (!axes.empty()) {
      std::vector<double> angles(axes.size());
      fit_axis_angles(M, axes, angles, ref);
      for (size_t i = 0; i < axes.size(); ++i) dofs[root.first_dof + root.composition[i]] = angles[i];
    }
    const Eigen::Vector3d t = Eigen::Vector3d(v.z[0], v.z[1], v.z[2]) - root.offset;
    for (int c = 0; c < root.num_dofs(); ++c) {
      const Channel ch = root.channels[static_cast<size_t>(c)];
      if (!is_rotation(ch)) dofs[root.first_dof + c] = t[channel_axis(ch)];
    }
    return dofs;
  }

  Motion build_motion(TrackResult* result) {
    const int S = static_cast<int>(tracked_.size());
    Motion tracked;
    tracked.skeleton = prior_.skeleton();
    tracked.frame_time = step_ / obs_.fps;
    tracked.frames.resize(S, tracked.skeleton.num_dofs());
    Eigen::VectorXd reference = prior_.template_dofs;
    for (int s = 0; s < S; ++s) {
      const Eigen::VectorXd dofs = dofs_of(vars_[static_cast<size_t>(s)], reference);
      tracked.frames.row(s) = dofs.transpose();
      reference = dofs;
    }
    Motion out;
    out.skeleton = prior_.skeleton();
    out.frame_time = 1.0 / obs_.fps;
    out.source = "priortrack track (" + prior_.model_type + ")";
    out.frames.resize(obs_.num_frames(), out.skeleton.num_dofs());
    for (int f = 0; f < obs_.num_frames(); ++f) {
      if (f % step_ == 0 && f / step_ < S) {
        out.frames.row(f) = tracked.frames.row(f / step_);
      } else {
        const double pos = std::min(static_cast<double>(f) / step_, static_cast<double>(S - 1));
        out.frames.row(f) = interpolate_frame(tracked, pos).transpose();
        result->frames[static_cast<size_t>(f)].tracked = false;
      }
    }
    return out;
  }

  // ---- the foreground/background term ---------------------------------------------------------
  /// Draws the pixel samples of every tracked frame and view (fixed seed) and builds the body volume.
  void prepare_silhouettes() {
    if (!detail::silhouette_term_runs(silhouettes_, opt_)) return;
    prepare_volume();
    samples_.assign(tracked_.size(), std::vector<SilhouetteSamples>(silhouettes_.size()));
    for (size_t s = 0; s < tracked_.size(); ++s) {
      const int f = tracked_[s];
      for (size_t view = 0; view < silhouettes_.size(); ++view) {
        if (silhouettes_[view].num_frames() == 0) continue;
        const SilhouetteMask& m = silhouettes_[view].frames[static_cast<size_t>(f)];
        // An empty mask gives no samples: no evidence in this frame.
        samples_[s][view] = detail::silhouette_samples_of(m, opt_, f, static_cast<int>(view));
      }
    }
  }
  /// The body volume of the image terms: default_body_volume of the tracked skeleton.
  void prepare_volume() {
    if (!volume_joints_.empty()) return;
    const Skeleton& skeleton = prior_.skeleton();
    const Eigen::VectorXd* reference =
        prior_.template_dofs.size() == skeleton.num_dofs() ? &prior_.template_dofs : nullptr;
    volume_ = default_body_volume(skeleton, {}, reference);
    volume_joints_ = costs::volume_joints(volume_);
  }

  // ---- the stereo term ----------------------------------------------------------------------
  /// Per tracked frame, the clouds' points of its observation frame (every source pooled) in a
  /// fixed-seed random order; the gate and the count are applied per solve.
  void prepare_stereo() {
    bool any = false;
    for (const StereoSequence& s : stereo_) any = any || s.num_points() > 0;
    if (!any || !(opt_.stereo_weight > 0) || opt_.stereo_points == 0) return;
    prepare_volume();
    stereo_volume_ = costs::stereo_volume(volume_, opt_.stereo_sharpness);
    stereo_order_ = costs::shuffled_stereo_points(stereo_, tracked_, opt_.stereo_seed);
  }
  /// The first stereo_points points of tracked frame s within the gate around `root` (world mm).
  std::vector<Eigen::Vector3d> gated_stereo_points(int s, const Eigen::Vector3d& root) const {
    return costs::gated_stereo_points(stereo_order_[static_cast<size_t>(s)], root, opt_.stereo_gate_mm, opt_.stereo_points);
  }

  // ---- the correspondence term --------------------------------------------------------------
  /// Sets up the per-frame correspondences when some view has frames and the term is on.
  void prepare_flow() {
    if (!detail::flow_term_runs(frames_, opt_)) return;
    prepare_volume();
    flow_.assign(tracked_.size(), std::vector<std::vector<costs::FlowPoint>>(frames_.size()));
    flow_matched_.assign(tracked_.size(), 0);
  }
  /// The correspondences from tracked frame s - 1 (at its final estimate) into s, once per pair.
  void match_flow(int s) {
    if (flow_matched_[static_cast<size_t>(s)]) return;
    flow_matched_[static_cast<size_t>(s)] = 1;
    FrameVars& prev = vars_[static_cast<size_t>(s - 1)];
    costs::FrameKinematics kin(body_, volume_joints_, &prev.Q);
    if (!kin.update(prev.z, prev.phi, mean_pose_ ? prev.x.data() : prev.y.data(), false)) return;
    std::vector<Eigen::Isometry3d> frames;
    kin.world_frames(&frames);
    const PosedVolume posed = pose_volume(volume_, frames);
    const detail::FlowMatchOptions mo = detail::flow_match_options(opt_);
    const size_t a = static_cast<size_t>(tracked_[static_cast<size_t>(s - 1)]);
    const size_t b = static_cast<size_t>(tracked_[static_cast<size_t>(s)]);
    for (size_t view = 0; view < frames_.size(); ++view) {
      const GreyFrames& g = frames_[view];
      if (g.num_frames() == 0) continue;
      flow_[static_cast<size_t>(s)][view] =
          detail::match_flow_points(posed, views_[view].camera, g.frames[a], g.frames[b], mo).points;
    }
  }

  bool has_silhouettes(int s) const {
    if (samples_.empty()) return false;
    for (const SilhouetteSamples& p : samples_[static_cast<size_t>(s)])
      if (!p.foreground.empty()) return true;
    return false;
  }

  /// The up term's statistics for frame v: given its current pose estimate (the window's
  /// starting point: the pose is not a variable of this term) when the prior has the pose
  /// regression and the option is on, else the one training mean.
  costs::RootDirectionModel root_up_model(const FrameVars& v) const {
    if (!opt_.root_up_given_pose || !prior_.root_up_given_pose) return *root_up_;
    return costs::RootDirectionModel::at_pose(*root_up_, *prior_.root_up_given_pose, v.y, opt_.root_up_min_sd);
  }

  const TrackingPrior& prior_;
  std::span<const ObservationSequence> views_;
  std::span<const SilhouetteSequence> silhouettes_;
  std::span<const StereoSequence> stereo_;
  std::vector<std::vector<Eigen::Vector3d>> stereo_order_;  ///< per tracked frame (empty: no stereo term)
  BodyVolume stereo_volume_;  ///< volume_ at the stereo term's sharpness
  std::span<const GreyFrames> frames_;
  std::vector<std::vector<std::vector<costs::FlowPoint>>> flow_;  ///< per tracked frame, per view (empty: no flow term)
  std::vector<char> flow_matched_;  ///< per tracked frame: its correspondences were made
  BodyVolume volume_;
  std::vector<int> volume_joints_;
  std::vector<std::vector<SilhouetteSamples>> samples_;  ///< per tracked frame, per view
  const ObservationSequence& obs_;  ///< views_.front(): frames and rate of every view
  TrackerOptions opt_;
  std::vector<double> sigma_view_;  ///< px, per view: opt_.sigma_e_of_view
  std::optional<costs::RootDirectionModel> root_velocity_;  ///< the root-velocity term, when on
  std::optional<costs::RootDirectionModel> root_up_;        ///< the root-up term, when on
  std::optional<costs::RootTurnModel> root_turn_;           ///< the turn term, when on
  Eigen::Vector3d world_up_ = Eigen::Vector3d::UnitY();      ///< its world up axis
  double model_frames_per_step_ = 1.0;  ///< the prior's frames per tracked step
  static constexpr int kRootVelocityHistory = 4;  ///< final frames whose mean displacement the term uses
  bool mean_pose_;
  costs::BodyModel body_;
  int D_, d_;
  int step_ = 1;
  std::vector<int> tracked_;
  std::vector<FrameVars> vars_;
  const std::vector<FrameVars>* start_ = nullptr;  ///< start_from()
  std::vector<std::vector<int>> column_joint_;  ///< per view, per column: skeleton joint or -1
  std::vector<FrameObservations> all_frame_obs_;
  std::unique_ptr<gp::PosePrior::Workspace> pose_ws_;
  std::unique_ptr<gp::DynamicsPrior::Workspace> dyn_ws_;
  std::vector<double> lower_, upper_;
  std::optional<costs::PosePieces> pieces_;  ///< y's blocks per joint, when the window terms allow
  double lambda_ = 0.5;  ///< the dynamics exponent in use
};

}  // namespace

TrackResult track(const TrackingPrior& prior, const ObservationSequence& observations, const TrackerOptions& options,
                  const TrackProgress& progress) {
  return track(prior, std::span<const ObservationSequence>(&observations, 1), options, progress);
}


TrackResult track(const TrackingPrior& prior, std::span<const ObservationSequence> views, const TrackerOptions& options,
                  const TrackProgress& progress) {
  return track(prior, views, std::span<const SilhouetteSequence>(), options, progress);
}

TrackResult track(const TrackingPrior& prior, std::span<const ObservationSequence> views,
                  std::span<const SilhouetteSequence> silhouettes, const TrackerOptions& options,
                  const TrackProgress& progress) {
  ImageCues cues;
  cues.silhouettes = silhouettes;
  return track(prior, views, cues, options, progress);
}

namespace {
TrackResult track_single_run(const TrackingPrior& prior, std::span<const ObservationSequence> views, const ImageCues& cues,
                             const TrackerOptions& options, const TrackProgress& progress);

/// Mean reprojection (px) over the tracked frames with observations that did not fail; infinity
/// when there is none.
double mean_track_reprojection(const TrackResult& r) {
  double sum = 0;
  int n = 0;
  for (const FrameReport& f : r.frames)
    if (f.observed > 0 && !f.failed && std::isfinite(f.reprojection_px)) sum += f.reprojection_px, ++n;
  return n ? sum / n : std::numeric_limits<double>::infinity();
}

TrackResult track_with_retry(const TrackingPrior& prior, std::span<const ObservationSequence> views, const ImageCues& cues,
                             const TrackerOptions& options, const TrackProgress& progress) {
  TrackResult r = track_single_run(prior, views, cues, options, progress);
  // A track whose images are not explained (mean reprojection above root_up_retry_ratio sigma_e)
  // with the up term's pose-predicted mean gets a second run with the one training mean; the
  // better-explaining one is kept (TrackResult::root_up_retried).
  if (!root_terms(prior, options, views.size()).up || !options.root_up_given_pose || !prior.root_up_given_pose ||
      !(options.root_up_retry_ratio > 0))
    return r;
  const double first = mean_track_reprojection(r);
  if (!(first > options.root_up_retry_ratio * r.sigma_e)) return r;
  TrackerOptions one_mean = options;
  one_mean.root_up_given_pose = false;
  TrackResult second = track_single_run(prior, views, cues, one_mean, progress);
  const double seconds = r.seconds + second.seconds;
  const bool keep_second = mean_track_reprojection(second) < first;
  TrackResult out = keep_second ? std::move(second) : std::move(r);
  out.root_up_retried = true;
  out.root_up_one_mean = keep_second;
  out.seconds = seconds;
  return out;
}
}  // namespace

TrackResult track(const TrackingPrior& prior, std::span<const ObservationSequence> views, const ImageCues& cues,
                  const TrackerOptions& options, const TrackProgress& progress) {
  // A person who is not in the picture yet: track from the first frame that sees enough of them
  // (every view and cue shortened alike); the frames before hold that frame's state.
  prior.validate();
  detail::validate_views(views, "track");  // before counting: same frames in every view
  const int lead = options.initial_motion ? 0 : detail::leading_unobserved_frames(prior.skeleton(), views);
  if (lead == 0) return track_with_retry(prior, views, cues, options, progress);
  const int n = views.front().num_frames();
  if (lead >= n) {
    std::string files;
    for (const ObservationSequence& o : views) files += (files.empty() ? "" : ", ") + (o.source.empty() ? "(in memory)" : o.source);
    throw InvalidArgument("track: " + files + ": no frame of the " + std::to_string(n) +
                          " has 3 observed joints of the tracked skeleton (the automatic initialisation needs 3)");
  }
  std::vector<ObservationSequence> later;
  for (const ObservationSequence& o : views) later.push_back(detail::drop_leading_frames(o, lead));
  const detail::LaterCues later_cues = detail::drop_leading_frames(cues, lead);
  TrackProgress shifted;
  if (progress) shifted = [&](int f, int total, const FrameReport& rep) { progress(f + lead, total + lead, rep); };
  TrackResult r = track_with_retry(prior, later, later_cues.cues(), options, shifted);
  // Prepend the held frames.
  detail::hold_first_row(&r.motion.frames, lead);
  detail::hold_first_row(&r.latent, lead);
  std::vector<FrameReport> reports(static_cast<size_t>(lead));
  for (FrameReport& f : reports) f.tracked = false;
  reports.insert(reports.end(), r.frames.begin(), r.frames.end());
  r.frames = std::move(reports);
  r.leading_frames = lead;
  return r;
}

namespace {
TrackResult track_single_run(const TrackingPrior& prior, std::span<const ObservationSequence> views, const ImageCues& cues,
                             const TrackerOptions& options, const TrackProgress& progress) {
  const std::span<const SilhouetteSequence> silhouettes = cues.silhouettes;
  std::string why;
  if (!options.IsValid(&why)) throw InvalidArgument("track: " + why);
  prior.validate();
  detail::validate_views(views, "track");
  if (!silhouettes.empty()) {
    if (silhouettes.size() != views.size())
      throw InvalidArgument("track: expected one silhouette sequence per view (" + std::to_string(views.size()) +
                            "), found " + std::to_string(silhouettes.size()));
    for (size_t i = 0; i < views.size(); ++i)
      if (silhouettes[i].num_frames() > 0) check_silhouettes(silhouettes[i], views[i]);
  }
  for (const StereoSequence& c : cues.stereo) check_stereo_clouds(c, views.front());
  if (!cues.frames.empty()) {
    if (cues.frames.size() != views.size())
      throw InvalidArgument("track: expected one video (grey frame sequence) per view (" + std::to_string(views.size()) +
                            "), found " + std::to_string(cues.frames.size()));
    for (size_t i = 0; i < views.size(); ++i)
      if (cues.frames[i].num_frames() > 0) check_grey_frames(cues.frames[i], views[i]);
  }
  if (!options.sigma_e_per_view.empty() && options.sigma_e_per_view.size() != views.size())
    throw InvalidArgument("track: expected one sigma_e_per_view entry per view (" + std::to_string(views.size()) +
                          "), found " + std::to_string(options.sigma_e_per_view.size()));
  const bool auto_sigma = options.sigma_e == 0.0 && options.sigma_e_per_view.empty();
  const bool style = options.estimate_style && prior.pose && options.mode == TrackMode::Full;
  auto clamp_sigma = [&](double s) { return std::clamp(s, options.sigma_e_min, options.sigma_e_max); };
  std::vector<double> given(views.size());  // the per-view sigmas the options fix (not automatic)
  for (size_t v = 0; v < views.size(); ++v) given[v] = options.sigma_e_of_view(v);
  // sigma_s of the silhouette term: given, or automatic (first pass at silhouette_sigma_first_mm).
  const bool any_mask = detail::silhouette_term_runs(silhouettes, options);
  const bool auto_silhouette = any_mask && options.automatic_silhouette_sigma();
  double silhouette_sigma = options.silhouette_sigma_of_pass();
  auto with_sigmas = [&](TrackerOptions o, const std::vector<double>& per_view) {
    o.sigma_e = mean_of(per_view);
    o.sigma_e_per_view = per_view;
    o.silhouette_sigma_mm = silhouette_sigma;
    return o;
  };
  if (!auto_sigma && !auto_silhouette && !options.estimate_proportions && !options.refine_focal && !style) {
    Engine engine(prior, views, options, cues);
    TrackResult r = engine.run(progress);
    r.sigma_e_per_view = r.sigma_e_first_per_view = given;
    r.sigma_e = r.sigma_e_first = mean_of(given);
    r.silhouette_sigma_mm = r.silhouette_sigma_first_mm = any_mask ? silhouette_sigma : 0.0;
    if (any_mask) r.silhouette_rms_mm = silhouette_noise_mm(engine.silhouette_gaps());
    r.views = static_cast<int>(views.size());
    return r;
  }
  // Pass 1: calibration. Automatic, per view: the larger of the views' mean track noise and,
  // with several views, the view's noise against their triangulation (track/noise_estimate.h).
  // Each misses part of the error the pass meets: the track noise what a detector gets wrong
  // slowly (at 60 fps it sees only the jitter), the triangulation the body model's error (and
  // with two views it cannot tell which view a residual belongs to). The track noise is pooled
  // over the views because at low frame rates it measures the motion too, which differs by
  // viewpoint, not by camera noise. Without any estimate: the clamp of 0 (sigma_e_min), as before.
  const auto t0 = Clock::now();
  std::vector<double> first_sigmas = given;
  if (auto_sigma) {
    double track_noise = 0;  // the views' mean track noise
    int noisy_views = 0;
    for (const ObservationSequence& o : views)
      if (const double n = track_noise_px(o); n > 0) track_noise += n, ++noisy_views;
    if (noisy_views) track_noise /= noisy_views;
    first_sigmas = triangulation_noise_px(views);
    for (double& s : first_sigmas) s = clamp_sigma(std::max(s, track_noise));
  }
  const TrackerOptions first = with_sigmas(options, first_sigmas);
  auto calibration_pass = std::make_unique<Engine>(prior, views, first, cues);
  // The calibration pass reports its frames too (a long run shows progress, and a callback
  // that throws, e.g. on Ctrl-C in Python, stops it).
  calibration_pass->run(progress);
  Engine& pass1 = *calibration_pass;
  // Automatic: each view's residual noise; a view with too few residuals for a stable median
  // (missing detections, a camera that sees little) takes the estimate of all views together.
  std::vector<double> sigmas = given;
  if (auto_sigma) {
    const std::vector<std::vector<double>> residuals = pass1.normalised_residuals_per_view();
    std::vector<double> all;
    for (const auto& r : residuals) all.insert(all.end(), r.begin(), r.end());
    const double pooled = clamp_sigma(residual_noise_px(all));
    constexpr size_t kMinResidualsPerView = 20;
    for (size_t v = 0; v < views.size(); ++v)
      sigmas[v] = residuals[v].size() >= kMinResidualsPerView ? clamp_sigma(residual_noise_px(residuals[v])) : pooled;
  }
  const double sigma = mean_of(sigmas);
  const double silhouette_sigma_first = silhouette_sigma;
  if (auto_silhouette) {
    const double e = silhouette_noise_mm(pass1.silhouette_gaps());
    if (e > 0) silhouette_sigma = std::clamp(e, options.silhouette_sigma_min_mm, options.silhouette_sigma_max_mm);
  }
  BodyProportions proportions;
  std::array<bool, kNumBodySegments> estimated{};
  TrackResult::CalibrationBatch batch;
  std::vector<std::pair<std::string, Eigen::Vector3d>> keypoint_offsets;
  Eigen::VectorXd style_offset;
  TrackingPrior rescaled = prior;
  auto batch_options = [&](Engine& pass) {
    detail::ProportionFitOptions po;
    po.sigma_e = sigma;
    po.sigma_e_per_view = sigmas;
    po.sigma_scale = options.proportion_sigma_scale;
    po.sigma_segment = options.proportion_sigma_segment;
    po.max_frames = options.proportion_frames;
    po.lower = pass.lower_bounds();
    po.upper = pass.upper_bounds();
    po.sigma_offset_mm = options.keypoint_offset_sigma_mm;
    po.pose_pieces = options.pose_pieces;
    return po;
  };
  // refine_focal: a batch of the focal scales alone (the proportions held: with both free the
  // solve slid along the similarity valley, the body growing with a focal length left too
  // long), then pass 1 again on the refined cameras, whose states the proportions start from.
  std::vector<double> focal_scale;
  std::vector<ObservationSequence> refined;
  if (options.refine_focal) {
    detail::ProportionFitOptions po = batch_options(*calibration_pass);
    po.refine_focal = true;
    po.focal_sigma_log = options.focal_sigma_log;
    po.fixed_proportions = true;
    po.function_tolerance = 1e-8;
    po.max_iterations = 200;
    const detail::ProportionFitResult fit = detail::fit_proportions(
        calibration_pass->body(), prior, calibration_pass->states(), calibration_pass->tracked_observations(), po);
    focal_scale.assign(views.size(), 1.0);  // a view without a measurement in the batch keeps its camera
    if (fit.solved)
      for (size_t v = 0; v < views.size() && v < fit.focal_scale.size(); ++v) focal_scale[v] = fit.focal_scale[v];
    refined.assign(views.begin(), views.end());
    for (size_t v = 0; v < refined.size(); ++v) {
      refined[v].camera.fx *= focal_scale[v];
      refined[v].camera.fy *= focal_scale[v];
    }
    calibration_pass = std::make_unique<Engine>(prior, refined, with_sigmas(options, sigmas), cues);
    calibration_pass->run(progress);
  }
  Engine& calibration = *calibration_pass;
  const std::span<const ObservationSequence> final_views = refined.empty() ? views : std::span<const ObservationSequence>(refined);
  if (options.estimate_proportions) {
    detail::ProportionFitOptions po = batch_options(calibration);
    costs::BodyModel body = calibration.body();
    const bool offsets = options.keypoint_offsets > 0 ||
                         (options.keypoint_offsets < 0 && views.size() >= 2 && calibration.observes_torso_corners());
    if (offsets) body.offset_joints = calibration.observed_keypoint_joints();
    const detail::ProportionFitResult fit =
        detail::fit_proportions(body, prior, calibration.states(), calibration.tracked_observations(), po);
    batch = {fit.frames, fit.iterations, fit.initial_cost, fit.final_cost, fit.converged};
    if (fit.solved) {
      proportions = fit.proportions;
      estimated = fit.estimated;
      Skeleton skeleton = apply_proportions(prior.skeleton(), proportions);
      for (size_t i = 0; i < body.offset_joints.size() && i < fit.offsets.size(); ++i) {
        Joint& j = skeleton.mutable_joint(body.offset_joints[i]);
        j.offset += fit.offsets[i];
        keypoint_offsets.emplace_back(j.name, fit.offsets[i]);
      }
      rescaled.layout = std::make_shared<const PoseLayout>(prior.layout->with_skeleton(skeleton));
    }
  }
  if (style) {
    const Eigen::VectorXd offset = calibration.mean_pose_offset();
    if (offset.size() == prior.pose_dim()) {
      const gp::PosePrior& p = *prior.pose;
      rescaled.pose = gp::PosePrior::from_precomputed(p.latent_positions(), p.training_poses(), p.pose_mean() + offset,
                                                      p.scales(), p.kernel(), p.inverse_kernel_matrix(),
                                                      p.inverse_kernel_times_poses(), p.jitter());
      style_offset = offset;
    }
  }
  const double calibration_seconds = seconds_since(t0);
  // Pass 2: the final track.
  const TrackerOptions second = with_sigmas(options, sigmas);
  Engine engine(rescaled, final_views, second, cues);
  // The final pass starts where the calibration pass ended (its first window's states, on the
  // rescaled skeleton) rather than from a second automatic initialisation.
  if (!options.initial_motion) engine.start_from(calibration.states());
  TrackResult r = engine.run(progress);
  r.focal_scale = focal_scale;
  r.views = static_cast<int>(views.size());
  r.sigma_e = sigma;
  r.sigma_e_first = first.sigma_e;
  r.sigma_e_per_view = sigmas;
  r.sigma_e_first_per_view = first_sigmas;
  if (any_mask) {
    r.silhouette_sigma_mm = silhouette_sigma;
    r.silhouette_sigma_first_mm = silhouette_sigma_first;
    r.silhouette_rms_mm = silhouette_noise_mm(engine.silhouette_gaps());
  }
  r.passes = options.refine_focal ? 3 : 2;
  r.proportions = proportions;
  r.proportions_estimated = estimated;
  r.proportion_batch = batch;
  r.keypoint_offsets = keypoint_offsets;
  r.style_offset = style_offset;
  r.calibration_seconds = calibration_seconds;
  r.seconds += calibration_seconds;
  return r;
}
}  // namespace

std::string track_report_json(const TrackResult& r, const TrackingPrior& prior, const TrackerOptions& options) {
  nlohmann::json j;
  int tracked = 0;
  double cost = 0, time = 0;
  std::vector<double> per_cost, per_time, per_reproj;
  std::vector<int> per_iter, failed;
  for (size_t f = 0; f < r.frames.size(); ++f) {
    const FrameReport& fr = r.frames[f];
    per_cost.push_back(fr.cost);
    per_time.push_back(fr.seconds);
    per_reproj.push_back(fr.reprojection_px);
    per_iter.push_back(fr.iterations);
    if (fr.failed) failed.push_back(static_cast<int>(f));
    if (!fr.tracked) continue;
    ++tracked;
    cost += fr.cost;
    time += fr.seconds;
  }
  j["prior"] = prior.model_type;
  j["mode"] = options.mode == TrackMode::Full ? "full" : "mean-pose";
  j["sigma_e"] = r.sigma_e;
  j["sigma_e_first_pass"] = r.sigma_e_first;
  j["sigma_e_per_view"] = r.sigma_e_per_view;
  j["sigma_e_first_pass_per_view"] = r.sigma_e_first_per_view;
  j["sigma_e_automatic"] = options.sigma_e == 0.0 && options.sigma_e_per_view.empty();
  detail::write_silhouette_sigma(&j, r.silhouette_sigma_mm, r.silhouette_sigma_first_mm, options.automatic_silhouette_sigma(),
                                 r.silhouette_rms_mm);
  j["passes"] = r.passes;
  j["calibration_seconds"] = r.calibration_seconds;
  j["style_offset_norm"] = r.style_offset.size() ? r.style_offset.norm() : 0.0;
  j["robust_prior_scale"] = options.robust_prior_scale_for(prior.dynamics.has_value());
  const RootTerms terms = root_terms(prior, options, static_cast<size_t>(std::max(1, r.views)));
  j["root_velocity_term"] = terms.velocity;
  j["root_up_term"] = terms.up;
  j["root_up_given_pose"] = terms.up && options.root_up_given_pose && prior.root_up_given_pose.has_value() && !r.root_up_one_mean;
  j["root_up_retried"] = r.root_up_retried;
  j["root_turn_term"] = terms.turn;
  j["focal_refined"] = !r.focal_scale.empty();
  j["focal_scale_per_view"] = r.focal_scale;
  {
    nlohmann::json p;
    p["estimated"] = options.estimate_proportions;
    p["scale"] = r.proportions.scale;
    const TrackResult::CalibrationBatch& b = r.proportion_batch;
    p["batch"] = {{"frames", b.frames}, {"iterations", b.iterations}, {"initial_cost", b.initial_cost},
                  {"final_cost", b.final_cost}, {"converged", b.converged}};
    const auto before = segment_lengths(prior.skeleton());
    const auto after = segment_lengths(r.motion.skeleton);
    for (int s = 0; s < kNumBodySegments; ++s) {
      const std::string name(segment_name(static_cast<BodySegment>(s)));
      p["factors"][name] = r.proportions.factor[static_cast<size_t>(s)];
      if (r.proportions_estimated[static_cast<size_t>(s)]) p["estimated_segments"].push_back(name);
      p["prior_length_mm"][name] = before[static_cast<size_t>(s)];
      p["length_mm"][name] = after[static_cast<size_t>(s)];
    }
    j["proportions"] = p;
  }
  {
    nlohmann::json k = nlohmann::json::object();
    for (const auto& [name, d] : r.keypoint_offsets) k[name] = {d.x(), d.y(), d.z()};
    j["keypoint_offsets_mm"] = k;
  }
  j["window"] = options.window;
  j["views"] = r.views;
  j["frames"] = static_cast<int>(r.frames.size());
  j["tracked_frames"] = tracked;
  j["frame_step"] = r.frame_step;
  j["seconds"] = r.seconds;
  j["init_seconds"] = r.init_seconds;
  j["fps"] = r.fps();
  j["tracked_fps"] = time > 0 ? tracked / time : 0.0;
  j["seconds_per_frame"] = tracked ? time / tracked : 0.0;
  j["iterations_per_frame"] = r.mean_iterations();
  j["cost_per_frame"] = tracked ? cost / tracked : 0.0;
  j["failed_frames"] = r.failed_frames;
  j["leading_unobserved_frames"] = r.leading_frames;
  j["failed_frame_indices"] = failed;
  std::vector<double> per_joint, per_sil, per_stereo, per_flow, per_prior;
  std::vector<int> per_stereo_points, per_flow_points;
  double sil_total = 0, joint_total = 0, stereo_total = 0, flow_total = 0;
  for (const FrameReport& fr : r.frames) {
    per_joint.push_back(fr.joint_cost);
    per_sil.push_back(fr.silhouette_cost);
    per_stereo.push_back(fr.stereo_cost);
    per_stereo_points.push_back(fr.stereo_points);
    per_flow.push_back(fr.flow_cost);
    per_flow_points.push_back(fr.flow_points);
    if (fr.tracked) flow_total += fr.flow_cost;
    per_prior.push_back(fr.prior_cost);
    if (fr.tracked) sil_total += fr.silhouette_cost, joint_total += fr.joint_cost, stereo_total += fr.stereo_cost;
  }
  j["cost_terms_per_frame"] = {{"joints", tracked ? joint_total / tracked : 0.0},
                               {"silhouette", tracked ? sil_total / tracked : 0.0},
                               {"stereo", tracked ? stereo_total / tracked : 0.0},
                               {"flow", tracked ? flow_total / tracked : 0.0}};
  j["per_frame"] = {{"cost", per_cost},         {"seconds", per_time},         {"reprojection_px", per_reproj},
                    {"iterations", per_iter},   {"joint_cost", per_joint},     {"silhouette_cost", per_sil},
                    {"stereo_cost", per_stereo},     {"stereo_points", per_stereo_points},
                    {"flow_cost", per_flow},         {"flow_points", per_flow_points},
                    {"prior_cost", per_prior}};
  return j.dump(2);
}

}  // namespace priortrack
