// Training sequences of a GP prior (io/training_set.h).
#include "priortrack/io/training_set.h"

#include <cmath>
#include <utility>

#include "priortrack/core/error.h"
#include "priortrack/io/convert.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/motion/cycles.h"
#include "priortrack/motion/resample.h"

namespace priortrack {
namespace {

// Runs of consecutive complete cycles as [start, end) frame ranges.
std::vector<std::pair<int, int>> cycle_runs(const CycleDetection& d) {
  std::vector<std::pair<int, int>> runs;
  for (const GaitCycle& c : d.cycles) {
    if (!runs.empty() && runs.back().second == c.start)
      runs.back().second = c.end;
    else
      runs.emplace_back(c.start, c.end);
  }
  return runs;
}

}  // namespace

std::vector<Motion> TrainingSet::motions() const {
  std::vector<Motion> out;
  out.reserve(sequences.size());
  for (const TrainingSequence& s : sequences) out.push_back(s.motion);
  return out;
}

bool same_skeleton(const Skeleton& a, const Skeleton& b) {
  if (a.num_joints() != b.num_joints() || a.num_dofs() != b.num_dofs()) return false;
  for (int i = 0; i < a.num_joints(); ++i) {
    const Joint &ja = a.joint(i), &jb = b.joint(i);
    if (ja.name != jb.name || ja.parent != jb.parent || ja.channels != jb.channels || ja.composition != jb.composition ||
        !ja.offset.isApprox(jb.offset, 1e-12) || !ja.dof_frame.isApprox(jb.dof_frame, 1e-12))
      return false;
  }
  return true;
}

bool TrainingSetOptions::IsValid(std::string* error) const {
  if (subsample < 1) return invalid_option(error, "subsample must be >= 1, found " + std::to_string(subsample));
  if (command.empty()) return invalid_option(error, "command (the caller named in messages) must not be empty");
  return true;
}

TrainingSet make_training_set(const std::vector<Motion>& motions, const std::vector<std::string>& names,
                              const TrainingSetOptions& options) {
  const std::string& cmd = options.command;
  if (std::string why; !options.IsValid(&why)) throw InvalidArgument((cmd.empty() ? std::string("training set") : cmd) + ": " + why);
  if (motions.empty()) throw InvalidArgument(cmd + ": expected at least one training motion, found none");
  if (!names.empty() && names.size() != motions.size())
    throw InvalidArgument(cmd + ": " + std::to_string(names.size()) + " names for " + std::to_string(motions.size()) +
                          " motions, expected one per motion");
  TrainingSet t;
  std::string first_name;
  for (size_t f = 0; f < motions.size(); ++f) {
    const std::string name = !names.empty() && !names[f].empty() ? names[f]
                             : !motions[f].source.empty()         ? motions[f].source
                                                                  : "motion " + std::to_string(f);
    if (motions[f].num_frames() < 1) throw InvalidArgument(cmd + ": " + name + " has no frames, expected at least 2");
    Motion m = canonicalize_root(motions[f]);
    if (f == 0) {
      t.skeleton = m.skeleton;
      t.source_fps = m.fps();
      first_name = name;
    } else {
      if (std::abs(m.fps() - t.source_fps) > 1e-6 * t.source_fps)
        throw InvalidArgument(cmd + ": " + name + " has " + std::to_string(m.fps()) + " frames per second, expected " +
                              std::to_string(t.source_fps) + " like " + first_name + " (resample the files to one rate first)");
      if (!same_skeleton(m.skeleton, t.skeleton)) {
        double residual = 0;
        m = transfer_to_skeleton(m, t.skeleton, &residual);
        t.max_transfer_residual_rad = std::max(t.max_transfer_residual_rad, residual);
        t.transferred_files.push_back(name);
      }
    }
    std::vector<std::pair<int, int>> ranges;
    if (options.cycles_only) {
      const CycleDetection d = detect_cycles(m);
      ranges = cycle_runs(d);
      if (ranges.empty())
        throw InvalidArgument(cmd + " --cycles-only: no complete gait cycle found in " + name + " (confidence " +
                              std::to_string(d.confidence) + ")");
    } else {
      ranges.emplace_back(0, m.num_frames());
    }
    for (const auto& [s, e] : ranges) {
      TrainingSequence seq;
      seq.file = name;
      seq.start = s;
      seq.end = e;
      seq.motion = subsample_motion(m.slice(s, e), options.subsample);
      if (seq.motion.num_frames() < 2)
        throw InvalidArgument(cmd + ": " + name + " frames [" + std::to_string(s) + ", " + std::to_string(e) + ") give " +
                              std::to_string(seq.motion.num_frames()) + " pose(s) after --subsample " +
                              std::to_string(options.subsample) + ", expected at least 2");
      t.sequences.push_back(std::move(seq));
    }
  }
  return t;
}

TrainingSet load_training_set(const std::vector<std::string>& files, const TrainingSetOptions& options,
                              const std::optional<std::filesystem::path>& asf, const BvhReadOptions& bvh) {
  if (std::string why; !options.IsValid(&why)) throw InvalidArgument("training set: " + why);
  if (files.empty()) throw InvalidArgument(options.command + ": expected motion files, found none");
  std::vector<Motion> motions;
  motions.reserve(files.size());
  for (const std::string& file : files) motions.push_back(load_motion(file, asf, bvh));
  return make_training_set(motions, files, options);
}

Eigen::Vector3d training_root_velocity(const TrainingSet& t, const Eigen::Vector3d& up) {
  if (t.skeleton.num_joints() == 0) return Eigen::Vector3d::Zero();
  const Joint& root = t.skeleton.joint(0);
  int pos[3] = {-1, -1, -1};
  for (int c = 0; c < root.num_dofs(); ++c) {
    if (root.channels[static_cast<size_t>(c)] == Channel::Xposition) pos[0] = root.first_dof + c;
    if (root.channels[static_cast<size_t>(c)] == Channel::Yposition) pos[1] = root.first_dof + c;
    if (root.channels[static_cast<size_t>(c)] == Channel::Zposition) pos[2] = root.first_dof + c;
  }
  if (pos[0] < 0 || pos[1] < 0 || pos[2] < 0) return Eigen::Vector3d::Zero();
  auto root_at = [&](const Motion& m, int i) {
    return Eigen::Vector3d(m.frames(i, pos[0]), m.frames(i, pos[1]), m.frames(i, pos[2]));
  };
  double travel = 0, steps = 0;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  for (size_t s = 0; s < t.sequences.size(); ++s) {
    const Motion& m = t.sequences[s].motion;
    Eigen::Vector3d d = root_at(m, m.num_frames() - 1) - root_at(m, 0);
    d -= d.dot(up) * up;
    travel += d.norm();
    steps += m.num_frames() - 1;
    if (s == 0 && d.norm() > 0) direction = d.normalized();
  }
  return steps > 0 ? Eigen::Vector3d(direction * (travel / steps)) : Eigen::Vector3d::Zero();
}

}  // namespace priortrack
