#include "priortrack/pca/synthesis.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "pca/root_pose.h"
#include "priortrack/body/joint_sets.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "priortrack/motion/normalize.h"

namespace priortrack::pca {

namespace {

double leg_of(const MotionPca& model, const SynthesisOptions& o) {
  return o.leg_length_mm > 0 ? o.leg_length_mm : leg_length(model.skeleton()).mean_mm;
}

// Forward reference axis of the heading frame (motion/parameterization.h heading_R_world).
Eigen::Vector3d heading_axis(const Eigen::Vector3d& up) {
  Eigen::Index a = 0;
  up.cwiseAbs().maxCoeff(&a);
  const Eigen::Vector3d e = Eigen::Vector3d::Unit((a + 1) % 3);
  return (e - e.dot(up) * up).normalized();
}

}  // namespace

bool SynthesisOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (frames < 0) return fail("frames must be >= 0");
  if (!(frame_time >= 0) || !(duration_s >= 0) || !(leg_length_mm >= 0))
    return fail("frame_time, duration_s and leg_length_mm must be >= 0 (0 = from the model)");
  if (!std::isfinite(start_phase)) return fail("start_phase must be finite");
  if (advance_legs && !std::isfinite(*advance_legs)) return fail("advance_legs must be finite");
  return true;
}

RootPose mean_root_pose(const MotionPca& model, double mu, const SynthesisOptions& o) {
  const RootTrajectory& r = model.root_trajectory();
  const Eigen::Vector3d up = model.up().normalized();
  const double leg = leg_of(model, o);
  const int m = model.samples();
  const bool cyclic = model.kind() == MotionKind::Cyclic;
  const double k = cyclic ? std::floor(mu) : 0.0;
  const double u = cyclic ? mu - k : std::clamp(mu, 0.0, 1.0);
  const double f = u * (m - 1);
  const int a = std::min(static_cast<int>(std::floor(f)), m - 2);
  const double t = f - a;
  auto position = [&](int n, double s) -> Eigen::Vector3d {
    return (1 - s) * r.position.row(n).transpose() + s * r.position.row(n + 1).transpose();
  };
  Eigen::Vector3d p = position(a, t);
  Eigen::Vector3d end = r.position.row(m - 1).transpose();
  if (o.root == RootMotion::InPlace) {
    p = up * up.dot(p);
    end.setZero();
  } else if (o.advance_legs) {
    const Eigen::Vector3d end_h = end - up * up.dot(end);
    const Eigen::Vector3d dir = end_h.norm() > 1e-3 ? Eigen::Vector3d(end_h.normalized()) : heading_axis(up);
    const Eigen::Vector3d correction = *o.advance_legs * dir - end_h;
    p += u * correction;
    end += correction;
  }
  if (cyclic) end -= up * up.dot(end);  // cycles chain horizontally; the height repeats
  RootPose out;
  out.world_p_root = leg * (k * end + p + up * r.start_height);
  const Eigen::Quaterniond qa(r.rotation(a, 0), r.rotation(a, 1), r.rotation(a, 2), r.rotation(a, 3));
  const Eigen::Quaterniond qb(r.rotation(a + 1, 0), r.rotation(a + 1, 1), r.rotation(a + 1, 2), r.rotation(a + 1, 3));
  out.world_R_root = qa.normalized().slerp(t, qb.normalized()).toRotationMatrix();
  return out;
}

Motion synthesize_motion(const MotionPca& model, const Eigen::VectorXd& x, const SynthesisOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw InvalidArgument("synthesize motion: " + why);
  if (x.size() != model.dims())
    throw InvalidArgument("synthesize motion: expected " + std::to_string(model.dims()) + " coefficients, found " +
                          std::to_string(x.size()));
  const Skeleton& skeleton = model.skeleton();
  detail::require_free_root(skeleton, "synthesize motion");
  const double ft = o.frame_time > 0 ? o.frame_time : model.frame_time();
  const double duration = o.duration_s > 0 ? o.duration_s : model.mean_duration_s();
  const bool cyclic = model.kind() == MotionKind::Cyclic;
  int frames = o.frames;
  if (frames == 0) frames = std::max(2, static_cast<int>(std::lround(duration / ft)) + (cyclic ? 0 : 1));
  Motion out;
  out.skeleton = skeleton;
  out.frame_time = ft;
  out.source = "pca-motion synthesis";
  out.frames.resize(frames, skeleton.num_dofs());
  Eigen::VectorXd dofs = Eigen::VectorXd::Zero(skeleton.num_dofs()), pose;
  for (int t = 0; t < frames; ++t) {
    double mu = o.start_phase + t * ft / duration;  // eq. 4.21 with C = 1 / duration
    if (!cyclic) mu = std::min(mu, 1.0);
    model.pose_at(mu, x, &pose);
    dofs = model.layout().decode(pose, dofs);
    const RootPose g = mean_root_pose(model, mu, o);
    detail::set_root_dofs(skeleton, g.world_R_root, g.world_p_root, &dofs);
    out.frames.row(t) = dofs.transpose();
  }
  return out;
}

Plausibility check_plausibility(const Motion& motion, const Eigen::Vector3d& up_in, double tolerance) {
  const Skeleton& s = motion.skeleton;
  const Eigen::Vector3d up = up_in.normalized();
  Plausibility p;
  p.frames = motion.num_frames();
  const std::vector<Limit> limits = s.dof_limits();
  const int root_dofs = s.joint(0).num_dofs();
  std::vector<LimitViolation> per_dof;
  for (int d = root_dofs; d < s.num_dofs(); ++d) {
    if (!limits[static_cast<size_t>(d)].bounded()) continue;
    ++p.limited_dofs;
    const auto [j, c] = s.dof_owner(d);
    const bool rotation = is_rotation(s.joint(j).channels[static_cast<size_t>(c)]);
    const Limit& l = limits[static_cast<size_t>(d)];
    LimitViolation v{s.dof_name(d), 0, 0.0};
    for (int f = 0; f < motion.num_frames(); ++f) {
      double value = motion.frames(f, d);
      if (rotation && std::isfinite(l.lower) && std::isfinite(l.upper)) value = unwrap_near(value, 0.5 * (l.lower + l.upper));
      const double excess = std::max({l.lower - value, value - l.upper, 0.0});
      if (excess > tolerance) {
        ++v.frames;
        v.worst_rad = std::max(v.worst_rad, excess);
      }
    }
    if (v.frames > 0) {
      p.violating_values += v.frames;
      p.worst_violation = std::max(p.worst_violation, v.worst_rad);
      per_dof.push_back(v);
    }
  }
  std::sort(per_dof.begin(), per_dof.end(), [](const auto& a, const auto& b) { return a.worst_rad > b.worst_rad; });
  p.violations = per_dof;
  if (p.limited_dofs > 0 && p.frames > 0)
    p.violating_fraction = static_cast<double>(p.violating_values) / (static_cast<double>(p.limited_dofs) * p.frames);

  const SkeletonKeypoints k = resolve_keypoints(s);
  std::vector<int> feet;
  for (Keypoint f : {Keypoint::LeftAnkle, Keypoint::RightAnkle, Keypoint::LeftToe, Keypoint::RightToe})
    if (k.has(f)) feet.push_back(k[f]);
  if (feet.empty() || p.frames == 0) return p;
  const Kinematics fk(s);
  FkWorkspace ws;
  Eigen::Matrix3Xd pos;
  p.lowest_foot_min_mm = std::numeric_limits<double>::infinity();
  p.lowest_foot_max_mm = -std::numeric_limits<double>::infinity();
  p.highest_foot_max_mm = -std::numeric_limits<double>::infinity();
  for (int f = 0; f < p.frames; ++f) {
    fk.positions(motion.frame(f), feet, &ws, &pos);
    const Eigen::RowVectorXd h = up.transpose() * pos;
    p.lowest_foot_min_mm = std::min(p.lowest_foot_min_mm, h.minCoeff());
    p.lowest_foot_max_mm = std::max(p.lowest_foot_max_mm, h.minCoeff());
    p.highest_foot_max_mm = std::max(p.highest_foot_max_mm, h.maxCoeff());
  }
  return p;
}

}  // namespace priortrack::pca
