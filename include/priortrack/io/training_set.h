// priortrack/io/training_set.h — the training sequences of a GP prior, from motion files.
//
// What `priortrack learn` (and the Python `priortrack.learn`) do with their motions before
// encoding them (io/model_context.h encode_training_motions):
//  1. every motion's root is canonicalised (io/convert.h canonicalize_root), so that the two
//     iClone root layouts give one pose vector;
//  2. a motion whose skeleton differs from the first one's (another subject with the same
//     joint names) is transferred onto the first one's skeleton (transfer_to_skeleton, largest
//     angular residual kept); all motions must have the same frame rate;
//  3. `cycles_only` keeps the detected complete gait cycles (motion/cycles.h), each run of
//     consecutive cycles one sequence; otherwise each motion is one sequence;
//  4. `subsample` k keeps frames 0, k, 2k, ... of each sequence (model rate = source rate / k);
//     every sequence must keep at least two poses.
// Errors are InvalidArgument naming the motion (its file argument) and what was expected.
//
//   TrainingSetOptions options;
//   options.subsample = 4;
//   const TrainingSet set = load_training_set({"07_01.amc", "07_02.amc"}, options);
//   std::vector<Motion> motions = set.motions();  // -> encode_training_motions
#pragma once
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "priortrack/body/skeleton.h"
#include "priortrack/io/bvh.h"
#include "priortrack/motion/motion.h"

namespace priortrack {

struct TrainingSetOptions {
  int subsample = 1;         ///< keep every k-th frame (>= 1)
  bool cycles_only = false;  ///< keep only the detected complete gait cycles
  std::string command = "learn";  ///< names the caller in error messages
  /// False (and why, in *error) for settings out of range.
  bool IsValid(std::string* error = nullptr) const;
};

/// One training sequence and where it came from.
struct TrainingSequence {
  std::string file;  ///< the argument (or name) of the motion it came from
  int start = 0;     ///< first source frame (in the loaded motion) and end (exclusive)
  int end = 0;
  Motion motion;     ///< subsampled, on the reference skeleton
};

struct TrainingSet {
  Skeleton skeleton;         ///< the first motion's (root-canonicalised) skeleton
  double source_fps = 0.0;   ///< rate of the input motions, Hz
  std::vector<TrainingSequence> sequences;
  double max_transfer_residual_rad = 0.0;   ///< largest residual of a skeleton transfer
  std::vector<std::string> transferred_files;
  /// The sequences' motions, in order.
  std::vector<Motion> motions() const;
};

/// True when both skeletons have the same joints, hierarchy, channels, offsets and DOF frames.
bool same_skeleton(const Skeleton& a, const Skeleton& b);

/// Steps 1-4 on motions already loaded; `names[i]` names motion i in the result and in errors
/// (empty: the motion's `source`).
TrainingSet make_training_set(const std::vector<Motion>& motions, const std::vector<std::string>& names,
                              const TrainingSetOptions& options);

/// Loads each FILE or FILE:START:END (io/motion_file.h load_motion; AMC skeletons found as the
/// CLI finds them unless `asf` is given), then make_training_set.
TrainingSet load_training_set(const std::vector<std::string>& files, const TrainingSetOptions& options,
                              const std::optional<std::filesystem::path>& asf = std::nullopt, const BvhReadOptions& bvh = {});

/// Mean horizontal root velocity (mm per model frame) along the first sequence's direction of
/// travel, with `up` the world up axis: `sample` moves the template root with it so that a
/// sampled walk does not walk in place. Zero when the root has no translation channels.
Eigen::Vector3d training_root_velocity(const TrainingSet& set, const Eigen::Vector3d& up);

}  // namespace priortrack
