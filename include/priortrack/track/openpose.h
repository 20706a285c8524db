// priortrack/track/openpose.h — OpenPose per-frame JSON into priortrack observations.
//
// OpenPose writes one JSON file per frame: {"people": [{"pose_keypoints_2d": [x0, y0, c0,
// x1, y1, c1, ...]}, ...]}, pixels with the origin at the top-left, c in [0, 1] (0 = not
// detected). BODY_25 has 25 points; the COCO model 18 (Nose, Neck, RShoulder, RElbow,
// RWrist, LShoulder, LElbow, LWrist, RHip, RKnee, RAnkle, LHip, LKnee, LAnkle, REye, LEye,
// REar, LEar), all of which exist in BODY_25 under the same names, so both import into the
// "body25" joint set. One person per frame is kept: the one with the largest summed
// confidence (OpenPose does not track identities). Frames with nobody are all-missing.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "priortrack/body/camera.h"
#include "priortrack/track/observations.h"

namespace priortrack {

enum class OpenPoseModel : unsigned char { Auto, Body25, Coco18 };

struct OpenPoseImportOptions {
  OpenPoseModel model = OpenPoseModel::Auto;  ///< Auto: from the number of values (75 or 54)
  PinholeCamera camera;                       ///< the camera the video was taken with
  double fps = 30.0;
  double min_confidence = 0.05;               ///< points below are treated as missing
};

/// The camera assumed when none is known: image size given, principal point at the centre,
/// focal length = image width (about 53 degrees horizontal field of view), world = camera frame.
PinholeCamera default_video_camera(int width, int height);

/// Imports the given per-frame files in the given order. Throws ParseError naming the file.
ObservationSequence import_openpose(const std::vector<std::filesystem::path>& frame_files,
                                    const OpenPoseImportOptions& options);

/// The *.json files of a folder, sorted by name (OpenPose numbers them).
std::vector<std::filesystem::path> openpose_frame_files(const std::filesystem::path& folder);

}  // namespace priortrack
