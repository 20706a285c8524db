#include "priortrack/motion/motion.h"

#include <algorithm>

#include "priortrack/core/error.h"

namespace priortrack {

Motion Motion::slice(int start, int end) const {
  start = std::clamp(start, 0, num_frames());
  end = std::clamp(end, 0, num_frames());
  if (end <= start) {
    throw InvalidArgument((source.empty() ? std::string("motion") : source) + ": empty frame range [" +
                          std::to_string(start) + ", " + std::to_string(end) + ") of " +
                          std::to_string(num_frames()) + " frames");
  }
  Motion out;
  out.skeleton = skeleton;
  out.frame_time = frame_time;
  out.frames = frames.middleRows(start, end - start);
  out.source = source;
  return out;
}

void Motion::validate() const {
  const std::string where = source.empty() ? std::string("motion") : source;
  if (frames.cols() != skeleton.num_dofs()) {
    throw InvalidArgument(where + ": frames have " + std::to_string(frames.cols()) + " values, skeleton '" +
                          skeleton.name + "' expects " + std::to_string(skeleton.num_dofs()));
  }
  if (!(frame_time > 0) || !std::isfinite(frame_time)) throw InvalidArgument(where + ": frame time must be positive and finite");
  for (Eigen::Index f = 0; f < frames.rows(); ++f) {
    for (Eigen::Index c = 0; c < frames.cols(); ++c) {
      if (!std::isfinite(frames(f, c))) {
        throw InvalidArgument(where + ": frame " + std::to_string(f) + " DOF " + skeleton.dof_name(static_cast<int>(c)) +
                              " is not finite");
      }
    }
  }
}

}  // namespace priortrack
