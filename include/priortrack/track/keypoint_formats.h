// priortrack/track/keypoint_formats.h — 2D keypoint detector outputs read into priortrack.
//
// Detectors write several people per frame, each as a list of (x, y, confidence) in a fixed
// keypoint order (the "model"). Pixels, origin top-left; confidence in [0, 1], 0 = not found.
// The readers below keep every person of every frame (KeypointFrames); person_selection.h
// picks one person and follows them; to_observations() turns that person into the
// observation file format (track/observations.h) of the model's joint set.
//
// Models and the observation joint set they import into:
//   body25   OpenPose BODY_25 (Nose, Neck, RShoulder, ... RHeel)                  -> "body25"
//   body25b  OpenPose BODY_25B (Nose, LEye, REye, LEar, REar, LShoulder, RShoulder, LElbow,
//            RElbow, LWrist, RWrist, LHip, RHip, LKnee, RKnee, LAnkle, RAnkle, Neck, Head
//            (top of the head), LBigToe, LSmallToe, LHeel, RBigToe, RSmallToe, RHeel)
//            -> "common" (its points that a skeleton carries, under the common names)
//   coco18   OpenPose COCO (Nose, Neck, RShoulder, ... LEar), all BODY_25 names   -> "body25"
//   coco17   COCO person keypoints (nose ... right_ankle), MoveNet's order        -> "coco17"
//   mediapipe33  MediaPipe Pose landmarks (nose ... right_foot_index)             -> "mediapipe33"
// BODY_25 and BODY_25B both hold 75 values per person; the OpenPose reader never guesses
// between them (model Auto with 75 values throws and asks for the model).
//
// File layouts:
//   * OpenPose: one JSON per frame, {"people": [{"pose_keypoints_2d": [x, y, c, ...]}, ...]}.
//   * COCO / PoseTrack keypoints: one JSON, either the COCO results list
//     [{"image_id": i, "keypoints": [x, y, v, ...51], "score": s, "track_id"?: t}, ...] or an
//     object {"images": [{"id": i, "frame_id"?: f, ...}], "annotations": [ the same ]}.
//     Frames are the images in order of frame_id (else id); for a bare list, the distinct
//     image_ids in increasing order. A keypoint's confidence is min(v, 1): ground-truth
//     visibility 0 = missing, 1 and 2 = present; detector scores in (0, 1] are kept.
//   * MediaPipe Pose: one JSON, a list with one entry per frame, each either the list of 33
//     landmarks or an object with "landmarks" (or "pose_landmarks") holding it; a landmark is
//     {"x", "y", "z"?, "visibility"?, "presence"?} with x, y normalised to the image width
//     and height (MediaPipe's convention); confidence = visibility (1 if absent). An empty
//     list or null is a frame with nobody.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "priortrack/body/camera.h"
#include "priortrack/track/observations.h"

namespace priortrack {

enum class KeypointModel : unsigned char { Body25, Body25B, Coco18, Coco17, MediaPipe33 };

/// "body25", "body25b", "coco18", "coco17", "mediapipe33".
std::string_view keypoint_model_name(KeypointModel model) noexcept;
/// Official point names of the model, in its order.
const std::vector<std::string>& keypoint_model_points(KeypointModel model);

/// One detected person: points in the model's order.
struct PersonKeypoints {
  Eigen::ArrayXd u, v, confidence;  ///< px, px, [0, 1] (0 = not detected)
  double score = 0.0;               ///< detector's person score (sum of confidences if none)
  int track_id = -1;                ///< identity from the file (PoseTrack), -1 if none

  int size() const noexcept { return static_cast<int>(u.size()); }
  /// Number of points with confidence >= min_confidence.
  int count(double min_confidence) const noexcept;
  /// Bounding box (x0, y0, x1, y1) of the points with confidence >= min_confidence; all zero
  /// when none.
  Eigen::Vector4d box(double min_confidence) const noexcept;
};

/// Every person of every frame of a detector's output.
struct KeypointFrames {
  KeypointModel model = KeypointModel::Coco17;
  std::vector<std::vector<PersonKeypoints>> frames;
  std::vector<std::string> frame_sources;  ///< file (and entry) each frame came from
  std::string source;                      ///< folder or file

  int num_frames() const noexcept { return static_cast<int>(frames.size()); }
};

/// OpenPose per-frame files, in the given order. `model` must be given for 75 values
/// (body25 / body25b); nullopt accepts only 54 values (coco18). Throws ParseError naming the file.
KeypointFrames read_openpose_frames(const std::vector<std::filesystem::path>& frame_files,
                                    std::optional<KeypointModel> model);
/// COCO results / PoseTrack annotations (17 keypoints). Throws ParseError naming the file.
KeypointFrames read_coco_keypoints(const std::filesystem::path& path);
/// MediaPipe Pose landmarks; x, y are scaled by width and height (px). Throws ParseError.
KeypointFrames read_mediapipe_landmarks(const std::filesystem::path& path, int width, int height);

/// The joint set a model's observations are written in ("body25", "common", "coco17", "mediapipe33").
std::string_view observation_joint_set(KeypointModel model) noexcept;

/// Observations of one person per frame: `person[f]` indexes frames.frames[f] (-1: nobody).
/// Points below `min_confidence` are missing; points of the model with no entry in the joint
/// set are dropped. Throws InvalidArgument on mismatched sizes.
ObservationSequence to_observations(const KeypointFrames& frames, const std::vector<int>& person,
                                    const PinholeCamera& camera, double fps, double min_confidence);

}  // namespace priortrack
