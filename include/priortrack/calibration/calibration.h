// priortrack/calibration/calibration.h — real camera calibrations: Pose2Sim / AniPose / Sports2D TOML,
// OpenCV YAML/XML, priortrack camera JSON, and a documented guess from the image size.
//
// The tracker projects with the ideal pinhole camera of body/camera.h. A real lens adds the
// OpenCV distortion model (Brown-Conrady, coefficients k1 k2 p1 p2 [k3]) on normalised image
// coordinates (x, y) = (X/Z, Y/Z):
//
//   r^2 = x^2 + y^2,  radial = 1 + k1 r^2 + k2 r^4 + k3 r^6
//   x_d = x radial + 2 p1 x y + p2 (r^2 + 2 x^2),   y_d = y radial + p1 (r^2 + 2 y^2) + 2 p2 x y
//   u = fx x_d + cx,  v = fy y_d + cy
//
// Detections are made on the distorted image, so they are undistorted before tracking
// (undistort_pixel: the inverse of the map above by fixed-point iteration, the scheme of
// OpenCV's cv::undistortPoints, run to convergence) and the pinhole camera K stays as it is.
//
// Pose2Sim TOML (one [section] per camera; `name`, `size` = [width, height] px, `matrix` =
// K (px), `distortions` = [k1, k2, p1, p2], `rotation` = Rodrigues vector (rad) and
// `translation` (metres) mapping world to camera, `fisheye` = false). Translations are
// converted to mm; the world frame and its axes are the calibration's own (Pose2Sim demo:
// the Qualisys lab, Z up). Sections without `matrix` (e.g. [metadata]) are not cameras.
//
// OpenCV YAML / XML (cv::FileStorage, as written by OpenCV's calibration sample):
// `camera_matrix` (or cameraMatrix, K), `distortion_coefficients` (or distCoeffs, D; 4, 5 or
// more values, the first five used), `image_width` and `image_height` (or `image_size`
// [w, h]), optional extrinsics `rvec` (Rodrigues, or `R` 3x3) and `tvec` (or `T`) world to
// camera, in mm unless `translation_unit: "m"`.
//
// Guess from the image size (no calibration): principal point at the image centre, square
// pixels, focal length from a diagonal field of view of 65 degrees (typical of phone and
// action cameras at their default zoom: the Pose2Sim phones have 66.6 degrees), i.e.
// f = (diagonal / 2) / tan(32.5 deg) = 0.785 x the diagonal in pixels; world = camera frame.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "priortrack/body/camera.h"

namespace priortrack {

/// OpenCV's distortion coefficients (zero: an ideal pinhole lens).
struct LensDistortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;

  bool is_zero() const noexcept { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
  /// Distorted normalised coordinates of ideal normalised coordinates (the model above).
  Eigen::Vector2d distort(const Eigen::Vector2d& normalized) const noexcept;
  /// Ideal normalised coordinates of distorted ones (fixed-point iteration to 1e-12).
  Eigen::Vector2d undistort(const Eigen::Vector2d& distorted) const noexcept;
};

struct CalibratedCamera {
  std::string name;
  PinholeCamera camera;        ///< ideal pinhole camera (mm, px)
  LensDistortion distortion;

  /// Pixel of the ideal pinhole camera for a detection in the distorted image.
  Eigen::Vector2d undistort_pixel(const Eigen::Vector2d& pixel) const noexcept;
  /// Pixel in the distorted image of a pinhole pixel.
  Eigen::Vector2d distort_pixel(const Eigen::Vector2d& pixel) const noexcept;
};

/// Every camera of a calibration file: .toml (Pose2Sim), .yml / .yaml / .xml (OpenCV), .json
/// (priortrack camera, docs/camera_format.md: no distortion). Throws IoError if unreadable,
/// ParseError naming the file, line and key if malformed, InvalidArgument for fisheye lenses.
std::vector<CalibratedCamera> read_calibration(const std::filesystem::path& path);
/// One camera: the one named `camera_name` (TOML section or `name`), else the first. Throws
/// InvalidArgument listing the names when there is no such camera.
CalibratedCamera read_calibrated_camera(const std::filesystem::path& path, const std::string& camera_name = "");
/// Parses Pose2Sim TOML text; `source` names the file in errors.
std::vector<CalibratedCamera> parse_pose2sim_toml(const std::string& text, const std::string& source);

/// The camera of the guess above for an image of width x height pixels.
inline constexpr double kGuessedDiagonalFovDeg = 65.0;
PinholeCamera guess_camera_from_image_size(int width, int height, double diagonal_fov_deg = kGuessedDiagonalFovDeg);

/// Rotation matrix of a Rodrigues vector (axis * angle, rad).
Eigen::Matrix3d rotation_from_rodrigues(const Eigen::Vector3d& rodrigues);

}  // namespace priortrack
