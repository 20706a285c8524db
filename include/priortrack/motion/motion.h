// priortrack/motion/motion.h — a motion: a skeleton and a sequence of DOF vectors.
//
// Thesis ch. 4.1: "A motion is a temporal sequence of poses". Frames are stored row-major, one
// row per frame, columns in the skeleton's DOF order (see body/skeleton.h); rotations are in
// radians and translations in mm whatever the source file used.
#pragma once

#include <Eigen/Core>
#include <string>

#include "priortrack/body/skeleton.h"

namespace priortrack {

using FrameMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Motion {
  Skeleton skeleton;
  double frame_time = 1.0 / 120.0;  ///< seconds between frames
  FrameMatrix frames;               ///< num_frames x skeleton.num_dofs()
  std::string source;               ///< file the motion was read from (for messages)

  int num_frames() const noexcept { return static_cast<int>(frames.rows()); }
  double fps() const noexcept { return frame_time > 0 ? 1.0 / frame_time : 0.0; }
  double duration() const noexcept { return num_frames() * frame_time; }
  Eigen::VectorXd frame(int i) const { return frames.row(i).transpose(); }

  /// Frames [start, end) as a new motion (end exclusive, clamped to the motion). Throws
  /// InvalidArgument when the range is empty.
  Motion slice(int start, int end) const;

  /// Throws InvalidArgument (naming `source` and the frame) if the frame matrix has the wrong
  /// number of columns or holds a non-finite value.
  void validate() const;
};

}  // namespace priortrack
