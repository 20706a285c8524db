// priortrack/track/synth.h — synthetic 2D joint tracks from mocap (thesis ch. 7.2.1).
//
// "We used an image size of 640x480, and a fixed camera ... set so that all the joints
// projected into the image, with the root ... projecting at the center of the image. The 2D
// locations of the projected joints were used as input." The thesis sequences had no global
// motion (treadmill); `no_global_motion` reproduces that by holding the root's horizontal
// position at its frame-0 value (vertical bobbing and all rotations are kept).
// Noise is i.i.d. Gaussian per image coordinate (pixels); drop-outs and occlusions set the
// confidence of a point to 0 (missing). Points behind the camera or outside the image are
// missing too.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "priortrack/body/camera.h"
#include "priortrack/motion/motion.h"
#include "priortrack/motion/resample.h"  // subsample_motion
#include "priortrack/track/observations.h"

namespace priortrack {

struct Occlusion {
  int start = 0;                   ///< first occluded frame
  int end = 0;                     ///< end frame (exclusive)
  std::vector<std::string> joints; ///< names in the observation's joint set; empty = all joints
};

/// Parses "START:END[:JOINT,JOINT...]" (END exclusive). Throws InvalidArgument.
Occlusion parse_occlusion(const std::string& text);

struct SynthOptions {
  std::string joints = "all";      ///< "all" (every common keypoint of the skeleton), a joint-set name, or a comma list of common keypoint names (left_knee,head,...)
  double noise_px = 0.0;           ///< standard deviation of the Gaussian noise per coordinate
  double drop_prob = 0.0;          ///< probability that a point is missing, independently
  std::vector<Occlusion> occlusions;
  bool no_global_motion = false;
  int subsample = 1;               ///< keep every k-th mocap frame (e.g. 4: 120 Hz -> 30 Hz)
  std::optional<PinholeCamera> camera;  ///< default: the ch. 7.2.1 synthetic camera
  SyntheticCameraOptions camera_options;  ///< for the automatic camera (up axis filled in if left default)
  std::uint64_t seed = 1;

  bool IsValid(std::string* error) const;
};

/// The motion with its horizontal root translation held at frame 0 (up axis estimated from
/// the frame-0 pose).
Motion remove_global_motion(const Motion& motion);

/// Projects the motion's joints. `effective_truth` (optional) receives the motion that was
/// projected (after remove_global_motion when asked), for evaluation.
ObservationSequence synthesize_observations(const Motion& motion, const SynthOptions& options,
                                            Motion* effective_truth = nullptr);

}  // namespace priortrack
