#include "priortrack/track/evaluation.h"

#include "priortrack/body/proportions.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "priortrack/body/joint_sets.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"

namespace priortrack {

bool EvaluationOptions::IsValid(std::string* error) const {
  if (first_frame < 0) return invalid_option(error, "first_frame must be >= 0, found " + std::to_string(first_frame));
  if (last_frame >= 0 && last_frame < first_frame)
    return invalid_option(error, "last_frame must be < 0 (the end) or >= first_frame (" + std::to_string(first_frame) +
                                     "), found " + std::to_string(last_frame));
  return true;
}

Evaluation evaluate_motion(const Motion& truth, const Motion& result, const EvaluationOptions& options) {
  if (std::string why; !options.IsValid(&why)) throw InvalidArgument("evaluate: " + why);
  truth.validate();
  result.validate();
  if (result.num_frames() > truth.num_frames())
    throw InvalidArgument("evaluation: the result '" + result.source + "' has " + std::to_string(result.num_frames()) +
                          " frames, the truth '" + truth.source + "' only " + std::to_string(truth.num_frames()));
  const SkeletonKeypoints kt = resolve_keypoints(truth.skeleton), kr = resolve_keypoints(result.skeleton);
  Evaluation e;
  std::vector<int> jt, jr;
  for (Keypoint k : all_keypoints()) {
    if (kt.has(k) && kr.has(k) && k != Keypoint::Pelvis) {
      e.joints.emplace_back(keypoint_name(k));
      jt.push_back(kt[k]);
      jr.push_back(kr[k]);
    }
  }
  if (jt.empty())
    throw InvalidArgument("evaluation: skeletons '" + truth.skeleton.name + "' and '" + result.skeleton.name + "' share no keypoint");
  const int root_t = kt.has(Keypoint::Pelvis) ? kt[Keypoint::Pelvis] : 0;
  const int root_r = kr.has(Keypoint::Pelvis) ? kr[Keypoint::Pelvis] : 0;
  jt.push_back(root_t);
  jr.push_back(root_r);

  // 2D: columns of the observations that the result skeleton has.
  std::vector<std::pair<int, int>> obs_cols;  // (column, result joint)
  if (options.observations) {
    const auto keys = options.observations->keypoints();
    for (size_t c = 0; c < keys.size(); ++c)
      if (keys[c] && kr.has(*keys[c])) obs_cols.emplace_back(static_cast<int>(c), kr[*keys[c]]);
  }
  std::vector<int> result_2d_joints;
  for (const auto& [c, j] : obs_cols) result_2d_joints.push_back(j);

  // Angles: shared rotation DOF names outside the root joint.
  std::vector<std::pair<int, int>> angle_dofs;
  for (int d = 0; d < result.skeleton.num_dofs(); ++d) {
    const auto [joint, channel] = result.skeleton.dof_owner(d);
    if (joint == 0 || !is_rotation(result.skeleton.joint(joint).channels[static_cast<size_t>(channel)])) continue;
    const int dt = truth.skeleton.find_dof(result.skeleton.dof_name(d));
    if (dt >= 0 && truth.skeleton.dof_owner(dt).first != 0) angle_dofs.emplace_back(dt, d);
  }
  e.angle_dofs = static_cast<int>(angle_dofs.size());

  const int first = std::max(0, options.first_frame);
  const int last = options.last_frame < 0 ? result.num_frames() : std::min(options.last_frame, result.num_frames());
  if (last <= first) throw InvalidArgument("evaluation: empty frame range");
  const Kinematics fkt(truth.skeleton), fkr(result.skeleton);
  FkWorkspace wst, wsr;
  Eigen::Matrix3Xd pt, pr, p2;
  std::vector<double> all_errors;
  e.per_joint_mm.assign(e.joints.size(), 0.0);
  double reproj_sum = 0.0, angle_sum = 0.0, world_sum = 0.0, root_sum = 0.0, procrustes_sum = 0.0;
  double depth_sum = 0.0, plane_sum = 0.0;
  long reproj_n = 0, angle_n = 0;
  const PinholeCamera* camera = options.observations ? &options.observations->camera : nullptr;
  const Eigen::Vector3d eye = camera ? camera->center_world() : Eigen::Vector3d::Zero();
  if (camera) e.per_joint_depth_mm.assign(e.joints.size(), 0.0);
  for (int f = first; f < last; ++f) {
    fkt.positions(truth.frames.row(f).transpose(), jt, &wst, &pt);
    fkr.positions(result.frames.row(f).transpose(), jr, &wsr, &pr);
    const Eigen::Vector3d ot = pt.col(pt.cols() - 1), orr = pr.col(pr.cols() - 1);
    FrameError fe;
    world_sum += (ot - orr).norm();
    root_sum += (ot - orr).norm();
    for (size_t k = 0; k < e.joints.size(); ++k) {
      world_sum += (pt.col(static_cast<Eigen::Index>(k)) - pr.col(static_cast<Eigen::Index>(k))).norm();
      const Eigen::Vector3d d = (pr.col(static_cast<Eigen::Index>(k)) - orr) - (pt.col(static_cast<Eigen::Index>(k)) - ot);
      const double err = d.norm();
      if (camera) {
        const Eigen::Vector3d ray = pt.col(static_cast<Eigen::Index>(k)) - eye;
        const double len = ray.norm();
        const double along = len > 0 ? d.dot(ray) / len : 0.0;
        depth_sum += std::abs(along);
        e.per_joint_depth_mm[k] += std::abs(along);
        plane_sum += std::sqrt(std::max(0.0, d.squaredNorm() - along * along));
      }
      all_errors.push_back(err);
      e.per_joint_mm[k] += err;
      fe.mpjpe_mm += err;
      fe.max_mm = std::max(fe.max_mm, err);
    }
    fe.mpjpe_mm /= static_cast<double>(e.joints.size());
    {  // Procrustes: the similarity that best maps the result's joints (pelvis included) onto the truth's.
      const Eigen::Matrix4d T = Eigen::umeyama(pr, pt, true);
      const Eigen::Matrix3Xd aligned = (T.topLeftCorner<3, 3>() * pr).colwise() + T.topRightCorner<3, 1>();
      double s = 0.0;
      for (size_t k = 0; k < e.joints.size(); ++k)
        s += (aligned.col(static_cast<Eigen::Index>(k)) - pt.col(static_cast<Eigen::Index>(k))).norm();
      procrustes_sum += s;
    }
    if (!obs_cols.empty() && f < options.observations->num_frames()) {
      const ObservationSequence& obs = *options.observations;
      fkr.positions(result.frames.row(f).transpose(), result_2d_joints, &wsr, &p2);
      double sum = 0.0;
      int n = 0;
      for (size_t i = 0; i < obs_cols.size(); ++i) {
        const int c = obs_cols[i].first;
        Eigen::Vector2d target;
        if (obs.clean_u) target << (*obs.clean_u)(f, c), (*obs.clean_v)(f, c);
        else if (obs.observed(f, c)) target << obs.u(f, c), obs.v(f, c);
        else continue;
        const Eigen::Vector3d p = p2.col(static_cast<Eigen::Index>(i));
        if (!obs.camera.in_front(p, 1.0)) continue;
        sum += (obs.camera.project(p) - target).norm();
        ++n;
      }
      if (n > 0) {
        fe.reproj_px = sum / n;
        reproj_sum += sum;
        reproj_n += n;
      }
    }
    if (!angle_dofs.empty()) {
      double sum = 0.0;
      for (const auto& [dt, dr] : angle_dofs) sum += std::abs(wrap_angle(truth.frames(f, dt) - result.frames(f, dr)));
      fe.angle_rad = sum / static_cast<double>(angle_dofs.size());
      angle_sum += sum;
      angle_n += static_cast<long>(angle_dofs.size());
    }
    e.per_frame.push_back(fe);
  }
  e.frames = last - first;
  e.world_mpjpe_mm = world_sum / (static_cast<double>(e.frames) * static_cast<double>(e.joints.size() + 1));
  e.root_mm = root_sum / static_cast<double>(e.frames);
  {
    const auto lt = segment_lengths(truth.skeleton), lr = segment_lengths(result.skeleton);
    for (int k = 0; k < kNumBodySegments; ++k)
      if (lt[static_cast<size_t>(k)] > 0 && lr[static_cast<size_t>(k)] > 0)
        e.segments.push_back({std::string(segment_name(static_cast<BodySegment>(k))), lt[static_cast<size_t>(k)],
                              lr[static_cast<size_t>(k)]});
  }
  for (auto& v : e.per_joint_mm) v /= e.frames;
  const double joint_frames = static_cast<double>(e.frames) * static_cast<double>(e.joints.size());
  e.procrustes_mm = procrustes_sum / joint_frames;
  if (camera) {
    e.depth_mm = depth_sum / joint_frames;
    e.image_plane_mm = plane_sum / joint_frames;
    for (auto& v : e.per_joint_depth_mm) v /= e.frames;
  }
  double sum = 0.0;
  for (double v : all_errors) sum += v;
  e.mpjpe_mm = sum / static_cast<double>(all_errors.size());
  std::vector<double> sorted = all_errors;
  std::sort(sorted.begin(), sorted.end());
  const size_t n = sorted.size();
  e.median_mm = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  e.min_mm = sorted.front();
  e.max_mm = sorted.back();
  if (reproj_n) e.reproj_px = reproj_sum / static_cast<double>(reproj_n);
  if (angle_n) e.angle_rad = angle_sum / static_cast<double>(angle_n);
  return e;
}

std::string evaluation_csv(const Evaluation& e) {
  std::ostringstream out;
  out.precision(8);
  out << "frame,mpjpe_mm,max_mm,reproj_px,angle_rad\n";
  for (size_t f = 0; f < e.per_frame.size(); ++f) {
    const FrameError& fe = e.per_frame[f];
    out << f << "," << fe.mpjpe_mm << "," << fe.max_mm << ",";
    if (fe.reproj_px) out << *fe.reproj_px;
    out << ",";
    if (fe.angle_rad) out << *fe.angle_rad;
    out << "\n";
  }
  return out.str();
}

std::string evaluation_json(const Evaluation& e) {
  nlohmann::json j;
  j["mpjpe_mm"] = e.mpjpe_mm;
  j["median_mm"] = e.median_mm;
  j["min_mm"] = e.min_mm;
  j["max_mm"] = e.max_mm;
  j["reproj_px"] = e.reproj_px ? nlohmann::json(*e.reproj_px) : nlohmann::json(nullptr);
  j["angle_rad"] = e.angle_rad ? nlohmann::json(*e.angle_rad) : nlohmann::json(nullptr);
  j["angle_dofs"] = e.angle_dofs;
  j["frames"] = e.frames;
  j["joints"] = e.joints;
  j["per_joint_mm"] = e.per_joint_mm;
  j["world_mpjpe_mm"] = e.world_mpjpe_mm;
  j["root_mm"] = e.root_mm;
  j["procrustes_mm"] = e.procrustes_mm;
  j["depth_mm"] = e.depth_mm ? nlohmann::json(*e.depth_mm) : nlohmann::json(nullptr);
  j["image_plane_mm"] = e.image_plane_mm ? nlohmann::json(*e.image_plane_mm) : nlohmann::json(nullptr);
  j["per_joint_depth_mm"] = e.per_joint_depth_mm;
  nlohmann::json segs = nlohmann::json::object();
  for (const SegmentError& s : e.segments)
    segs[s.name] = {{"truth_mm", s.truth_mm}, {"result_mm", s.result_mm}, {"error_mm", s.result_mm - s.truth_mm}};
  j["segments"] = segs;
  return j.dump(2);
}

}  // namespace priortrack
