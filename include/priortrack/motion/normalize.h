// priortrack/motion/normalize.h — body size and walking speed normalisation, and the world up
// direction of a motion.
//
// Thesis 4.5.2.1: "Murray has shown that, for adults, relative angles for the hip, knee and
// ankle in the sagittal plane have very similar trajectories for the same value of normalized
// speed V, obtained by dividing the walking velocity v by the hip joint height H that
// represents the leg length. [...] We normalize the training motions by dividing the
// translation values of the humanoid root by the leg length of the captured subject."
// Thesis 4.5.4.1: to animate a subject i, "the root node translation is simply multiplied by
// the hip joint height H_i".
//
// Definitions used here (lengths in mm, time in s):
//   leg length L   = length of the hip -> knee -> ankle chain (sum of the rest offsets of the
//                    joints from the hip keypoint down to the ankle keypoint, body/joint_sets.h),
//                    averaged over both legs. Pose-independent, so it is well defined for
//                    skeletons whose rest pose is not a standing pose (iClone / CC BVH files).
//   hip height H   = height of the mid-hip point above the lowest point of the feet in a given
//                    (standing) pose, measured along the up direction. Needs a standing pose:
//                    the rest pose for CMU ASF / BVH skeletons, the T-pose frame of iClone files.
//   speed v        = horizontal displacement of the pelvis keypoint between two frames divided by
//                    the elapsed time (the up component removed). Treadmill captures give v ~ 0.
//   normalised speed (the motion parameter s of eq. 4.16-4.20 for walking and running):
//                    LegLengthsPerSecond (default, the thesis / Murray choice with H ~ L):
//                        V = v / L            [1/s]
//                    Froude (dimensionless, comparable across gravity-scaled gaits):
//                        V = v / sqrt(g L),   g = 9806.65 mm/s^2.
//   up direction   = the world axis (+-x, +-y or +-z) nearest to the mean direction from the
//                    ankles' midpoint to the head over the frames, from forward kinematics of the
//                    motion itself. CMU ASF data is +y up. The bundled iClone / CC files (both
//                    the RL_BoneRoot and the CC_Base_Hip layouts) are +y up once their frames
//                    are applied (frame 0 included), while their all-zero rest pose is not a
//                    standing pose at all (its head -> feet vector points along -y), so the
//                    rest pose is not trusted.
#pragma once

#include <Eigen/Core>

#include "priortrack/body/skeleton.h"
#include "priortrack/motion/motion.h"

namespace priortrack {

struct LegLength {
  double left_mm = 0;
  double right_mm = 0;
  double mean_mm = 0;  ///< (left + right) / 2
};

/// Hip -> ankle chain lengths of the skeleton. Throws InvalidArgument when a hip or ankle
/// keypoint is missing or the ankle does not descend from the hip.
LegLength leg_length(const Skeleton& skeleton);

/// Hip height (see above) in the pose `dofs`, along the unit vector `up` (mm).
double hip_height(const Skeleton& skeleton, const Eigen::VectorXd& dofs, const Eigen::Vector3d& up);

/// Up direction of frames [first_frame, end_frame) of a motion (end_frame < 0: to the end): the
/// signed world axis nearest the mean of the unit ankles-midpoint -> head vectors of the frames
/// (unit vectors, so that a few odd frames cannot dominate). An empty range falls back to the
/// single-pose estimate_up_axis() of body/camera.h on the rest pose.
Eigen::Vector3d detect_up_axis(const Motion& motion, int first_frame = 0, int end_frame = -1);

/// Copy of the motion with the translation channels of the root joint (joint 0) multiplied by
/// `factor`. normalize_root_translation divides by the leg length (root translation in leg
/// lengths, thesis 4.5.2.1); denormalize_root_translation multiplies by the leg length of the
/// subject to animate (thesis 4.5.4.1). Throw InvalidArgument for a non-positive length.
Motion scale_root_translation(const Motion& motion, double factor);
Motion normalize_root_translation(const Motion& motion, double leg_length_mm);
Motion denormalize_root_translation(const Motion& motion, double leg_length_mm);

enum class SpeedNormalization : unsigned char { LegLengthsPerSecond, Froude };

struct WalkingSpeed {
  double displacement_mm = 0;  ///< horizontal pelvis displacement
  double duration_s = 0;
  double speed_mm_per_s = 0;   ///< displacement / duration
  double normalized = 0;       ///< per SpeedNormalization
};

/// Normalised speed for a speed v (mm/s) and leg length L (mm).
double normalize_speed(double speed_mm_per_s, double leg_length_mm,
                       SpeedNormalization normalization = SpeedNormalization::LegLengthsPerSecond);

/// Walking speed between fractional frame positions start < end (e.g. one gait cycle
/// [start, end) of motion/cycles.h), pelvis positions linearly interpolated between frames.
WalkingSpeed walking_speed(const Motion& motion, double start_frame, double end_frame, const Eigen::Vector3d& up,
                           double leg_length_mm,
                           SpeedNormalization normalization = SpeedNormalization::LegLengthsPerSecond);

}  // namespace priortrack
