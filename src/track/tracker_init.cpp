#include "tracker_init.h"
#include "views.h"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>

#include "priortrack/body/joint_sets.h"
#include "priortrack/core/error.h"
#include "priortrack/io/convert.h"
#include "priortrack/track/joint_observation_cost.h"

namespace priortrack::detail {

namespace {

class Initialiser {
 public:
  Initialiser(const InitProblem& p, std::vector<FrameVars>* vars)
      : prior_(*p.prior),
        body_(*p.body),
        views_(p.views),
        obs_(p.views.front()),
        opt_(*p.options),
        observations_(p.observations),
        tracked_(p.tracked),
        vars_(*vars),
        mean_pose_(p.options->mode == TrackMode::MeanPose),
        d_(p.prior->latent_dim()) {
    if (prior_.pose) pose_ws_ = std::make_unique<gp::PosePrior::Workspace>(*prior_.pose);
  }

  void run(int W) { initialise_first_window(W); }

 private:
  const FrameObservations& obs_of(int s) const { return *observations_[static_cast<size_t>(s)]; }
  const PinholeCamera& camera_of(const FrameObservations& fo, int k) const {
    return fo.camera_or(k, *body_.camera);
  }
  Eigen::VectorXd pose_of(const FrameVars& v) {
    if (!mean_pose_) return v.y;
    Eigen::VectorXd y(prior_.pose_dim());
    prior_.pose->mean(v.x, *pose_ws_, y);
    return y;
  }

  struct GlobalFit {
    Eigen::Vector3d z = Eigen::Vector3d::Zero();
    Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();
    double cost = std::numeric_limits<double>::infinity();
  };

  /// Observation-only problem over (z, phi) of one frame with the pose held fixed.
  double fit_global(const Eigen::VectorXd& pose_block, const FrameObservations& fo, GlobalFit* fit, int max_iterations) {
    FrameVars v;
    for (int i = 0; i < 3; ++i) v.z[i] = fit->z[i];
    v.Q = fit->Q;
    Eigen::VectorXd pose = pose_block;
    costs::FrameKinematics kin(body_, fo.joints, &v.Q);
    ceres::Problem::Options po;
    ceres::Problem problem(po);
    for (int k = 0; k < fo.size(); ++k) {
      const double weight =
          std::sqrt(fo.confidence[static_cast<size_t>(k)]) / opt_.sigma_e_of_view(static_cast<size_t>(fo.view_of(k)));
      auto* cost = new costs::JointObservationCost(&kin, k, fo.m[static_cast<size_t>(k)], weight, false, &camera_of(fo, k));
      problem.AddResidualBlock(cost, new ceres::CauchyLoss(3.0), v.z, v.phi, pose.data());
    }
    problem.SetParameterBlockConstant(pose.data());
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = max_iterations;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    recentre(v);
    if (!std::isfinite(summary.final_cost) || !all_state_finite(v)) return fit->cost;
    fit->z = Eigen::Vector3d(v.z[0], v.z[1], v.z[2]);
    fit->Q = v.Q;
    fit->cost = summary.final_cost;
    return fit->cost;
  }

  /// Scale/translation start for a rotation Q: the 3D joints' spread against the 2D spread.
  GlobalFit start_for_rotation(const Eigen::VectorXd& pose_block, const FrameObservations& fo, const Eigen::Matrix3d& Q) {
    FrameVars v;
    v.Q = Q;
    costs::FrameKinematics kin(body_, fo.joints, &v.Q);
    kin.update(v.z, v.phi, pose_block.data(), false);
    const Eigen::Matrix3Xd& P = kin.positions();  // root at the origin, rotated by Q
    // With several views, the one that sees the most joints gives the start.
    const PinholeCamera* view = &camera_of(fo, 0);
    if (views_.size() > 1) {
      int best = -1;
      for (const ObservationSequence& o : views_) {
        int n = 0;
        for (int k = 0; k < fo.size(); ++k) n += &camera_of(fo, k) == &o.camera;
        if (n > best) best = n, view = &o.camera;
      }
    }
    std::vector<int> used;
    for (int k = 0; k < fo.size(); ++k)
      if (&camera_of(fo, k) == view) used.push_back(k);
    Eigen::Vector2d c2 = Eigen::Vector2d::Zero();
    Eigen::Vector3d c3 = Eigen::Vector3d::Zero();
    for (int k : used) {
      c2 += fo.m[static_cast<size_t>(k)];
      c3 += P.col(k);
    }
    c2 /= static_cast<double>(used.size());
    c3 /= static_cast<double>(used.size());
    const PinholeCamera& cam = *view;
    const Eigen::Matrix3d Rc = cam.camera_R_world;
    double s2 = 0, s3 = 0;
    for (int k : used) {
      s2 += (fo.m[static_cast<size_t>(k)] - c2).squaredNorm();
      Eigen::Vector3d q = Rc * (P.col(k) - c3);
      s3 += q.head<2>().squaredNorm();  // spread across the viewing direction
    }
    const double focal = 0.5 * (cam.fx + cam.fy);
    const double depth = s2 > 1e-9 ? focal * std::sqrt(s3 / s2) : 4000.0;
    const Eigen::Vector3d ray((c2.x() - cam.cx) / cam.fx, (c2.y() - cam.cy) / cam.fy, 1.0);
    const Eigen::Vector3d centre_world = Rc.transpose() * (depth * ray - cam.camera_t_world);
    GlobalFit g;
    g.Q = Q;
    g.z = centre_world - c3;
    return g;
  }

  Eigen::Vector3d body_up(const Eigen::VectorXd& pose_block) {
    const SkeletonKeypoints kp = resolve_keypoints(prior_.skeleton());
    FrameVars v;
    std::vector<int> joints(static_cast<size_t>(prior_.skeleton().num_joints()));
    std::iota(joints.begin(), joints.end(), 0);
    costs::FrameKinematics kin(body_, joints, &v.Q);
    kin.update(v.z, v.phi, pose_block.data(), false);
    const Eigen::Matrix3Xd& P = kin.positions();
    Eigen::Vector3d top = Eigen::Vector3d::Zero(), bottom = Eigen::Vector3d::Zero();
    int nt = 0, nb = 0;
    for (Keypoint k : {Keypoint::Head, Keypoint::Neck})
      if (kp.has(k)) top += P.col(kp[k]), ++nt;
    for (Keypoint k : {Keypoint::LeftAnkle, Keypoint::RightAnkle, Keypoint::LeftToe, Keypoint::RightToe})
      if (kp.has(k)) bottom += P.col(kp[k]), ++nb;
    if (nt == 0 || nb == 0) return Eigen::Vector3d::UnitY();
    const Eigen::Vector3d up = top / nt - bottom / nb;
    return up.norm() > 1e-6 ? Eigen::Vector3d(up.normalized()) : Eigen::Vector3d::UnitY();
  }

  void initialise_first_window(int W) {
    if (opt_.initial_motion) {
      initialise_from_motion(*opt_.initial_motion, W);
      return;
    }
    const FrameObservations& f0 = obs_of(0);
    if (f0.size() < 3)
      throw InvalidArgument("track: the first frame has " + std::to_string(f0.size()) +
                            " observed joints of the tracked skeleton; the automatic initialisation needs at least 3");
    const Eigen::MatrixXd& poses = prior_.init_poses;
    const int N = static_cast<int>(poses.rows());
    std::vector<int> candidates;
    const int n_cand = std::min(N, opt_.init_candidates);
    for (int i = 0; i < n_cand; ++i) candidates.push_back(static_cast<int>(std::lround(i * (N - 1.0) / std::max(1, n_cand - 1))));
    auto block_of = [&](int c) -> Eigen::VectorXd {
      if (mean_pose_) return prior_.init_latents.row(c).transpose();
      return poses.row(c).transpose();
    };
    // Stage 1: full facing search on a dozen candidates. Up: the cameras' mean -y axis.
    const Eigen::Vector3d up = world_up(opt_.world_up, views_);
    GlobalFit best;
    int best_c = candidates.front();
    const int stride = std::max(1, static_cast<int>(candidates.size()) / 12);
    for (size_t ci = 0; ci < candidates.size(); ci += static_cast<size_t>(stride)) {
      const Eigen::VectorXd pb = block_of(candidates[ci]);
      const Eigen::Matrix3d align = Eigen::Quaterniond::FromTwoVectors(body_up(pb), up).toRotationMatrix();
      for (int k = 0; k < 8; ++k) {
        const Eigen::Matrix3d Q = Eigen::AngleAxisd(k * M_PI / 4, up).toRotationMatrix() * align;
        GlobalFit g = start_for_rotation(pb, f0, Q);
        fit_global(pb, f0, &g, 25);
        if (g.cost < best.cost) {
          best = g;
          best_c = candidates[ci];
        }
      }
    }
    // Stage 2: every candidate from the best global pose.
    std::vector<GlobalFit> fits(candidates.size());
    for (size_t ci = 0; ci < candidates.size(); ++ci) {
      GlobalFit g = best;
      g.cost = std::numeric_limits<double>::infinity();
      fit_global(block_of(candidates[ci]), f0, &g, 15);
      fits[ci] = g;
      if (g.cost < best.cost) {
        best = g;
        best_c = candidates[ci];
      }
    }
    // Frames 0..W-1: the candidate that best projects with the frame-0 global pose (ch. 5.2.3).
    for (int s = 0; s < W; ++s) {
      FrameVars& v = vars_[static_cast<size_t>(s)];
      int chosen = best_c;
      if (s > 0 && obs_of(s).size() > 0) {
        double best_err = std::numeric_limits<double>::infinity();
        for (int c : candidates) {
          const double e = projection_cost(block_of(c), obs_of(s), best);
          if (e < best_err) {
            best_err = e;
            chosen = c;
          }
        }
      }
      for (int i = 0; i < 3; ++i) v.z[i] = best.z[i];
      v.Q = best.Q;
      v.y = poses.row(chosen).transpose();
      if (d_ > 0) v.x = prior_.init_latents.row(chosen).transpose();
      if (mean_pose_) v.y = pose_of(v);
      v.initialized = true;
    }
  }

  double projection_cost(const Eigen::VectorXd& pose_block, const FrameObservations& fo, const GlobalFit& g) {
    FrameVars v;
    for (int i = 0; i < 3; ++i) v.z[i] = g.z[i];
    v.Q = g.Q;
    costs::FrameKinematics kin(body_, fo.joints, &v.Q);
    if (!kin.update(v.z, v.phi, pose_block.data(), false)) return std::numeric_limits<double>::infinity();
    double sum = 0;
    for (int k = 0; k < fo.size(); ++k)
      sum += (camera_of(fo, k).project(kin.positions().col(k)) - fo.m[static_cast<size_t>(k)]).squaredNorm();
    return sum;
  }

  void initialise_from_motion(const Motion& truth_in, int W) {
    const Skeleton& target = prior_.skeleton();
    Motion truth = canonicalize_root(truth_in);
    if (truth.skeleton.num_dofs() != target.num_dofs() || truth.skeleton.num_joints() != target.num_joints())
      truth = transfer_to_skeleton(truth, target);
    const Kinematics fk(target);
    std::vector<Eigen::Isometry3d> T;
    for (int s = 0; s < W; ++s) {
      const int f = tracked_[static_cast<size_t>(s)];
      if (f >= truth.num_frames()) throw InvalidArgument("track: the initial motion has fewer frames than the window");
      const Eigen::VectorXd dofs = truth.frame(f);
      fk.forward(dofs, &T);
      FrameVars& v = vars_[static_cast<size_t>(s)];
      for (int i = 0; i < 3; ++i) v.z[i] = T[0].translation()[i];
      v.Q = T[0].linear();
      const Eigen::VectorXd* prev = s > 0 ? &vars_[static_cast<size_t>(s - 1)].y : nullptr;
      v.y = prior_.layout->encode(dofs, prev);
      if (prior_.pose) {
        const int nearest = prior_.pose->nearest_training_pose(v.y);
        const Eigen::VectorXd x0 = prior_.pose->latent_positions().row(nearest).transpose();
        v.x = prior_.pose->fit_latent(v.y, x0).x;
        if (mean_pose_) v.y = pose_of(v);
      }
      v.initialized = true;
    }
  }

  const TrackingPrior& prior_;
  const costs::BodyModel& body_;
  std::span<const ObservationSequence> views_;
  const ObservationSequence& obs_;
  const TrackerOptions& opt_;
  const std::vector<const FrameObservations*>& observations_;
  std::span<const int> tracked_;
  std::vector<FrameVars>& vars_;
  bool mean_pose_;
  int d_;
  std::unique_ptr<gp::PosePrior::Workspace> pose_ws_;
};

}  // namespace

void initialise_first_window(const InitProblem& problem, int W, std::vector<FrameVars>* vars) {
  Initialiser(problem, vars).run(W);
}

}  // namespace priortrack::detail
