#include "priortrack/body/rotation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>

#include "priortrack/core/error.h"

namespace priortrack {

namespace {
constexpr double kPi = std::numbers::pi;

// +1 if (i, j, k) is an even permutation of (0, 1, 2), -1 if odd.
double parity(int i, int j) {
  return ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
}

// Angle of a rotation known to be about axis `a`.
double angle_about(const Eigen::Matrix3d& m, int a) {
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  return std::atan2(m(c, b) - m(b, c), m(b, b) + m(c, c));
}

double rotation_angle(const Eigen::Matrix3d& m) {
  const double c = std::clamp((m.trace() - 1.0) / 2.0, -1.0, 1.0);
  // acos loses precision near 0; use the skew part.
  const Eigen::Vector3d w(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
  return std::atan2(0.5 * w.norm(), c);
}

double angle_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  double d = 0;
  for (int i = 0; i < 3; ++i) d += std::abs(a[i] - b[i]);
  return d;
}
}  // namespace

AxisOrder parse_axis_order(std::string_view order) {
  if (order.size() != 3) throw InvalidArgument("rotation order '" + std::string(order) + "': expected three axes such as ZXY");
  AxisOrder out{};
  for (int i = 0; i < 3; ++i) {
    const char ch = static_cast<char>(std::toupper(static_cast<unsigned char>(order[static_cast<size_t>(i)])));
    if (ch < 'X' || ch > 'Z') throw InvalidArgument("rotation order '" + std::string(order) + "': axes must be X, Y or Z");
    out[static_cast<size_t>(i)] = ch - 'X';
  }
  if (out[0] == out[1] || out[1] == out[2])
    throw InvalidArgument("rotation order '" + std::string(order) + "': consecutive axes must differ");
  return out;
}

std::string axis_order_name(const AxisOrder& order) {
  std::string s;
  for (int a : order) s += static_cast<char>('X' + a);
  return s;
}

Eigen::Matrix3d axis_rotation(int axis, double angle) {
  const double s = std::sin(angle), c = std::cos(angle);
  Eigen::Matrix3d r;
  switch (axis) {
    case 0: r << 1, 0, 0, 0, c, -s, 0, s, c; break;
    case 1: r << c, 0, s, 0, 1, 0, -s, 0, c; break;
    default: r << c, -s, 0, s, c, 0, 0, 0, 1; break;
  }
  return r;
}

Eigen::Matrix3d euler_to_matrix(const AxisOrder& order, const Eigen::Vector3d& angles) {
  return axis_rotation(order[0], angles[0]) * axis_rotation(order[1], angles[1]) * axis_rotation(order[2], angles[2]);
}

Eigen::Vector3d matrix_to_euler(const Eigen::Matrix3d& r, const AxisOrder& order, const Eigen::Vector3d* reference) {
  const int i = order[0], j = order[1];
  Eigen::Vector3d t;
  bool gimbal = false;
  if (order[2] != i) {  // Tait–Bryan
    const int k = order[2];
    const double s = parity(i, j);
    const double sin_mid = std::clamp(s * r(i, k), -1.0, 1.0);
    t[1] = std::asin(sin_mid);
    const double cos_mid = std::sqrt(std::max(0.0, 1.0 - sin_mid * sin_mid));
    if (cos_mid > 1e-9) {
      t[0] = std::atan2(-s * r(j, k), r(k, k));
      t[2] = std::atan2(-s * r(i, j), r(i, i));
    } else {
      gimbal = true;
    }
  } else {  // proper Euler
    const int k = 3 - i - j;
    const double s = parity(i, j);
    const double sin_mid = std::sqrt(r(i, j) * r(i, j) + r(i, k) * r(i, k));
    t[1] = std::atan2(sin_mid, r(i, i));
    if (sin_mid > 1e-9) {
      t[0] = std::atan2(r(j, i), -s * r(k, i));
      t[2] = std::atan2(r(i, j), s * r(i, k));
    } else {
      gimbal = true;
    }
  }
  if (gimbal) {
    // Only a combination of the outer angles is determined: keep the reference third angle.
    t[2] = reference ? (*reference)[2] : 0.0;
    const Eigen::Matrix3d m = r * axis_rotation(order[2], -t[2]) * axis_rotation(order[1], -t[1]);
    t[0] = angle_about(m, order[0]);
  }
  if (reference == nullptr) return t;

  // Two equivalent solutions (plus 2*pi shifts): pick the one nearest the reference.
  Eigen::Vector3d alt;
  if (order[2] != order[0]) alt << t[0] + kPi, kPi - t[1], t[2] + kPi;
  else alt << t[0] + kPi, -t[1], t[2] + kPi;
  Eigen::Vector3d best = t;
  double best_d = 1e300;
  for (const Eigen::Vector3d& cand : {t, alt}) {
    Eigen::Vector3d u;
    for (int a = 0; a < 3; ++a) u[a] = unwrap_near(cand[a], (*reference)[a]);
    const double d = angle_distance(u, *reference);
    if (d < best_d) {
      best_d = d;
      best = u;
    }
  }
  if (gimbal) best[2] = (*reference)[2];
  return best;
}

void fit_axis_angles(const Eigen::Matrix3d& r, std::span<const int> axes, std::span<double> angles,
                     std::span<const double> reference, double* residual) {
  const size_t n = axes.size();
  if (n == 0 || n > 3 || angles.size() != n || (!reference.empty() && reference.size() != n))
    throw InvalidArgument("fit_axis_angles: expected 1 to 3 axes with matching angle and reference spans");
  AxisOrder order{};
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  for (size_t a = 0; a < n; ++a) {
    order[a] = axes[a];
    if (!reference.empty()) ref[static_cast<Eigen::Index>(a)] = reference[a];
  }
  if (n == 1) {
    order[1] = (axes[0] + 1) % 3;
    order[2] = (axes[0] + 2) % 3;
  } else if (n == 2) {
    if (axes[0] == axes[1]) throw InvalidArgument("fit_axis_angles: consecutive axes must differ");
    order[2] = 3 - axes[0] - axes[1];
  } else if (axes[0] == axes[1] || axes[1] == axes[2]) {
    throw InvalidArgument("fit_axis_angles: consecutive axes must differ");
  }
  Eigen::Vector3d t = matrix_to_euler(r, order, reference.empty() ? nullptr : &ref);
  if (n < 3) {
    // Of the two equivalent decompositions, the one whose dropped angles are smallest fits
    // best (the other leaves a rotation of ~pi unexplained); among the 2 pi shifts of the
    // kept angles, the one nearest the reference.
    Eigen::Vector3d alt;
    if (order[2] != order[0]) alt << t[0] + kPi, kPi - t[1], t[2] + kPi;
    else alt << t[0] + kPi, -t[1], t[2] + kPi;
    auto dropped = [&](const Eigen::Vector3d& c) {
      double m = 0;
      for (size_t a = n; a < 3; ++a) m += std::abs(wrap_angle(c[static_cast<Eigen::Index>(a)]));
      return m;
    };
    if (dropped(alt) < dropped(t) - 1e-12) t = alt;
    for (size_t a = 0; a < n; ++a) {
      const auto i = static_cast<Eigen::Index>(a);
      t[i] = reference.empty() ? wrap_angle(t[i]) : unwrap_near(t[i], ref[i]);
    }
  }
  for (size_t a = 0; a < n; ++a) angles[a] = t[static_cast<Eigen::Index>(a)];
  if (residual) {
    Eigen::Matrix3d fitted = Eigen::Matrix3d::Identity();
    for (size_t a = 0; a < n; ++a) fitted = fitted * axis_rotation(axes[a], angles[a]);
    *residual = rotation_angle(fitted.transpose() * r);
  }
}

double wrap_angle(double angle) noexcept {
  double a = std::remainder(angle, 2.0 * kPi);  // in [-pi, pi]
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

double unwrap_near(double angle, double reference) noexcept {
  return reference + wrap_angle(angle - reference);
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

namespace {
// Below this angle the trigonometric ratios of the exponential map lose digits to
// cancellation; their Taylor series (truncated after the theta^4 terms) are exact to
// double precision there.
constexpr double kSmallAngle = 1e-4;
}  // namespace

Eigen::Matrix3d so3_exp(const Eigen::Vector3d& r) { return so3_exp(r, nullptr); }

Eigen::Matrix3d so3_exp(const Eigen::Vector3d& r, Eigen::Matrix3d* left_jacobian) {
  const double theta2 = r.squaredNorm();
  const double theta = std::sqrt(theta2);
  double a, b, c;  // sin(t)/t, (1 - cos(t))/t^2, (t - sin(t))/t^3
  if (theta < kSmallAngle) {
    a = 1.0 - theta2 / 6.0 + theta2 * theta2 / 120.0;
    b = 0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0;
    c = 1.0 / 6.0 - theta2 / 120.0 + theta2 * theta2 / 5040.0;
  } else {
    const double s = std::sin(theta);
    a = s / theta;
    b = (1.0 - std::cos(theta)) / theta2;
    c = (theta - s) / (theta2 * theta);
  }
  const Eigen::Matrix3d k = skew(r);
  const Eigen::Matrix3d k2 = k * k;
  if (left_jacobian) *left_jacobian = Eigen::Matrix3d::Identity() + b * k + c * k2;
  return Eigen::Matrix3d::Identity() + a * k + b * k2;
}

Eigen::Vector3d so3_log(const Eigen::Matrix3d& m) {
  Eigen::Quaterniond q(m);  // Shepperd's method: robust for every angle
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double n = v.norm();
  const double w = q.w();
  // r = 2 atan2(n, w) v / n; for small n use atan(x)/x = 1 - x^2/3 with x = n/w (w ~ 1 there).
  double scale;
  if (n < kSmallAngle) scale = 2.0 / w * (1.0 - n * n / (3.0 * w * w));
  else scale = 2.0 * std::atan2(n, w) / n;
  return scale * v;
}

Eigen::Matrix3d so3_left_jacobian(const Eigen::Vector3d& r) {
  const double theta2 = r.squaredNorm();
  const double theta = std::sqrt(theta2);
  double b, c;  // (1 - cos t)/t^2 and (t - sin t)/t^3
  if (theta < kSmallAngle) {
    b = 0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0;
    c = 1.0 / 6.0 - theta2 / 120.0 + theta2 * theta2 / 5040.0;
  } else {
    b = (1.0 - std::cos(theta)) / theta2;
    c = (theta - std::sin(theta)) / (theta2 * theta);
  }
  const Eigen::Matrix3d k = skew(r);
  return Eigen::Matrix3d::Identity() + b * k + c * (k * k);
}

Eigen::Matrix3d so3_left_jacobian_inverse(const Eigen::Vector3d& r) {
  const double theta2 = r.squaredNorm();
  const double theta = std::sqrt(theta2);
  double d;  // (1 - t sin t / (2 (1 - cos t))) / t^2
  if (theta < kSmallAngle) {
    d = 1.0 / 12.0 + theta2 / 720.0 + theta2 * theta2 / 30240.0;
  } else {
    const double n = std::round(theta / (2.0 * kPi));
    if (n > 0 && std::abs(theta - 2.0 * kPi * n) < 1e-9)
      throw InvalidArgument("so3_left_jacobian_inverse: |r| = " + std::to_string(theta) +
                            " is a multiple of 2*pi, where the exponential map is singular");
    d = (1.0 - theta * std::sin(theta) / (2.0 * (1.0 - std::cos(theta)))) / theta2;
  }
  const Eigen::Matrix3d k = skew(r);
  return Eigen::Matrix3d::Identity() - 0.5 * k + d * (k * k);
}

}  // namespace priortrack
