#include "priortrack/motion/parameterization.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <numbers>

#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"

namespace priortrack {

namespace {
constexpr double kPi = std::numbers::pi;

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

void require_size(std::span<const double> s, size_t n, const char* what) {
  if (s.size() != n)
    throw InvalidArgument(std::string("joint rotation codec: ") + what + " has " + std::to_string(s.size()) +
                          " values, expected " + std::to_string(n));
}

// Angles about `axes` reproducing r (body/rotation.h fit_axis_angles), with the two-axis case
// done here: fit_axis_angles decomposes into three Tait-Bryan angles and keeps the first two,
// choosing between the two equivalent decompositions by nearness to the reference (or the
// principal range), which can pick the one whose dropped third angle is pi, so that even a
// rotation inside the two-axis family comes back wrong (e.g. R_x(a) R_z(b) with |b| > pi/2).
// Here the decomposition whose third angle is nearest 0 is kept, then the two angles are
// unwrapped towards the reference.
void fit_rotation(const Eigen::Matrix3d& r, const std::vector<int>& axes, std::span<double> angles,
                  std::span<const double> reference, double* residual) {
  if (axes.size() != 2) {
    fit_axis_angles(r, axes, angles, reference, residual);
    return;
  }
  const AxisOrder order = {axes[0], axes[1], 3 - axes[0] - axes[1]};
  const Eigen::Vector3d t = matrix_to_euler(r, order);
  const Eigen::Vector3d alt(t[0] + kPi, kPi - t[1], t[2] + kPi);
  const Eigen::Vector3d& best = std::abs(wrap_angle(t[2])) <= std::abs(wrap_angle(alt[2])) ? t : alt;
  for (size_t k = 0; k < 2; ++k) {
    const double a = wrap_angle(best[static_cast<Eigen::Index>(k)]);
    angles[k] = reference.empty() ? a : unwrap_near(a, reference[k]);
  }
  if (residual) {
    const Eigen::Matrix3d fitted = axis_rotation(axes[0], angles[0]) * axis_rotation(axes[1], angles[1]);
    *residual = so3_log(fitted.transpose() * r).norm();
  }
}

Eigen::Vector4d canonical(Eigen::Vector4d q) {
  if (q[0] < 0) return -q;
  if (q[0] == 0) {
    for (int i = 1; i < 4; ++i) {
      if (q[i] != 0) return q[i] < 0 ? Eigen::Vector4d(-q) : q;
    }
  }
  return q;
}
}  // namespace

std::string_view parameterization_name(Parameterization p) noexcept {
  switch (p) {
    case Parameterization::Euler: return "euler";
    case Parameterization::Quaternion: return "quaternion";
    case Parameterization::ExpMap: return "expmap";
    case Parameterization::CosSin: return "cossin";
    case Parameterization::Positions: return "positions";
  }
  return "?";
}

Parameterization parse_parameterization(std::string_view name) {
  const std::string n = lower(name);
  if (n == "euler") return Parameterization::Euler;
  if (n == "quaternion" || n == "quat") return Parameterization::Quaternion;
  if (n == "expmap" || n == "exp-map" || n == "exp_map") return Parameterization::ExpMap;
  if (n == "cossin" || n == "cos-sin" || n == "cos_sin") return Parameterization::CosSin;
  if (n == "positions" || n == "position") return Parameterization::Positions;
  throw InvalidArgument("unknown pose parameterization '" + std::string(name) +
                        "': expected one of euler, quaternion, expmap, cossin, positions");
}

std::string positions_not_decodable_reason() {
  return "the 3D joint-position parameterization (thesis 7.1.1) cannot be decoded into joint angles: positions "
         "do not determine the twist of a bone about its own axis, and regressed positions do not keep the "
         "skeleton's bone lengths, so no exact inverse exists; use an angular parameterization (euler, "
         "quaternion, expmap, cossin) for models whose output must drive the skeleton";
}

// ---- quaternion / exp-map helpers ---------------------------------------------------------

Eigen::Vector4d euler_axes_to_quaternion(std::span<const int> axes, std::span<const double> angles) {
  if (axes.size() != angles.size()) throw InvalidArgument("euler_axes_to_quaternion: axes and angles differ in length");
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (size_t i = 0; i < axes.size(); ++i) {
    const double h = 0.5 * angles[i];
    Eigen::Quaterniond e(std::cos(h), 0, 0, 0);
    e.vec()[axes[i]] = std::sin(h);
    q = q * e;
  }
  return canonical(Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()));
}

Eigen::Vector4d quaternion_near(const Eigen::Vector4d& q, const Eigen::Vector4d& previous) {
  return q.dot(previous) < 0 ? Eigen::Vector4d(-q) : q;
}

Eigen::Vector3d quaternion_to_expmap(const Eigen::Vector4d& q_in) {
  const Eigen::Vector4d q = canonical(q_in.normalized());
  const Eigen::Vector3d v = q.tail<3>();
  const double n = v.norm(), w = q[0];
  // r = 2 atan2(n, w) v / n; near the identity atan(x)/x = 1 - x^2/3 (x = n/w, w ~ 1).
  const double scale = n < 1e-4 ? 2.0 / w * (1.0 - n * n / (3.0 * w * w)) : 2.0 * std::atan2(n, w) / n;
  return scale * v;
}

Eigen::Vector3d expmap_near(const Eigen::Vector3d& r, const Eigen::Vector3d& previous) {
  const double theta = r.norm();
  Eigen::Vector3d axis;
  if (theta > 1e-12) axis = r / theta;
  else if (previous.norm() > 1e-12) axis = previous.normalized();
  else return r;
  // |(theta + 2 pi k) axis - previous|^2 is a parabola in s = theta + 2 pi k with its minimum at
  // s = axis . previous: the best k is next to that.
  const double k0 = std::round((axis.dot(previous) - theta) / (2 * kPi));
  Eigen::Vector3d best = r;
  double best_d = (r - previous).squaredNorm();
  for (double k = k0 - 1; k <= k0 + 1; k += 1) {
    const Eigen::Vector3d cand = theta > 1e-12 ? Eigen::Vector3d((theta + 2 * kPi * k) * axis)
                                               : Eigen::Vector3d(r + 2 * kPi * k * axis);
    const double d = (cand - previous).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = cand;
    }
  }
  return best;
}

// ---- codec ----------------------------------------------------------------------------------

JointRotationCodec::JointRotationCodec(Parameterization parameterization, std::vector<int> axes)
    : parameterization_(parameterization), axes_(std::move(axes)) {
  if (parameterization_ == Parameterization::Positions)
    throw InvalidArgument("joint rotation codec: 'positions' is not an angular parameterization");
  if (axes_.empty() || axes_.size() > 3)
    throw InvalidArgument("joint rotation codec: expected 1 to 3 rotation axes, found " + std::to_string(axes_.size()));
  for (int a : axes_)
    if (a < 0 || a > 2) throw InvalidArgument("joint rotation codec: axis " + std::to_string(a) + " is not 0, 1 or 2");
}

int JointRotationCodec::size() const noexcept {
  switch (parameterization_) {
    case Parameterization::Euler: return num_angles();
    case Parameterization::Quaternion: return 4;
    case Parameterization::ExpMap: return 3;
    case Parameterization::CosSin: return 2 * num_angles();
    case Parameterization::Positions: break;
  }
  return 0;
}

std::string_view JointRotationCodec::suffix(int k) const noexcept {
  static constexpr std::string_view kQuat[] = {"qw", "qx", "qy", "qz"};
  static constexpr std::string_view kExp[] = {"ex", "ey", "ez"};
  if (parameterization_ == Parameterization::Quaternion && k >= 0 && k < 4) return kQuat[k];
  if (parameterization_ == Parameterization::ExpMap && k >= 0 && k < 3) return kExp[k];
  return "";
}

int JointRotationCodec::angle_of(int k) const noexcept {
  if (parameterization_ == Parameterization::Euler) return k;
  if (parameterization_ == Parameterization::CosSin) return k / 2;
  return -1;
}

void JointRotationCodec::encode(std::span<const double> angles, std::span<double> params,
                                std::span<const double> previous) const {
  require_size(angles, axes_.size(), "angles");
  if (params.size() != static_cast<size_t>(size()))
    throw InvalidArgument("joint rotation codec: params has " + std::to_string(params.size()) + " values, expected " +
                          std::to_string(size()));
  if (!previous.empty()) require_size(previous, static_cast<size_t>(size()), "previous");
  switch (parameterization_) {
    case Parameterization::Euler:
      for (size_t k = 0; k < angles.size(); ++k) params[k] = previous.empty() ? angles[k] : unwrap_near(angles[k], previous[k]);
      return;
    case Parameterization::CosSin:
      for (size_t k = 0; k < angles.size(); ++k) {
        params[2 * k] = std::cos(angles[k]);
        params[2 * k + 1] = std::sin(angles[k]);
      }
      return;
    case Parameterization::Quaternion: {
      Eigen::Vector4d q = euler_axes_to_quaternion(axes_, angles);
      if (!previous.empty()) q = quaternion_near(q, Eigen::Vector4d(previous[0], previous[1], previous[2], previous[3]));
      for (int i = 0; i < 4; ++i) params[static_cast<size_t>(i)] = q[i];
      return;
    }
    case Parameterization::ExpMap: {
      Eigen::Vector3d r = quaternion_to_expmap(euler_axes_to_quaternion(axes_, angles));
      if (!previous.empty()) r = expmap_near(r, Eigen::Vector3d(previous[0], previous[1], previous[2]));
      for (int i = 0; i < 3; ++i) params[static_cast<size_t>(i)] = r[i];
      return;
    }
    case Parameterization::Positions: break;
  }
  throw InternalError("joint rotation codec: unhandled parameterization");
}

Eigen::Matrix3d JointRotationCodec::rotation(std::span<const double> params, JointAngularJacobian* J) const {
  if (params.size() != static_cast<size_t>(size()))
    throw InvalidArgument("joint rotation codec: params has " + std::to_string(params.size()) + " values, expected " +
                          std::to_string(size()));
  if (J) J->setZero(3, size());
  switch (parameterization_) {
    case Parameterization::Euler:
    case Parameterization::CosSin: {
      const bool cs = parameterization_ == Parameterization::CosSin;
      Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
      for (size_t k = 0; k < axes_.size(); ++k) {
        const int a = axes_[k];
        double angle, d_dc = 0, d_ds = 0;
        if (cs) {
          const double c = params[2 * k], s = params[2 * k + 1], n2 = c * c + s * s;
          angle = std::atan2(s, c);
          if (n2 > 0) {
            d_dc = -s / n2;
            d_ds = c / n2;
          }
        } else {
          angle = params[k];
        }
        if (J) {
          const Eigen::Vector3d w = r.col(a);  // prefix product times e_a
          if (cs) {
            J->col(static_cast<Eigen::Index>(2 * k)) = d_dc * w;
            J->col(static_cast<Eigen::Index>(2 * k + 1)) = d_ds * w;
          } else {
            J->col(static_cast<Eigen::Index>(k)) = w;
          }
        }
        r = r * axis_rotation(a, angle);
      }
      return r;
    }
    case Parameterization::Quaternion: {
      const Eigen::Vector4d q(params[0], params[1], params[2], params[3]);
      const double n = q.norm();
      if (!(n > 1e-12)) throw InvalidArgument("joint rotation codec: cannot normalise the zero quaternion");
      const Eigen::Vector4d u = q / n;
      if (J) {
        const double w = u[0];
        const Eigen::Vector3d v = u.tail<3>();
        J->col(0) = -2.0 / n * v;
        J->rightCols(3) = 2.0 / n * (w * Eigen::Matrix3d::Identity() + skew(v));
      }
      return Eigen::Quaterniond(u[0], u[1], u[2], u[3]).toRotationMatrix();
    }
    case Parameterization::ExpMap: {
      const Eigen::Vector3d r(params[0], params[1], params[2]);
      if (J) *J = so3_left_jacobian(r);
      return so3_exp(r);
    }
    case Parameterization::Positions: break;
  }
  throw InternalError("joint rotation codec: unhandled parameterization");
}

void JointRotationCodec::decode(std::span<const double> params, std::span<double> angles, std::span<const double> reference,
                                double* residual) const {
  if (params.size() != static_cast<size_t>(size()))
    throw InvalidArgument("joint rotation codec: params has " + std::to_string(params.size()) + " values, expected " +
                          std::to_string(size()));
  if (angles.size() != axes_.size())
    throw InvalidArgument("joint rotation codec: angles has " + std::to_string(angles.size()) + " values, expected " +
                          std::to_string(axes_.size()));
  if (!reference.empty()) require_size(reference, axes_.size(), "reference");
  if (residual) *residual = 0;
  switch (parameterization_) {
    case Parameterization::Euler:
      std::copy(params.begin(), params.end(), angles.begin());
      return;
    case Parameterization::CosSin:
      for (size_t k = 0; k < axes_.size(); ++k) {
        const double a = std::atan2(params[2 * k + 1], params[2 * k]);
        angles[k] = reference.empty() ? a : unwrap_near(a, reference[k]);
      }
      return;
    case Parameterization::Quaternion:
    case Parameterization::ExpMap:
      fit_rotation(rotation(params), axes_, angles, reference, residual);
      return;
    case Parameterization::Positions: break;
  }
  throw InternalError("joint rotation codec: unhandled parameterization");
}

Eigen::Matrix3d JointRotationCodec::projected_rotation(std::span<const double> params, std::span<const double> reference,
                                                       JointAngularJacobian* J) const {
  const bool projects = (parameterization_ == Parameterization::Quaternion || parameterization_ == Parameterization::ExpMap) &&
                        axes_.size() < 3;
  if (!projects) return rotation(params, J);
  JointAngularJacobian omega;
  const Eigen::Matrix3d full = rotation(params, J ? &omega : nullptr);
  std::array<double, 3> t{};
  const std::span<double> angles(t.data(), axes_.size());
  decode(params, angles, reference);
  // Completion of the joint's axes to a Tait-Bryan order, and the completed decomposition of
  // `full` on the branch whose leading angles are t (same branch as decode()).
  AxisOrder order{};
  if (axes_.size() == 2) order = {axes_[0], axes_[1], 3 - axes_[0] - axes_[1]};
  else order = {axes_[0], (axes_[0] + 1) % 3, (axes_[0] + 2) % 3};
  if (axes_.size() == 1) {
    const Eigen::Vector3d ref(t[0], 0.0, 0.0);
    t[1] = matrix_to_euler(full, order, &ref)[1];
  }
  const Eigen::Matrix3d ra = axis_rotation(order[0], t[0]);
  Eigen::Matrix3d projected = ra;
  if (axes_.size() == 2) projected = ra * axis_rotation(order[1], t[1]);
  if (!J) return projected;
  Eigen::Matrix3d e;
  e.col(0) = Eigen::Vector3d::Unit(order[0]);
  e.col(1) = ra.col(order[1]);
  e.col(2) = (ra * axis_rotation(order[1], t[1])).col(order[2]);
  const Eigen::Matrix3d e_inv = std::abs(e.determinant()) > 1e-12 ? Eigen::Matrix3d(e.inverse())
                                                                   : Eigen::Matrix3d(e.completeOrthogonalDecomposition().pseudoInverse());
  const Eigen::Index n = static_cast<Eigen::Index>(axes_.size());
  *J = e.leftCols(n) * (e_inv.topRows(n) * omega);
  return projected;
}

// ---- heading frame --------------------------------------------------------------------------

Eigen::Matrix3d heading_R_world(const Eigen::Matrix3d& world_R_root, const Eigen::Vector3d& up_in) {
  if (!(up_in.norm() > 1e-12)) throw InvalidArgument("heading_R_world: zero up vector");
  const Eigen::Vector3d up = up_in.normalized();
  Eigen::Index up_axis = 0;
  up.cwiseAbs().maxCoeff(&up_axis);
  const Eigen::Vector3d e = Eigen::Vector3d::Unit((up_axis + 1) % 3);
  const Eigen::Vector3d h = (e - e.dot(up) * up).normalized();
  for (const Eigen::Vector3d& ref : {h, Eigen::Vector3d(up.cross(h))}) {
    Eigen::Vector3d f = world_R_root * ref;
    f -= f.dot(up) * up;
    if (f.norm() < 1e-6) continue;
    const double psi = std::atan2(up.dot(ref.cross(f)), ref.dot(f));
    return so3_exp(-psi * up);
  }
  throw InternalError("heading_R_world: two perpendicular horizontal axes both became vertical");
}

}  // namespace priortrack
