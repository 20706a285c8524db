// priortrack/body/rotation.h — Euler-angle compositions and decompositions for any channel
// order, angle wrapping, and continuity-preserving extraction.
//
// Convention: an order "ZXY" (axes a, b, c) means R = R_a(t0) * R_b(t1) * R_c(t2), the BVH
// convention for channels listed "Zrotation Xrotation Yrotation". Both Tait–Bryan (all axes
// distinct) and proper Euler orders (a == c) are supported. Angles in radians.
#pragma once

#include <Eigen/Core>
#include <array>
#include <span>
#include <string>
#include <string_view>

namespace priortrack {

using AxisOrder = std::array<int, 3>;

/// Parses "ZXY", "xyz", "ZYZ"... Throws InvalidArgument for anything else.
AxisOrder parse_axis_order(std::string_view order);
std::string axis_order_name(const AxisOrder& order);

/// Rotation about the unit axis 0 (x), 1 (y) or 2 (z).
Eigen::Matrix3d axis_rotation(int axis, double angle);

Eigen::Matrix3d euler_to_matrix(const AxisOrder& order, const Eigen::Vector3d& angles);

/// Angles t with euler_to_matrix(order, t) == r. Without a reference the middle angle is in
/// [-pi/2, pi/2] (Tait–Bryan) or [0, pi] (proper Euler) and the others in (-pi, pi]. With a
/// reference (e.g. the previous frame), the equivalent solution closest to it is returned,
/// including 2*pi shifts, and at gimbal lock the third angle keeps the reference value.
Eigen::Vector3d matrix_to_euler(const Eigen::Matrix3d& r, const AxisOrder& order,
                                const Eigen::Vector3d* reference = nullptr);

/// Angles of 1, 2 or 3 elementary rotations about `axes` (composition order) that best
/// reproduce `r`: exact when r lies in that family. `residual` (optional) receives the angle
/// of the rotation left unexplained (radians). `reference` as for matrix_to_euler.
void fit_axis_angles(const Eigen::Matrix3d& r, std::span<const int> axes, std::span<double> angles,
                     std::span<const double> reference = {}, double* residual = nullptr);

/// Angle wrapped to (-pi, pi].
double wrap_angle(double angle) noexcept;
/// The angle equivalent to `angle` modulo 2*pi that is closest to `reference`.
double unwrap_near(double angle, double reference) noexcept;

/// Skew-symmetric matrix [v]x with [v]x w = v x w.
Eigen::Matrix3d skew(const Eigen::Vector3d& v);

// ---- SO(3) exponential map ------------------------------------------------------------------
// Rotation vectors r (radians): the rotation by |r| about r / |r|. Derivatives use the left
// (spatial) perturbation dR = [w]x R, the convention of body/kinematics.h, so that
//   so3_exp(r + dr) = so3_exp(so3_left_jacobian(r) * dr) * so3_exp(r) + O(|dr|^2).
// (Added for motion/parameterization.h's exponential-map encoding, thesis ch. 7.1.1.)

/// exp([r]x) by Rodrigues' formula, with Taylor series below |r| = 1e-4 so that it is accurate
/// to machine precision near the identity.
Eigen::Matrix3d so3_exp(const Eigen::Vector3d& r);
/// so3_exp(r) and, when not null, so3_left_jacobian(r) from one evaluation of sin and cos.
Eigen::Matrix3d so3_exp(const Eigen::Vector3d& r, Eigen::Matrix3d* left_jacobian);

/// Principal logarithm: r with |r| in [0, pi] and so3_exp(r) == m (m orthonormal, det +1).
/// Computed through the unit quaternion, so it is accurate near 0 and near pi; at exactly pi
/// the sign of r is arbitrary (r and -r are the same rotation).
Eigen::Vector3d so3_log(const Eigen::Matrix3d& m);

/// Left Jacobian J_l(r) = sum_k [r]x^k / (k+1)!: the angular velocity (left perturbation) that
/// a change dr of the rotation vector induces, w = J_l(r) dr. Series below |r| = 1e-4.
Eigen::Matrix3d so3_left_jacobian(const Eigen::Vector3d& r);

/// Inverse of the left Jacobian; singular at |r| = 2*pi*n (n > 0), the exp-map discontinuity
/// the thesis mentions (ch. 7.1.1). Throws InvalidArgument within 1e-9 of such a radius.
Eigen::Matrix3d so3_left_jacobian_inverse(const Eigen::Vector3d& r);

}  // namespace priortrack
