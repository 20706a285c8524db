#include "priortrack/pca/motion_database.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "priortrack/motion/parameterization.h"
#include "priortrack/motion/resample.h"
#include "priortrack/motion/root_statistics.h"

namespace priortrack::pca {

namespace {

std::string name_of(const MotionSource& s) { return s.name.empty() ? s.motion.source : s.name; }

// world_T_root of a DOF vector (root: parent -1).
Eigen::Isometry3d root_pose(const Skeleton& skeleton, const Eigen::VectorXd& dofs) {
  const Joint& r = skeleton.joint(0);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r.dof_frame * joint_dof_rotation(r, dofs.data() + r.first_dof) * r.dof_frame.transpose();
  t.translation() = r.offset + joint_translation(r, dofs.data() + r.first_dof);
  return t;
}

std::string structure_mismatch(const Skeleton& a, const Skeleton& b) {
  if (a.num_joints() != b.num_joints())
    return std::to_string(a.num_joints()) + " joints versus " + std::to_string(b.num_joints());
  for (int j = 0; j < a.num_joints(); ++j)
    if (a.joint(j).name != b.joint(j).name)
      return "joint " + std::to_string(j) + " '" + a.joint(j).name + "' versus '" + b.joint(j).name + "'";
  if (a.num_dofs() != b.num_dofs()) return std::to_string(a.num_dofs()) + " DOFs versus " + std::to_string(b.num_dofs());
  for (int d = 0; d < a.num_dofs(); ++d)
    if (a.dof_name(d) != b.dof_name(d)) return "DOF '" + a.dof_name(d) + "' versus '" + b.dof_name(d) + "'";
  return {};
}

Eigen::Vector4d quaternion_wxyz(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return {q.w(), q.x(), q.y(), q.z()};
}

// Phases in (0, 1) where the signed ankle separation of the segment changes sign, as
// (left-to-right crossing, right-to-left crossing); NaN where none was found.
std::pair<double, double> separation_crossings(const GaitSignals& g, int first_frame, const TimeWarp& warp) {
  double down = std::nan(""), up = std::nan("");
  const Eigen::VectorXd& s = g.separation_mm;
  const int a = std::max(0, static_cast<int>(std::ceil(warp.first_frame())) - first_frame);
  const int b = std::min(static_cast<int>(s.size()) - 1, static_cast<int>(std::floor(warp.last_frame())) - first_frame);
  for (int i = a; i < b; ++i) {
    if ((s[i] > 0) == (s[i + 1] > 0)) continue;
    const double frac = s[i] / (s[i] - s[i + 1]);
    const double mu = warp.phase_at(first_frame + i + frac);
    if (s[i] > 0 && std::isnan(down)) down = mu;
    if (s[i] <= 0 && std::isnan(up)) up = mu;
  }
  return {down, up};
}

}  // namespace

std::string_view motion_kind_name(MotionKind kind) noexcept { return kind == MotionKind::Cyclic ? "cyclic" : "acyclic"; }

bool MotionDatabaseOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (samples < 3) return fail("samples (M) must be at least 3, found " + std::to_string(samples));
  if (parameterization == Parameterization::Positions)
    return fail("the PCA motion model needs an angular parameterization: " + positions_not_decodable_reason());
  if (!(constant_tolerance >= 0)) return fail("constant_tolerance must be >= 0");
  std::string why;
  if (!cycles.IsValid(&why)) return fail("cycle options: " + why);
  return true;
}

std::vector<std::vector<double>> find_segments(const MotionSource& source, MotionKind kind, const CycleOptions& cycles) {
  const Motion& m = source.motion;
  std::vector<std::vector<double>> out;
  if (m.num_frames() < 2) return out;
  if (kind == MotionKind::Acyclic) {
    std::vector<double> keys = source.key_frames;
    if (keys.empty()) keys = {0.0, static_cast<double>(m.num_frames() - 1)};
    for (size_t i = 0; i < keys.size(); ++i) {
      if (!(keys[i] >= 0 && keys[i] <= m.num_frames() - 1) || (i > 0 && !(keys[i] > keys[i - 1])))
        throw InvalidArgument(name_of(source) + ": key frames must increase strictly within [0, " +
                              std::to_string(m.num_frames() - 1) + "], found " + std::to_string(keys[i]) +
                              " at position " + std::to_string(i));
    }
    if (keys.size() < 2) throw InvalidArgument(name_of(source) + ": expected at least 2 key frames, found 1");
    out.push_back(keys);
    return out;
  }
  std::vector<GaitCycle> found;
  if (!source.key_frames.empty()) found = cycles_from_key_frames(source.key_frames, m.num_frames());
  else found = detect_cycles(m, cycles).cycles;
  for (const GaitCycle& c : found) {
    const double a = source.key_frames.empty() ? c.start_position : c.start;
    const double b = source.key_frames.empty() ? c.end_position : c.end;
    const double lo = std::clamp(a, 0.0, m.num_frames() - 1.0), hi = std::clamp(b, 0.0, m.num_frames() - 1.0);
    if (hi > lo + 1.0) out.push_back({lo, hi});
  }
  return out;
}

Eigen::MatrixXd encode_segment(const Motion& motion, const std::vector<double>& key_frames, const PoseLayout& layout,
                               int samples) {
  const ResampledMotion r = resample(motion, TimeWarp(key_frames), samples);
  return layout.encode(r.motion);
}

PoseLayout layout_for_skeleton(const PoseLayout& layout, const Skeleton& skeleton) {
  return PoseLayout::from_json_string(layout.to_json_string(), skeleton, "pose layout for skeleton '" + skeleton.name + "'");
}

MotionDatabase build_motion_database(const std::vector<MotionSource>& sources, const MotionDatabaseOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InvalidArgument("motion database: " + why);
  if (sources.empty()) throw InvalidArgument("motion database: expected at least one motion, found none");
  const Skeleton& reference = sources.front().motion.skeleton;
  for (const MotionSource& s : sources) {
    s.motion.validate();
    if (const std::string d = structure_mismatch(reference, s.motion.skeleton); !d.empty())
      throw InvalidArgument("motion database: '" + name_of(s) + "' has a different skeleton structure than '" +
                            name_of(sources.front()) + "' (" + d + "); build one database per skeleton family");
  }
  const int m = options.samples;

  // 1. Segments, resampled DOF frames.
  struct Piece {
    int source = 0;
    std::vector<double> keys;
    ResampledMotion resampled;
  };
  std::vector<Piece> pieces;
  std::string tried;
  for (size_t i = 0; i < sources.size(); ++i) {
    const auto segments = find_segments(sources[i], options.kind, options.cycles);
    tried += (i ? ", " : "") + name_of(sources[i]) + " (" + std::to_string(segments.size()) + ")";
    for (const auto& keys : segments)
      pieces.push_back({static_cast<int>(i), keys, resample(sources[i].motion, TimeWarp(keys), m)});
  }
  if (pieces.empty())
    throw InvalidArgument("motion database: no " + std::string(motion_kind_name(options.kind)) +
                          " segment found in any motion (segments per motion: " + tried + ")");

  // 2. Layout fitted on all resampled poses (drops the constant entries, ch. 5.1.2).
  PoseLayoutOptions lo;
  lo.parameterization = options.parameterization;
  lo.include_root = false;
  PoseLayout layout(reference, lo);
  std::vector<Eigen::MatrixXd> full_rows;
  Eigen::Index total = 0;
  for (const Piece& p : pieces) {
    const PoseLayout own = layout_for_skeleton(layout, sources[static_cast<size_t>(p.source)].motion.skeleton);
    full_rows.push_back(own.encode_full(p.resampled.motion));
    total += full_rows.back().rows();
  }
  Eigen::MatrixXd all(total, layout.full_size());
  Eigen::Index row = 0;
  for (const auto& f : full_rows) {
    all.middleRows(row, f.rows()) = f;
    row += f.rows();
  }
  layout.fit(all, options.constant_tolerance);
  const int d = layout.size();
  if (d == 0) throw InvalidArgument("motion database: every joint-angle entry is constant over the training poses");

  MotionDatabase db{layout, options, Eigen::MatrixXd(static_cast<Eigen::Index>(pieces.size()), static_cast<Eigen::Index>(m) * d),
                    {}, {}, detect_up_axis(sources.front().motion), {}};
  db.root.position = Eigen::MatrixXd::Zero(m, 3);
  db.root.rotation = Eigen::MatrixXd::Zero(m, 4);
  double sum_down = 0, sum_up = 0;
  int n_down = 0, n_up = 0;
  std::vector<std::optional<GaitSignals>> signals(sources.size());

  for (size_t i = 0; i < pieces.size(); ++i) {
    const Piece& p = pieces[i];
    const MotionSource& src = sources[static_cast<size_t>(p.source)];
    const Motion& motion = src.motion;
    // Poses: reduced rows via the source's own layout copy, flattened pose-major (eq. 4.1).
    const Eigen::MatrixXd rows = layout.reduce_rows(full_rows[i]);
    for (int n = 0; n < m; ++n) db.vectors.row(static_cast<Eigen::Index>(i)).segment(static_cast<Eigen::Index>(n) * d, d) = rows.row(n);

    MotionVectorInfo info;
    info.source = name_of(src);
    info.label = src.label;
    info.source_index = p.source;
    info.key_frames = p.keys;
    info.duration_s = (p.keys.back() - p.keys.front()) * motion.frame_time;
    info.leg_length_mm = leg_length(motion.skeleton).mean_mm;
    const Eigen::Vector3d up = detect_up_axis(motion);
    const WalkingSpeed ws = walking_speed(motion, p.keys.front(), p.keys.back(), up, info.leg_length_mm,
                                          options.speed_normalization);
    info.speed_mm_per_s = ws.speed_mm_per_s;
    info.normalized_speed = ws.normalized;
    info.parameter_given = src.parameter.has_value();
    info.parameter = src.parameter.value_or(ws.normalized);
    db.info.push_back(info);

    // Root trajectory relative to the segment start, in its heading frame, in leg lengths.
    const Eigen::Isometry3d t0 = root_pose(motion.skeleton, p.resampled.motion.frame(0));
    const Eigen::Matrix3d h0 = heading_R_world(t0.linear(), up);
    Eigen::Vector4d previous = quaternion_wxyz(h0 * t0.linear());
    for (int n = 0; n < m; ++n) {
      const Eigen::Isometry3d tn = root_pose(motion.skeleton, p.resampled.motion.frame(n));
      db.root.position.row(n) += (h0 * (tn.translation() - t0.translation()) / info.leg_length_mm).transpose();
      Eigen::Vector4d q = quaternion_near(quaternion_wxyz(h0 * tn.linear()), previous);
      if (i > 0) q = quaternion_near(q, db.root.rotation.row(n).transpose());
      db.root.rotation.row(n) += q.transpose();
      previous = q;
    }
    db.root.start_height += up.dot(t0.translation()) / info.leg_length_mm;

    if (options.kind == MotionKind::Cyclic) {
      try {
        auto& g = signals[static_cast<size_t>(p.source)];
        if (!g) g = gait_signals(motion);
        const auto [down, upc] = separation_crossings(*g, 0, TimeWarp(p.keys));
        if (!std::isnan(down)) sum_down += down, ++n_down;
        if (!std::isnan(upc)) sum_up += upc, ++n_up;
      } catch (const InvalidArgument&) {
        // A skeleton without named legs has no ankle separation: the phases stay unknown.
      }
    }
  }
  const double count = static_cast<double>(pieces.size());
  db.root.position /= count;
  for (int n = 0; n < m; ++n) db.root.rotation.row(n).normalize();
  db.root.start_height /= count;
  if (n_down > 0 && n_up > 0) db.legs_together_phases = {sum_down / n_down, sum_up / n_up};
  // The root statistics of the sources that gave segments, at one frame rate.
  // With every frame's pose in the layout: the up vector given the pose.
  std::vector<Motion> rate_motions;
  std::vector<Eigen::MatrixXd> rate_poses;
  Eigen::Index rate_frames = 0;
  std::vector<char> used(sources.size(), 0);
  for (const Piece& p : pieces) used[static_cast<size_t>(p.source)] = 1;
  for (size_t i = 0; i < sources.size(); ++i) {
    if (!used[i]) continue;
    const Motion& motion = sources[i].motion;
    if (rate_motions.empty()) db.root_statistics_frame_time = motion.frame_time;
    if (std::abs(motion.frame_time - db.root_statistics_frame_time) <= 0.01 * db.root_statistics_frame_time) {
      rate_motions.push_back(motion);
      rate_poses.push_back(layout.reduce_rows(layout_for_skeleton(layout, motion.skeleton).encode_full(motion)));
      rate_frames += rate_poses.back().rows();
    }
  }
  Eigen::MatrixXd poses(rate_frames, d);
  Eigen::Index at = 0;
  for (const Eigen::MatrixXd& p : rate_poses) {
    poses.middleRows(at, p.rows()) = p;
    at += p.rows();
  }
  nlohmann::json members = nlohmann::json::object();
  for (const auto& [key, text] : root_statistics_members(rate_motions, db.up, poses)) members[key] = nlohmann::json::parse(text);
  db.root_statistics = members.dump();  // the canonical form (sorted keys), as the model file gives it back
  return db;
}

EncodedMotion encode_motion(const MotionSource& source, const PoseLayout& layout, const MotionDatabaseOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InvalidArgument("encode motion: " + why);
  const PoseLayout own = layout_for_skeleton(layout, source.motion.skeleton);
  const int m = options.samples, d = own.size();
  const auto segments = find_segments(source, options.kind, options.cycles);
  EncodedMotion out;
  out.vectors.resize(static_cast<Eigen::Index>(segments.size()), static_cast<Eigen::Index>(m) * d);
  const double leg = leg_length(source.motion.skeleton).mean_mm;
  const Eigen::Vector3d up = segments.empty() ? Eigen::Vector3d::UnitY() : detect_up_axis(source.motion);
  for (size_t i = 0; i < segments.size(); ++i) {
    const Eigen::MatrixXd rows = encode_segment(source.motion, segments[i], own, m);
    for (int n = 0; n < m; ++n) out.vectors.row(static_cast<Eigen::Index>(i)).segment(static_cast<Eigen::Index>(n) * d, d) = rows.row(n);
    MotionVectorInfo info;
    info.source = name_of(source);
    info.label = source.label;
    info.key_frames = segments[i];
    info.duration_s = (segments[i].back() - segments[i].front()) * source.motion.frame_time;
    info.leg_length_mm = leg;
    const WalkingSpeed ws =
        walking_speed(source.motion, segments[i].front(), segments[i].back(), up, leg, options.speed_normalization);
    info.speed_mm_per_s = ws.speed_mm_per_s;
    info.normalized_speed = ws.normalized;
    info.parameter_given = source.parameter.has_value();
    info.parameter = source.parameter.value_or(ws.normalized);
    out.info.push_back(info);
  }
  return out;
}

}  // namespace priortrack::pca
