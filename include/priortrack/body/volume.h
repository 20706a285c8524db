// priortrack/body/volume.h — the volumetric body: ellipsoidal metaballs on the skeleton, their
// field function and skin (thesis ch. 4.1, 4.4.1, eqs. 4.10-4.13), rays against them (the
// line-of-sight distance of the foreground/background term, ch. 4.3.2), and the body's
// silhouette, depth and part images in a pinhole camera.
//
// Metaball i is an ellipsoid rigidly attached to the frame of one skeleton joint. In world
// coordinates (mm) it has a centre c_i, a rotation R_i (columns = principal axes) and radii r_i:
//
//   d_i(p)  = (p - c_i)^T M_i (p - c_i),   M_i = R_i diag(1/r_i^2) R_i^T     algebraic distance
//   h_i(p)  = b_i exp(-a_i d_i(p))                                            (4.10)
//   h^b(p)  = sum over the metaballs i of part b of h_i(p)                    (4.11)
//   skin    = union over the parts b of { p : h^b(p) = C }                     (4.12)
//   p is attached to the part b that minimises |h^b(p) - C|                   (4.13)
//
// Choice of the constants (the thesis leaves them open): C = `BodyVolume::level` (default 1)
// and b_i = C exp(a_i), so that h_i = C exp(a_i (1 - d_i)) equals C exactly on the ellipsoid's
// surface d_i = 1: the level set of an isolated metaball IS its ellipsoid, whatever a_i. The
// sharpness a_i (`Metaball::sharpness`, default 4) says how far neighbours blend: two
// metaballs of one part add their fields, so the skin bulges slightly where they overlap
// (at a point where both have d = 1 the sum is 2C; the skin there lies ln(2)/a_i further out
// in d). Parts do not blend with each other (4.12 is a union).
//
// The images (project_volume) and the ray distance use the union of the ellipsoids
// (d_i <= 1), the surface a renderer can intersect in closed form; it agrees with the skin of
// 4.12 except in the small bulges of the blends.
//
// Default sizes (default_body_volume) come from the skeleton's bone lengths through the common
// keypoints (body/joint_sets.h, body/proportions.h), so every skeleton dialect (CMU ASF, CMU
// BVH, iClone, generic) gets the same 15 parts; long bones carry several overlapping metaballs
// so the skin is smooth. A metaball's local x axis (column 0 of its rotation) is its bone's
// direction. Body proportions (BodyProportions: global scale s and segment factors f) scale
// the volume with the skeleton: a metaball of segment g has its local centre and its radius
// along x multiplied by s f_g (the bone gets longer) and its other two radii by s only (a
// longer thigh is not a thicker one); segment -1 means s for all.
//
// Derivatives. Every function of the posed volume below can report a VolumeGradient: how it
// changes under a rigid motion of each joint's frame, and under the metaballs' size factors.
// Moving joint j's frame by the world twist (omega, v) (points x of the frame move by
// omega x x + v) moves each of its metaballs rigidly, which is the same as moving the query
// point by the inverse motion, so for a metaball on j
//
//   d d_i = -grad_p d_i(q) . (omega x q + v),   grad_p d_i(q) = 2 M_i (q - c_i)
//
// at the query point q (p for fields; the closest point of the ray for ray distances, by the
// envelope theorem the minimiser does not need differentiating). VolumeKinematics chains the
// twists to the skeleton's DOF vector (a DOF of joint k moves every frame of k's subtree by
// (axis, p_k x axis) for rotation channels, (0, direction) for translation channels;
// body/kinematics.h) and to the body proportions (a joint's offset factor translates its
// subtree along its scaled rest offset), all in one pass over the subtree sums.
//
// Units: mm, radians, pixels (origin at the top-left corner, body/camera.h); depth in mm along
// the camera's +Z.
//
// Example:
//   const BodyVolume volume = default_body_volume(skeleton);     // or read_body_volume(path, skeleton)
//   VolumeKinematics vk(skeleton, volume);
//   const PosedVolume& posed = vk.update(dofs);
//   Eigen::RowVectorXd J;                                          // 1 x num_dofs
//   const double h = vk.part_field(BodyPart::LeftThigh, p, nullptr, &J, nullptr);
//   const VolumeImage image = project_volume(posed, camera);       // silhouette, depth, parts
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "priortrack/body/camera.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/body/proportions.h"
#include "priortrack/body/skeleton.h"

namespace priortrack {

// ---- parts -----------------------------------------------------------------------------------

enum class BodyPart : unsigned char {
  Head,
  Torso,
  Pelvis,
  LeftUpperArm,
  RightUpperArm,
  LeftLowerArm,
  RightLowerArm,
  LeftHand,
  RightHand,
  LeftThigh,
  RightThigh,
  LeftShin,
  RightShin,
  LeftFoot,
  RightFoot,
};
inline constexpr int kNumBodyParts = 15;

/// "head", "torso", "pelvis", "left_upper_arm", ..., "right_foot".
std::string_view body_part_name(BodyPart part) noexcept;
/// Parses body_part_name() spellings (case-insensitive); nullopt if unknown.
std::optional<BodyPart> parse_body_part(std::string_view name) noexcept;

/// Proportion parameters in the order of the derivatives below: (s, f_0 ... f_8) of
/// BodyProportions (linear, not log; for log parameters multiply column k by its value).
inline constexpr int kNumVolumeProportionParams = 1 + kNumBodySegments;
using ProportionRow = Eigen::Matrix<double, 1, kNumVolumeProportionParams>;

// ---- the volume in the joints' frames ------------------------------------------------------

/// One ellipsoid, rigid in the frame of `joint` (the frame of Kinematics::forward's world_T_joint).
struct Metaball {
  int joint = 0;                                               ///< skeleton joint carrying it
  BodyPart part = BodyPart::Torso;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();            ///< mm, in the joint's frame
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();      ///< joint_R_metaball, column 0 = bone axis
  Eigen::Vector3d radii = Eigen::Vector3d::Constant(50.0);     ///< mm, along rotation's columns
  int segment = -1;         ///< BodySegment whose factor scales center and radii[0]; -1: global scale only
  double sharpness = 4.0;   ///< a_i of eq. 4.10 (unitless, > 0)
};

struct BodyVolume {
  std::vector<Metaball> metaballs;
  double level = 1.0;  ///< C of eq. 4.12 (b_i = C exp(a_i), see the file comment)

  /// Joints in range for `skeleton`, radii and sharpness > 0 and finite, rotations orthonormal
  /// and right-handed (1e-6), level > 0. Returns false and describes the first problem.
  bool IsValid(const Skeleton& skeleton, std::string* error) const;
  /// Indices of the metaballs of each part.
  std::array<std::vector<int>, kNumBodyParts> part_metaballs() const;
};

struct BodyVolumeOptions {
  int metaballs_per_long_bone = 3;  ///< thighs, shins, upper arms, forearms (>= 1)
  double thickness = 1.0;           ///< multiplies every radius across a bone (> 0)
  double sharpness = 4.0;           ///< a_i of every metaball (> 0)
  bool IsValid(std::string* error) const;
};

/// The default body of `skeleton` from its bone lengths, found through the common keypoints:
/// parts whose keypoints the skeleton lacks are left out. Widths across branches (shoulders,
/// hips) and the left-right direction are measured in `reference_pose` (a DOF vector; default
/// the rest pose, all DOFs zero). Pass a frame of the motion for skeletons whose rest pose is
/// not a standing pose: the iClone retargets' zero pose folds the clavicles together, their
/// frame 0 is a T-pose. Throws InvalidArgument when the skeleton has neither hips nor
/// shoulders (nothing to size a body from) or the pose has the wrong size.
BodyVolume default_body_volume(const Skeleton& skeleton, const BodyVolumeOptions& options = {},
                               const Eigen::VectorXd* reference_pose = nullptr);

/// The volume of the skeleton rescaled by apply_proportions(skeleton, proportions): centres
/// and radii[0] times s f_segment, radii[1], radii[2] times s. Proportions must be > 0.
BodyVolume scale_body_volume(const BodyVolume& volume, const BodyProportions& proportions);

// ---- JSON (editable sizes) -------------------------------------------------------------------
// {"format": "priortrack-body-volume", "version": 1, "level": 1.0,
//  "parts": {"left_thigh": [{"joint": "lfemur", "center": [x, y, z], "radii": [a, b, c],
//            "rotation": [[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]],
//            "segment": "thigh" | null, "sharpness": 4.0}, ...], ...}}
// Keyed by part name; joints by NAME, validated against the skeleton (ParseError naming the
// file, the line and the unknown joint or part). mm, joint frames.

std::string format_body_volume_json(const BodyVolume& volume, const Skeleton& skeleton);
BodyVolume parse_body_volume_json(std::string_view text, const std::string& source, const Skeleton& skeleton);
/// Throws IoError if unreadable, ParseError if malformed or not for this skeleton.
BodyVolume read_body_volume(const std::filesystem::path& path, const Skeleton& skeleton);
/// Writes atomically; InvalidArgument if the volume is not IsValid for the skeleton.
void write_body_volume(const std::filesystem::path& path, const BodyVolume& volume, const Skeleton& skeleton);

// ---- the posed volume (world frame) ---------------------------------------------------------

/// d value / d (rigid motions of the joints' frames, metaball sizes), see the file comment.
struct VolumeGradient {
  /// 6 x num_joints; column j = d value / d (omega; v) of joint j's frame (world; per rad, per mm).
  Eigen::Matrix<double, 6, Eigen::Dynamic> twist;
  /// d value / d (s, f) through the metaballs' own centres and radii only; VolumeKinematics adds
  /// the part through the joints' offsets.
  ProportionRow size = ProportionRow::Zero();
  void reset(int num_joints);
};

struct PosedMetaball {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();        ///< c_i, world mm
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< world_R_metaball
  Eigen::Vector3d radii = Eigen::Vector3d::Ones();         ///< mm
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();         ///< R diag(1/r^2) R^T, mm^-2
  Eigen::Vector3d lever = Eigen::Vector3d::Zero();  ///< c_i minus the joint's origin (world, mm): how c_i moves with the bone's length
  int joint = 0;
  int segment = -1;
  BodyPart part = BodyPart::Torso;
  double sharpness = 4.0;  ///< a_i
  double weight = 1.0;     ///< b_i = C exp(a_i)

  /// d_i(p); J_distance_point = grad_p d_i = 2 M (p - c) when not null.
  double algebraic_distance(const Eigen::Vector3d& p, Eigen::Vector3d* J_distance_point = nullptr) const;
  /// h_i(p) of eq. 4.10, with its gradient in p when asked.
  double field(const Eigen::Vector3d& p, Eigen::Vector3d* J_field_point = nullptr) const;
  /// min over t >= 0 of d_i(origin + t direction) in closed form (d is quadratic in t:
  /// t* = max(0, -u^T M w / u^T M u), w = origin - c). `t_closest` receives t*. J_distance_center
  /// (-2 M (x* - c)) and J_distance_M ((x* - c)(x* - c)^T, entries of the symmetric M taken as
  /// independent) are filled when asked. `direction` need not be unit (t scales with it).
  double ray_distance(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double* t_closest = nullptr,
                      Eigen::Vector3d* J_distance_center = nullptr, Eigen::Matrix3d* J_distance_M = nullptr) const;
  /// Nearest intersection t >= 0 of the ray with the ellipsoid (d_i = 1), nullopt if none.
  std::optional<double> intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;
  /// Adds `weight_of_distance` * d d_i(q) / d (joint twist, sizes) to `gradient` (file comment).
  /// `proportions` are those the metaball was scaled with (s, f > 0).
  void add_distance_gradient(const Eigen::Vector3d& q, double weight_of_distance, const BodyProportions& proportions,
                             VolumeGradient* gradient) const;
};

/// The closest approach of a ray to the volume.
struct RayApproach {
  double distance = 0.0;   ///< min over metaballs of PosedMetaball::ray_distance (algebraic)
  double t = 0.0;          ///< ray parameter of the closest point
  int metaball = -1;       ///< which metaball (-1: the volume is empty)
  Eigen::Vector3d closest = Eigen::Vector3d::Zero();  ///< origin + t direction
};

struct PosedVolume {
  std::vector<PosedMetaball> metaballs;
  std::array<std::vector<int>, kNumBodyParts> part_metaballs;
  std::vector<Eigen::Isometry3d> world_T_joint;  ///< the frames it was posed with
  BodyProportions proportions;                   ///< of scale_body_volume, for the size derivatives
  double level = 1.0;                            ///< C

  /// h^b(p) of eq. 4.11 (0 for a part without metaballs); gradient in p and VolumeGradient when asked.
  double part_field(BodyPart part, const Eigen::Vector3d& p, Eigen::Vector3d* J_field_point = nullptr,
                    VolumeGradient* gradient = nullptr) const;
  /// The part p is attached to (eq. 4.13: argmin_b |h^b(p) - C|); nullopt for an empty volume.
  std::optional<BodyPart> attached_part(const Eigen::Vector3d& p) const;
  /// O^stereo of eq. 4.14: h^b(p) - C for the part p is attached to (the part held fixed in
  /// the derivatives: the attachment is piecewise constant). 0 when the volume is empty.
  double stereo_residual(const Eigen::Vector3d& p, BodyPart* part = nullptr, Eigen::Vector3d* J_point = nullptr,
                         VolumeGradient* gradient = nullptr) const;

  /// The closest approach of the ray origin + t direction (t >= 0) over all metaballs.
  RayApproach ray_approach(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                           VolumeGradient* gradient = nullptr) const;
  /// "3D distance between the line of sight and the model" (O^fg/bg, ch. 4.3.2), mm:
  ///   0 when the ray meets a metaball (distance <= 1), else (sqrt(d_min) - 1) r_eff,
  /// r_eff the smallest radius of the closest metaball (exact for a sphere: the Euclidean gap;
  /// for an ellipsoid a lower bound of it). Continuous, differentiable except at d_min = 1 and
  /// where the closest metaball changes. `direction` must be unit for the value to be mm.
  double line_of_sight_distance(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                VolumeGradient* gradient = nullptr, RayApproach* approach = nullptr) const;
  /// Nearest intersection over all metaballs (t >= 0), with its metaball; nullopt if the ray misses.
  std::optional<std::pair<double, int>> intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;
};

/// Subtree sums of a gradient's twist columns (6 x num_joints): S(j) = the sum of the twist
/// gradients of j and every joint below it, i.e. d value / d (omega; v) when joint j's frame
/// and everything it carries moves rigidly. Any parameter that turns joint j's subtree about
/// the world axis a through the joint's origin p_j then has d value / d param =
/// S(j).head(3) . a + S(j).tail(3) . (p_j x a); one that translates it by v has S(j).tail(3) . v.
/// (VolumeKinematics chains the skeleton's DOFs and proportions this way; a tracker with its own
/// parameterisation, e.g. body/kinematics.h JointGenerators, chains the same way.)
Eigen::Matrix<double, 6, Eigen::Dynamic> subtree_twists(const VolumeGradient& gradient, const Skeleton& skeleton);

/// The volume in the world: metaball m on joint j gets world_T_joint[j] * (center, rotation).
/// `volume` should already be scaled (scale_body_volume) for `proportions`, which is only
/// recorded for the size derivatives. Throws InvalidArgument if a joint is out of range.
PosedVolume pose_volume(const BodyVolume& volume, std::span<const Eigen::Isometry3d> world_T_joint,
                        const BodyProportions& proportions = {});

// ---- the volume driven by the skeleton's DOFs and proportions --------------------------------

/// FK + posing + the chain rule from VolumeGradient to DOFs and proportions. Keeps its own
/// copy of the skeleton (rescaled by the proportions); not thread-safe (one per thread).
class VolumeKinematics {
 public:
  /// `skeleton` and `volume` at unit proportions (default_body_volume(skeleton) or a file).
  VolumeKinematics(const Skeleton& skeleton, BodyVolume volume, const BodyProportions& proportions = {});
  VolumeKinematics(const VolumeKinematics&) = delete;
  VolumeKinematics& operator=(const VolumeKinematics&) = delete;

  /// Rescales skeleton and volume (apply_proportions, scale_body_volume); call update() after.
  void set_proportions(const BodyProportions& proportions);
  const BodyProportions& proportions() const noexcept { return proportions_; }
  const Skeleton& base_skeleton() const noexcept { return base_; }
  /// The rescaled skeleton the DOFs drive.
  const Skeleton& skeleton() const noexcept { return scaled_; }
  const BodyVolume& base_volume() const noexcept { return base_volume_; }

  /// FK of `dofs` (skeleton DOF order, rad and mm) and the posed volume.
  const PosedVolume& update(const Eigen::Ref<const Eigen::VectorXd>& dofs);
  const PosedVolume& posed() const noexcept { return posed_; }
  const FkWorkspace& workspace() const noexcept { return ws_; }

  /// d value / d dofs (1 x num_dofs) of a gradient computed on posed() (after update()).
  void dofs_jacobian(const VolumeGradient& gradient, Eigen::RowVectorXd* J_value_dofs) const;
  /// d value / d (s, f) of a gradient computed on posed(): its size part plus the joints' offsets.
  void proportions_jacobian(const VolumeGradient& gradient, ProportionRow* J_value_proportions) const;

  /// Convenience forms of the PosedVolume functions with their DOF / proportion Jacobians.
  double part_field(BodyPart part, const Eigen::Vector3d& p, Eigen::Vector3d* J_point, Eigen::RowVectorXd* J_dofs,
                    ProportionRow* J_proportions) const;
  double stereo_residual(const Eigen::Vector3d& p, BodyPart* part, Eigen::RowVectorXd* J_dofs,
                         ProportionRow* J_proportions) const;
  double ray_distance(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, Eigen::RowVectorXd* J_dofs,
                      ProportionRow* J_proportions) const;
  double line_of_sight_distance(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                Eigen::RowVectorXd* J_dofs, ProportionRow* J_proportions) const;

 private:
  void chain(const VolumeGradient& g, Eigen::RowVectorXd* J_dofs, ProportionRow* J_prop) const;

  Skeleton base_, scaled_;
  BodyVolume base_volume_, scaled_volume_;
  BodyProportions proportions_;
  SegmentMap segments_;
  std::optional<Kinematics> fk_;
  FkWorkspace ws_;
  PosedVolume posed_;
  std::vector<Eigen::Isometry3d> frames_;
  mutable VolumeGradient scratch_;
};

// ---- images -----------------------------------------------------------------------------------

/// What a camera sees of the volume, per pixel (row-major, height x width; pixel (u, v) at
/// column u, row v, its ray through the pixel centre (u + 0.5, v + 0.5)).
struct VolumeImage {
  using Depth = Eigen::Array<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using Index = Eigen::Array<std::int16_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  int width = 0, height = 0;
  Depth depth;       ///< mm along the camera's +Z of the nearest surface, 0 = background
  Index metaball;    ///< index into PosedVolume::metaballs of the nearest surface, -1 = background
  Index part;        ///< BodyPart of the nearest surface, -1 = background

  bool foreground(int u, int v) const { return metaball(v, u) >= 0; }
  /// Foreground pixel count.
  long long area() const;
};

/// Ray-ellipsoid intersection per pixel (closed form), each metaball only over its projected
/// ellipse's bounding box (the tangent lines of its outline conic, from the dual quadric), so
/// the cost is the body's area, not the image's. Metaballs behind or around the camera
/// are searched over the whole image. Depth is exact to float rounding.
VolumeImage project_volume(const PosedVolume& volume, const PinholeCamera& camera);

/// Bounding box [u0, u1) x [v0, v1) of the pixels whose centres the metaball may cover: the
/// extent of its outline conic plus a pixel of slack, clipped to the image. Empty when it lies
/// behind the camera; the whole image when it straddles the camera plane.
struct PixelBox {
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;
  bool empty() const noexcept { return u1 <= u0 || v1 <= v0; }
};
PixelBox projected_bounds(const PosedMetaball& metaball, const PinholeCamera& camera);

}  // namespace priortrack
