// priortrack/track/openpose.h — OpenPose per-frame JSON into priortrack observations.
//
// OpenPose writes one JSON file per frame: {"people": [{"pose_keypoints_2d": [x0, y0, c0,
// x1, y1, c1, ...]}, ...]}, pixels with the origin at the top-left of the (distorted) image,
// c in [0, 1] (0 = not detected). Models (track/keypoint_formats.h): BODY_25 and BODY_25B
// (75 values both, different orders: the model must be named, never guessed) and COCO (54
// values, the only count that may be guessed). OpenPose does not track identities: one
// person is chosen and followed by track/person_selection.h (default: the largest). Frames
// where that person is absent are all-missing. With a calibrated lens the detections are
// undistorted into the ideal pinhole camera the tracker projects with (calibration/calibration.h).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "priortrack/calibration/calibration.h"
#include "priortrack/track/keypoint_formats.h"
#include "priortrack/track/observations.h"
#include "priortrack/track/person_selection.h"

namespace priortrack {

/// Auto: only 54 values (COCO) are recognised; 75 values need Body25 or Body25B.
enum class OpenPoseModel : unsigned char { Auto, Body25, Body25B, Coco18 };

/// "auto", "body25", "body25b", "coco" (InvalidArgument otherwise).
OpenPoseModel parse_openpose_model(const std::string& name);

struct OpenPoseImportOptions {
  OpenPoseModel model = OpenPoseModel::Auto;
  CalibratedCamera camera;       ///< the camera the video was taken with (lens undistorted when set)
  double fps = 30.0;
  double min_confidence = 0.05;  ///< points below are treated as missing
  PersonSelection person;        ///< who to follow (default: the largest person)
  /// False (and why, in *error) for settings out of range.
  bool IsValid(std::string* error = nullptr) const;
};

/// The camera assumed when none is known: guess_camera_from_image_size() (calibration/calibration.h).
PinholeCamera default_video_camera(int width, int height);

/// Imports the given per-frame files in the given order. Throws ParseError naming the file.
ObservationSequence import_openpose(const std::vector<std::filesystem::path>& frame_files,
                                    const OpenPoseImportOptions& options);

/// The *.json files of a folder, sorted by name (OpenPose numbers them).
std::vector<std::filesystem::path> openpose_frame_files(const std::filesystem::path& folder);

/// Undistorts every observed point with the camera's lens (no-op for a zero distortion) and
/// sets observations.camera to its pinhole camera.
void undistort_observations(ObservationSequence& observations, const CalibratedCamera& camera);

}  // namespace priortrack
