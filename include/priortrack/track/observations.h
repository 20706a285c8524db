// priortrack/track/observations.h — 2D joint observations: the image evidence of the tracker.
//
// Thesis ch. 5.2.1 / 6.2 (eqs. 5.17, 6.21): the observations are the approximate 2D image
// locations of J body points per frame, independent across frames, with Gaussian noise of
// standard deviation sigma_e pixels. Here every point also carries a confidence in [0, 1]
// (0 = missing: the point is simply absent from the likelihood), as detectors report.
//
// File format (JSON, docs/observation_format.md):
//   { "format": "priortrack-observations", "version": 1,
//     "camera": { ...docs/camera_format.md... }, "fps": 120,
//     "joint_set": "common" | "thesis9" | "coco17" | "body25" | "mediapipe33",
//     "joints": ["left_ankle", ...],            // names from that set, one per column
//     "frames": [ [[u, v, c], ...], ... ],      // pixels, top-left origin; c = confidence
//     "clean": [ [[u, v], ...], ... ]            // optional: noise-free projections (synth)
//     "meta": { ... }                            // optional: provenance (synth options)
//   }
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "priortrack/body/camera.h"
#include "priortrack/body/joint_sets.h"

namespace priortrack {

struct ObservationSequence {
  PinholeCamera camera;
  double fps = 120.0;
  std::string joint_set = "common";      ///< name of the set the joint names come from
  std::vector<std::string> joint_names;  ///< one per column
  Eigen::MatrixXd u, v, confidence;      ///< num_frames x num_joints; confidence 0 = missing
  std::optional<Eigen::MatrixXd> clean_u, clean_v;  ///< noise-free projections, if known
  std::string meta_json = "{}";          ///< provenance, free-form JSON object text
  std::string source;                    ///< file it was read from

  int num_frames() const noexcept { return static_cast<int>(u.rows()); }
  int num_joints() const noexcept { return static_cast<int>(joint_names.size()); }
  bool observed(int frame, int joint) const noexcept { return confidence(frame, joint) > 0.0; }
  /// Common keypoint of each column (through the named joint set); nullopt if the name has none.
  std::vector<std::optional<Keypoint>> keypoints() const;
  /// Throws InvalidArgument (naming `source`) on inconsistent sizes, NaN, confidences outside [0, 1].
  void validate() const;
};

ObservationSequence parse_observations(std::string_view text, const std::string& source);
ObservationSequence read_observations(const std::filesystem::path& path);
std::string format_observations(const ObservationSequence& observations);
/// Atomic write.
void write_observations(const std::filesystem::path& path, const ObservationSequence& observations);

}  // namespace priortrack
