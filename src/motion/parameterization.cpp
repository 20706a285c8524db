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

// Projection of a rotation onto a 1- or 2-DOF joint's family (Quaternion / ExpMap decoding).
//
// One axis a (b, c the next axes): the rotation about a nearest r in the Frobenius norm, i.e.
// the twist of r about a, theta = atan2(y, x) with y = r(c,b) - r(b,c), x = r(b,b) + r(c,c).
// Under dr = [w]x r, dy = w . (r_b x e_c - r_c x e_b) and dx = w . (r_b x e_b + r_c x e_c)
// (r_b = column b), so d theta = g . w with g = (x dy/dw - y dx/dw) / (x^2 + y^2).
//
// Two axes (a, b; c completes a Tait-Bryan order): the decomposition r = R_a R_b R_c whose
// third angle is nearest 0, dropping it. (body/rotation.h fit_axis_angles keeps whichever of
// the two equivalent decompositions is nearer the reference or the principal range, which can
// be the one whose dropped third angle is pi, so that even R_x(a) R_z(b) with |b| > pi/2 comes
// back wrong; hence this local version.) Derivative: with E = [e_a, R_a e_b, R_a R_b e_c],
// d(t_a, t_b, t_c) = E^-1 w.
struct Projection {
  std::array<double, 2> angles{};  // wrapped to (-pi, pi]
  std::array<Eigen::Vector3d, 2> gradient;  // d angle_k / d w (DOF-frame angular velocity of r)
};

Projection project_onto_axes(const Eigen::Matrix3d& r, const std::vector<int>& axes, bool with_gradient) {
  Projection out;
  if (axes.size() == 1) {
    const int a = axes[0], b = (a + 1) % 3, c = (a + 2) % 3;
    const double y = r(c, b) - r(b, c), x = r(b, b) + r(c, c);
    out.angles[0] = std::atan2(y, x);
    if (with_gradient) {
      const double n2 = x * x + y * y;
      const Eigen::Vector3d rb = r.col(b), rc = r.col(c);
      const Eigen::Vector3d eb = Eigen::Vector3d::Unit(b), ec = Eigen::Vector3d::Unit(c);
      const Eigen::Vector3d dy = rb.cross(ec) - rc.cross(eb), dx = rb.cross(eb) + rc.cross(ec);
      out.gradient[0] = n2 > 0 ? Eigen::Vector3d((x * dy - y * dx) / n2) : Eigen::Vector3d::Zero();
    }
    return out;
  }
  const AxisOrder order = {axes[0], axes[1], 3 - axes[0] - axes[1]};
  const Eigen::Vector3d t = matrix_to_euler(r, order);
  const Eigen::Vector3d alt(t[0] + kPi, kPi - t[1], t[2] + kPi);
  const Eigen::Vector3d& best = std::abs(wrap_angle(t[2])) <= std::abs(wrap_angle(alt[2])) ? t : alt;
  out.angles = {wrap_angle(best[0]), wrap_angle(best[1])};
  if (with_gradient) {
    const Eigen::Matrix3d ra = axis_rotation(order[0], out.angles[0]);
    Eigen::Matrix3d e;
    e.col(0) = Eigen::Vector3d::Unit(order[0]);
    e.col(1) = ra.col(order[1]);
    e.col(2) = (ra * axis_rotation(order[1], out.angles[1])).col(order[2]);
    // Singular where the completion's middle angle is +-pi/2: the projection is ill-defined
    // there; the pseudo-inverse keeps the result finite.
    const Eigen::Matrix3d e_inv = std::abs(e.determinant()) > 1e-12 ? Eigen::Matrix3d(e.inverse())
                                                                     : Eigen::Matrix3d(e.completeOrthogonalDecomposition().pseudoInverse());
    out.gradient[0] = e_inv.row(0).transpose();
    out.gradient[1] = e_inv.row(1).transpose();
  }
  return out;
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
      if (!J) return so3_exp(r);
      Eigen::Matrix3d left;
      const Eigen::Matrix3d rot = so3_exp(r, &left);
      *J = left;
      return rot;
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
    case Parameterization::ExpMap: {
      const Eigen::Matrix3d r = rotation(params);
      if (axes_.size() == 3) {
        fit_axis_angles(r, axes_, angles, reference, residual);
        return;
      }
      const Projection proj = project_onto_axes(r, axes_, false);
      Eigen::Matrix3d fitted = Eigen::Matrix3d::Identity();
      for (size_t k = 0; k < axes_.size(); ++k) {
        angles[k] = reference.empty() ? proj.angles[k] : unwrap_near(proj.angles[k], reference[k]);
        fitted = fitted * axis_rotation(axes_[k], proj.angles[k]);
      }
      if (residual) *residual = so3_log(fitted.transpose() * r).norm();
      return;
    }
    case Parameterization::Positions: break;
  }
  throw InternalError("joint rotation codec: unhandled parameterization");
}

Eigen::Matrix3d JointRotationCodec::projected_rotation(std::span<const double> params, std::span<const double> reference,
                                                       JointAngularJacobian* J) const {
  const bool projects = (parameterization_ == Parameterization::Quaternion || parameterization_ == Parameterization::ExpMap) &&
                        axes_.size() < 3;
  if (!projects) return rotation(params, J);
  if (!reference.empty()) require_size(reference, axes_.size(), "reference");
  JointAngularJacobian omega;
  const Eigen::Matrix3d full = rotation(params, J ? &omega : nullptr);
  const Projection proj = project_onto_axes(full, axes_, J != nullptr);
  // The projected rotation R_a(t_a) [R_b(t_b)] turns by e_a dt_a [+ R_a e_b dt_b].
  Eigen::Matrix3d projected = axis_rotation(axes_[0], proj.angles[0]);
  if (J) J->noalias() = Eigen::Vector3d::Unit(axes_[0]) * (proj.gradient[0].transpose() * omega);
  if (axes_.size() == 2) {
    if (J) J->noalias() += projected.col(axes_[1]) * (proj.gradient[1].transpose() * omega);
    projected = projected * axis_rotation(axes_[1], proj.angles[1]);
  }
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
