// priortrack/body/camera.h — pinhole camera, its JSON file, and the thesis's synthetic camera.
//
// Projection (thesis ch. 4.3.1 projection constraints; ch. 7.2.1 synthetic benchmark):
//
//   x_cam = camera_R_world * x_world + camera_t_world                 (mm; camera frame)
//   u = fx * x_cam.x / x_cam.z + cx,   v = fy * x_cam.y / x_cam.z + cy   (pixels)
//
// The camera looks down +Z of its frame, +X is image right and +Y image down. Pixel
// coordinates are continuous with the origin at the TOP-LEFT CORNER of the image: pixel (i, j)
// covers [i, i+1) x [j, j+1), so the image spans [0, width] x [0, height] and its centre is
// (width / 2, height / 2). No lens distortion.
//
// Derivative: with x_cam = (X, Y, Z),
//   J_pixel_world = [fx/Z, 0, -fx X/Z^2; 0, fy/Z, -fy Y/Z^2] * camera_R_world      (2 x 3, px/mm)
//
// File format: docs/camera_format.md (JSON). Malformed files throw ParseError naming the file,
// the line of the offending key and the key.
//
// Synthetic camera (thesis ch. 7.2.1: "an image size of 640x480, and a fixed camera with a
// calibration matrix whose values were set so that all the joints projected into the image,
// with the root ... projecting at the center of the image"): see synthetic_camera() below.
//
// Example:
//   const PinholeCamera cam = read_camera("cam.json");
//   Eigen::Matrix<double, 2, 3> J;
//   const Eigen::Vector2d px = cam.project(p_world, &J);
//   if (cam.in_front(p_world) && cam.in_image(px)) { ... }
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "priortrack/body/skeleton.h"

namespace priortrack {

struct PinholeCamera {
  double fx = 500.0;  ///< focal length in pixels along u
  double fy = 500.0;  ///< focal length in pixels along v
  double cx = 320.0;  ///< principal point, pixels from the left edge
  double cy = 240.0;  ///< principal point, pixels from the top edge
  int width = 640;    ///< pixels
  int height = 480;   ///< pixels
  Eigen::Matrix3d camera_R_world = Eigen::Matrix3d::Identity();  ///< world -> camera rotation
  Eigen::Vector3d camera_t_world = Eigen::Vector3d::Zero();      ///< mm, x_cam = R x_world + t

  /// x_cam of a world point (mm).
  Eigen::Vector3d to_camera(const Eigen::Vector3d& world_point) const {
    return camera_R_world * world_point + camera_t_world;
  }
  /// Optical centre in world coordinates (mm): -R^T t.
  Eigen::Vector3d center_world() const { return -camera_R_world.transpose() * camera_t_world; }
  /// Viewing direction (+Z of the camera) in world coordinates.
  Eigen::Vector3d view_direction_world() const { return camera_R_world.row(2).transpose(); }
  /// K = [fx 0 cx; 0 fy cy; 0 0 1].
  Eigen::Matrix3d intrinsics() const;

  /// Pixel of a world point; J_pixel_world (2 x 3, px/mm) filled when not null. The point must
  /// not lie in the camera's focal plane (Z = 0); points behind the camera (Z < 0) project to
  /// the mirrored pixel, so check in_front() first.
  Eigen::Vector2d project(const Eigen::Vector3d& world_point, Eigen::Matrix<double, 2, 3>* J_pixel_world = nullptr) const;
  /// Pixel of a camera-frame point; J_pixel_camera (2 x 3) filled when not null.
  Eigen::Vector2d project_camera(const Eigen::Vector3d& camera_point,
                                 Eigen::Matrix<double, 2, 3>* J_pixel_camera = nullptr) const;
  /// Pixels of many world points (2 x n).
  Eigen::Matrix2Xd project_all(const Eigen::Matrix3Xd& world_points) const;

  /// True when the point is at least `min_depth_mm` in front of the optical centre (Z > min_depth).
  bool in_front(const Eigen::Vector3d& world_point, double min_depth_mm = 0.0) const;
  /// True when margin <= u <= width - margin and margin <= v <= height - margin.
  bool in_image(const Eigen::Vector2d& pixel, double margin_px = 0.0) const;

  /// Checks focal lengths > 0, image size > 0, finite values and an orthonormal, right-handed
  /// rotation (tolerance 1e-6). Returns false and describes the first problem in `error`.
  bool IsValid(std::string* error) const;
};

// ---- JSON camera files (docs/camera_format.md) -------------------------------------------

/// Parses camera JSON; `source` names the file in ParseError messages.
PinholeCamera parse_camera_json(std::string_view text, const std::string& source);
/// Formats the camera as JSON (full double precision, round-trips exactly).
std::string format_camera_json(const PinholeCamera& camera);
/// Reads a camera file; throws IoError if unreadable, ParseError if malformed.
PinholeCamera read_camera(const std::filesystem::path& path);
/// Writes atomically; throws InvalidArgument if the camera is not IsValid().
void write_camera(const std::filesystem::path& path, const PinholeCamera& camera);

// ---- up axis and facing -------------------------------------------------------------------

/// The world axis (+-X, +-Y or +-Z, unit) nearest to the direction from the feet (mean of the
/// ankle and toe keypoints, body/joint_sets.h) to the head, in the given pose — the rest pose
/// (all DOFs zero) when `pose` is null. CMU ASF skeletons give +Y at rest. BVH skeletons need
/// not be upright at rest: the bundled iClone files (RL_BoneRoot layouts store Z-up offsets
/// under a root turned by -90 deg about X; CC_Base_Hip layouts) give -Y at rest but +Y in
/// every frame of their motions, so pass a frame of the motion. Throws InvalidArgument when
/// the skeleton has no head or foot keypoints, or they coincide.
Eigen::Vector3d estimate_up_axis(const Skeleton& skeleton, const Eigen::VectorXd* pose = nullptr);

/// The horizontal unit direction the body faces in the given joint positions (3 x
/// num_joints, e.g. Kinematics::positions of frame 0): left-minus-right hip (or shoulder, if
/// hips are missing) vector L, facing = normalize(L x up) with the vertical part removed.
/// nullopt when the skeleton lacks both pairs or L is vertical.
std::optional<Eigen::Vector3d> estimate_facing(const Skeleton& skeleton, const Eigen::Matrix3Xd& joint_positions,
                                               const Eigen::Vector3d& up);

// ---- synthetic camera of thesis ch. 7.2.1 -------------------------------------------------

struct SyntheticCameraOptions {
  int width = 640;                                  ///< thesis 7.2.1
  int height = 480;                                 ///< thesis 7.2.1
  double margin_px = 20.0;                          ///< every joint at least this far inside the border
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();    ///< world up (+Y for the bundled CMU data), see estimate_up_axis()
  /// Distance (mm) from the optical centre to the frame-0 root along the viewing direction;
  /// 0 = automatic: max(min_distance_mm, 2.5 * the largest distance of any joint of any frame
  /// from the frame-0 root), so every joint is at least 0.6 of that distance in front.
  double distance_mm = 0.0;
  double min_distance_mm = 4000.0;
  /// Horizontal travel (mm) of the per-frame joint centroid along its principal direction
  /// below which the motion counts as performed in place (treadmill walks).
  double min_travel_mm = 500.0;
  /// Facing of the body at frame 0 (estimate_facing()), used for motions in place. When
  /// absent, the horizontal principal direction of all joints' displacements from their
  /// frame's centroid is used instead (for walking in place: the leg swing, i.e. the facing).
  std::optional<Eigen::Vector3d> facing;

  bool IsValid(std::string* error) const;
};

/// What synthetic_camera() decided.
struct SyntheticCameraSummary {
  Eigen::Vector3d side_direction = Eigen::Vector3d::Zero();  ///< horizontal; appears as image +u
  Eigen::Vector3d view_direction = Eigen::Vector3d::Zero();  ///< horizontal, = up x side_direction
  enum class Basis : unsigned char { Travel, Facing, JointSpread } basis = Basis::Travel;
  double travel_mm = 0.0;       ///< centroid travel along its principal horizontal direction
  double distance_mm = 0.0;     ///< optical centre to frame-0 root
  double focal_px = 0.0;        ///< fx = fy
  double min_margin_px = 0.0;   ///< smallest distance of a projected joint to the image border
};

/// The fixed synthetic camera of thesis ch. 7.2.1 for a whole motion:
///   * viewing direction horizontal (perpendicular to `up`) and perpendicular to the side
///     direction s, where s = the dominant horizontal direction of travel (principal direction
///     of the per-frame joint centroids, oriented from the first frame to the last) when the
///     travel reaches options.min_travel_mm, else the body's facing at frame 0
///     (options.facing), else the principal horizontal direction of the joints' spread about
///     their frame centroids. The camera sits on the side such that s points to image right
///     (+u) and `up` to image up (-v): camera axes x = s, y = -up, z = up x s;
///   * the frame-0 root on the optical axis at distance `distance_mm`, and cx = width / 2,
///     cy = height / 2, so it projects exactly onto the image centre;
///   * square pixels, fx = fy = the largest focal length that keeps every joint of every frame
///     at least margin_px inside the image (the tightest joint lies exactly on the margin).
/// `joint_positions` holds all joints of all frames (3 x num_frames*joints_per_frame, frame
/// after frame, mm). Throws InvalidArgument on bad options or input.
PinholeCamera synthetic_camera(const Eigen::Matrix3Xd& joint_positions, int joints_per_frame,
                               const Eigen::Vector3d& root_frame0, const SyntheticCameraOptions& options = {},
                               SyntheticCameraSummary* summary = nullptr);

}  // namespace priortrack
