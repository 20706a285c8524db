// priortrack/motion/parameterization.h — the pose parameterisations of thesis ch. 7.1.1.
//
// "A pose can be parameterized in many different ways that can be classified as either
// positional or angular" (ch. 7.1.1; ch. 5.1.2 uses the data "as provided in the motion
// capture databases"). Each joint's rotation R = R(q) of body/skeleton.h — the product of its
// rotation channels in composition order, in the joint's DOF frame C — is encoded as:
//
//   Euler       the native channel values (n = 1..3 per joint, radians, file's rotation order)
//   Quaternion  q = (w, x, y, z) of R (4 per joint); a single pose has w >= 0, a sequence keeps
//               consecutive quaternions in the same hemisphere (q_t . q_{t-1} >= 0)
//   ExpMap      r = log R (3 per joint, radians), of R itself and NOT of C R C^T: a 1-DOF joint
//               about axis a gives r = theta e_a, so its other two components are exactly 0 and
//               can be removed as constants (motion/pose_layout.h). A single pose has
//               |r| <= pi; a sequence picks among the equivalent r + 2 pi k r/|r| the one nearest
//               the previous frame, so that r is continuous through |r| = pi and 2 pi n
//   CosSin      (cos theta, sin theta) of every native angle (2n per joint; Agarwal & Triggs)
//   Positions   3D joint positions relative to the root (3 per joint, mm), optionally in the
//               root's heading frame (heading_R_world below); no inverse (see pose_layout.h)
//
// Derivatives are angular velocities in the joint's DOF frame (left perturbation, as in
// body/kinematics.h): parameter k induces dR = [omega_k]x R dp_k, with
//   Euler:      omega_k = R_{a_1}(t_1) ... R_{a_{k-1}}(t_{k-1}) e_{a_k}
//   Quaternion: [omega_w | omega_xyz] = 2/|q| [ -v | w I + [v]x ]  (q^ = (w, v) = q/|q|;
//               R(q) = R(q/|q|), so the parameters need not stay unit length)
//   ExpMap:     omega = J_l(r) dr, the SO(3) left Jacobian (body/rotation.h)
//   CosSin:     theta_k = atan2(s_k, c_k): omega = (c_k ds_k - s_k dc_k) / (c_k^2 + s_k^2) * (Euler omega_k)
// so that Kinematics' generalised Jacobian chains them to d joint positions / d parameters
// (thesis eq. 4.9). Angles in radians throughout.
#pragma once

#include <Eigen/Core>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace priortrack {

enum class Parameterization : unsigned char { Euler, Quaternion, ExpMap, CosSin, Positions };

/// "euler", "quaternion", "expmap", "cossin", "positions".
std::string_view parameterization_name(Parameterization p) noexcept;
/// Parses parameterization_name() spellings case-insensitively, also "exp-map", "exp_map",
/// "quat", "cos-sin", "cos_sin", "position". Throws InvalidArgument listing the valid names.
Parameterization parse_parameterization(std::string_view name);
/// Why the Positions parameterisation cannot be decoded into joint angles (the message of
/// the InvalidArgument that decoding throws).
std::string positions_not_decodable_reason();

/// 3 x up-to-6 matrix of angular velocities, one column per parameter of a joint (never heap
/// allocates: a joint has at most 6 parameters, CosSin of 3 angles).
using JointAngularJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, 6>;

/// Encoder / decoder of one joint's rotation in one angular parameterisation. `axes` are the
/// joint's rotation-channel axes (0 = x, 1 = y, 2 = z) in composition order, 1 to 3 of them;
/// native angles are passed in that same order. Value type.
class JointRotationCodec {
 public:
  /// Throws InvalidArgument for Positions or a bad axis list.
  JointRotationCodec(Parameterization parameterization, std::vector<int> axes);

  Parameterization parameterization() const noexcept { return parameterization_; }
  const std::vector<int>& axes() const noexcept { return axes_; }
  int num_angles() const noexcept { return static_cast<int>(axes_.size()); }
  /// Number of parameters: Euler n, Quaternion 4, ExpMap 3, CosSin 2n.
  int size() const noexcept;
  /// Name suffix of parameter k: "qw" "qx" "qy" "qz", "ex" "ey" "ez"; for Euler and CosSin the
  /// pose layout names parameters after the channel ("Xrotation", "Xrotation.cos"), so these
  /// return "" and the channel is angle_of(k).
  std::string_view suffix(int k) const noexcept;
  /// For Euler and CosSin, the angle (composition index) parameter k belongs to; -1 otherwise.
  int angle_of(int k) const noexcept;

  /// Parameters of the native angles. `previous` (size() values, optional): the same joint's
  /// parameters in the previous frame, for continuity (Euler: 2 pi unwrapping; Quaternion:
  /// hemisphere; ExpMap: 2 pi k shells; CosSin: none needed).
  void encode(std::span<const double> angles, std::span<double> params, std::span<const double> previous = {}) const;

  /// R of the parameters; with J_omega_params (3 x size()) the DOF-frame angular velocity per
  /// parameter (header). Quaternion: throws InvalidArgument for a zero quaternion. CosSin with
  /// c = s = 0: angle 0 and zero derivative (the direction is undefined there).
  Eigen::Matrix3d rotation(std::span<const double> params, JointAngularJacobian* J_omega_params = nullptr) const;

  /// Native angles of the parameters. `reference` (num_angles() values, optional): angles to
  /// stay near (e.g. the previous frame) — used by CosSin (2 pi unwrap) and by Quaternion and
  /// ExpMap (nearest Euler solution, keeping the reference third angle at gimbal lock). Euler
  /// parameters are returned unchanged. For Quaternion / ExpMap on a 1- or 2-DOF joint the
  /// rotation may lie outside what the channels can express; it is then projected: one axis a,
  /// the rotation about a nearest R (the twist of R about a); two axes a, b, the Tait-Bryan
  /// decomposition R = R_a R_b R_c whose third angle is nearest 0, without R_c. `residual`
  /// (optional) receives the angle of the unexplained rotation (radians).
  void decode(std::span<const double> params, std::span<double> angles, std::span<const double> reference = {},
              double* residual = nullptr) const;

  /// The rotation the joint's own channels give for these parameters — R_{a_1}(t_1) ... with
  /// t = decode(params, reference) — and, with J_omega_params, its DOF-frame angular velocity
  /// per parameter. It equals rotation() except for Quaternion / ExpMap on a 1- or 2-DOF joint,
  /// where a parameter vector off the joint's family (e.g. a GP mean) is projected onto it as
  /// in decode(). Derivatives of the projection: one axis, theta = atan2(y, x) with
  /// y = R(c,b) - R(b,c), x = R(b,b) + R(c,c) differentiated under dR = [w]x R; two axes,
  /// d(t_a, t_b, t_c) = E^-1 w with E = [e_a, R_a e_b, R_a R_b e_c] (pseudo-inverse where E is
  /// singular, i.e. where the projection itself is ill-defined). Pose layouts use it so that
  /// their decode Jacobian is that of decode().
  Eigen::Matrix3d projected_rotation(std::span<const double> params, std::span<const double> reference,
                                     JointAngularJacobian* J_omega_params = nullptr) const;

 private:
  Parameterization parameterization_;
  std::vector<int> axes_;
};

// ---- quaternion and exponential-map helpers (w, x, y, z order) -----------------------------

/// Unit quaternion of R_{axes[0]}(angles[0]) * R_{axes[1]}(angles[1]) * ..., canonical
/// (w >= 0; at w = 0 the first non-zero vector component is made positive).
Eigen::Vector4d euler_axes_to_quaternion(std::span<const int> axes, std::span<const double> angles);
/// q or -q, whichever is nearer `previous` (q . previous >= 0).
Eigen::Vector4d quaternion_near(const Eigen::Vector4d& q, const Eigen::Vector4d& previous);
/// Rotation vector of a unit quaternion with |r| <= pi.
Eigen::Vector3d quaternion_to_expmap(const Eigen::Vector4d& q);
/// Among r + 2 pi k r/|r| (k integer, including the opposite direction), the one nearest
/// `previous`; when r = 0 the axis of `previous` is used.
Eigen::Vector3d expmap_near(const Eigen::Vector3d& r, const Eigen::Vector3d& previous);

// ---- positional parameterisation -----------------------------------------------------------

/// The root's heading frame: world_R_heading = rotation about `up` (unit) by the heading angle
/// psi of the root, so that heading_R_world = world_R_heading^T removes the root's rotation
/// about the vertical axis only (tilt and roll stay). psi is the angle about `up` from a
/// reference horizontal axis h (the world axis after `up` in x -> y -> z -> x order, made
/// horizontal; Y-up: h = +Z, Z-up: h = +X) to the horizontal part of world_R_root * h. When
/// that part vanishes (root's h axis vertical) the axis up x h is used instead.
Eigen::Matrix3d heading_R_world(const Eigen::Matrix3d& world_R_root, const Eigen::Vector3d& up);

}  // namespace priortrack
