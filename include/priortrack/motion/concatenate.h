// priortrack/motion/concatenate.h — one motion from several of the same skeleton, each part
// continuing where the previous one ended (for sequences of several activities, e.g. a walk,
// a jog and a jump, tracked with several priors: track/multi_prior.h).
//
// Every part after the first is moved rigidly: turned about the world `up` axis so that its
// first frame's root heading (motion/parameterization.h heading_R_world) equals the previous
// part's last heading, and shifted horizontally so that its first root position equals the
// previous part's last one (the height is kept). Parts must share the skeleton structure
// (joints and channels) and frame rate, and have a root with 3 translation and 3 rotation
// channels (io/convert.h canonicalize_root() gives that form). The skeleton of the first part
// is kept.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "priortrack/motion/motion.h"

namespace priortrack {

/// Throws InvalidArgument for no parts, different skeletons or rates, or an unsupported root.
Motion concatenate_motions(const std::vector<Motion>& parts, const Eigen::Vector3d& up = Eigen::Vector3d::UnitY());

}  // namespace priortrack
