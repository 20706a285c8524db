#include "priortrack/track/orientation_smoothness_cost.h"
#include "priortrack/track/second_difference_cost.h"

#include <ceres/rotation.h>

#include <cmath>
#include <cstring>

#include "cost_support.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"

namespace priortrack::costs {

namespace {
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using detail::all_finite;
}  // namespace

// ---- SecondDifferenceCost ----------------------------------------------------------------

SecondDifferenceCost::SecondDifferenceCost(int size, double sigma) : n_(size), inv_sigma_(1.0 / sigma) {
  set_num_residuals(size);
  for (int i = 0; i < 3; ++i) mutable_parameter_block_sizes()->push_back(size);
}

bool SecondDifferenceCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  for (int i = 0; i < n_; ++i)
    residuals[i] = inv_sigma_ * (parameters[2][i] - 2.0 * parameters[1][i] + parameters[0][i]);
  if (jacobians) {
    static constexpr double kCoefficient[3] = {1.0, -2.0, 1.0};
    for (int b = 0; b < 3; ++b) {
      if (!jacobians[b]) continue;
      Eigen::Map<RowMatrix> J(jacobians[b], n_, n_);
      J.setZero();
      J.diagonal().setConstant(kCoefficient[b] * inv_sigma_);
    }
  }
  return true;
}

// ---- OrientationSmoothness ---------------------------------------------------------------

template <typename T>
bool OrientationSmoothnessFunctor::operator()(const T* phi_a, const T* phi_b, const T* phi_c, T* residual) const {
  using M3 = Eigen::Matrix<T, 3, 3>;
  auto rotation = [](const T* phi, const Eigen::Matrix3d& Q) {
    T m[9];
    ceres::AngleAxisToRotationMatrix(phi, ceres::ColumnMajorAdapter3x3(m));
    M3 R;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) R(r, c) = m[c * 3 + r];
    return M3(R * Q.cast<T>());
  };
  const M3 a = rotation(phi_a, *Q_a), b = rotation(phi_b, *Q_b), c = rotation(phi_c, *Q_c);
  const M3 predicted = hold ? b : M3(b * a.transpose() * b);  // hold, or constant angular velocity
  const M3 e = c * predicted.transpose();
  T m[9];
  for (int cc = 0; cc < 3; ++cc)
    for (int r = 0; r < 3; ++r) m[cc * 3 + r] = e(r, cc);
  T aa[3];
  ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(static_cast<const T*>(m)), aa);
  for (int i = 0; i < 3; ++i) residual[i] = aa[i] * T(inv_sigma);
  return true;
}

ceres::CostFunction* make_orientation_smoothness(const Eigen::Matrix3d* Q_a, const Eigen::Matrix3d* Q_b,
                                                 const Eigen::Matrix3d* Q_c, double sigma, bool hold) {
  return new ceres::AutoDiffCostFunction<OrientationSmoothnessFunctor, 3, 3, 3, 3>(
      new OrientationSmoothnessFunctor{Q_a, Q_b, Q_c, 1.0 / sigma, hold});
}

}  // namespace priortrack::costs
