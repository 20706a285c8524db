#include "priortrack/track/root_direction_cost.h"

#include <ceres/rotation.h>

#include <Eigen/Cholesky>
#include <cmath>

#include "priortrack/core/error.h"

namespace priortrack::costs {

RootDirectionModel RootDirectionModel::from(const RootFrameStatistics& stats, double min_sd) {
  if (!(min_sd > 0) || !std::isfinite(min_sd))
    throw InvalidArgument("root-direction term: the floor of its standard deviations must be positive");
  if (!stats.directed()) throw InvalidArgument("root-direction term: the prior's statistics have no direction");
  RootDirectionModel m;
  m.direction = stats.mean.normalized();
  // An orthonormal basis (e_1, e_2) of the plane normal to d.
  Eigen::Vector3d a = std::abs(m.direction.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = (a - a.dot(m.direction) * m.direction).normalized();
  const Eigen::Vector3d e2 = m.direction.cross(e1);
  Eigen::Matrix<double, 3, 2> E;
  E << e1, e2;
  const Eigen::Matrix2d P = E.transpose() * stats.covariance * E + min_sd * min_sd * Eigen::Matrix2d::Identity();
  const Eigen::LLT<Eigen::Matrix2d> llt(P);
  if (llt.info() != Eigen::Success) throw InvalidArgument("root-direction term: the prior's covariance is not positive");
  const Eigen::Matrix2d L = llt.matrixL();
  m.across = L.inverse() * E.transpose();
  const double var_along = m.direction.dot(stats.covariance * m.direction);
  m.inv_sd_along = 1.0 / std::sqrt(std::max(0.0, var_along) + min_sd * min_sd);
  return m;
}

namespace {

struct RootDirectionFunctor {
  RootDirectionModel model;
  const Eigen::Matrix3d* Q;
  double c;  // 1 / unit
  double scale;  // sqrt(weight)
  Eigen::Vector3d v;  // the world vector
  template <typename T>
  bool operator()(const T* phi, T* r) const {
    const T dz[3] = {T(v.x()), T(v.y()), T(v.z())};
    const T minus_phi[3] = {-phi[0], -phi[1], -phi[2]};
    T turned[3];
    ceres::AngleAxisRotatePoint(minus_phi, dz, turned);  // exp(phi)^T dz
    T u[3];
    for (int i = 0; i < 3; ++i)  // Q^T exp(phi)^T dz, times c
      u[i] = c * ((*Q)(0, i) * turned[0] + (*Q)(1, i) * turned[1] + (*Q)(2, i) * turned[2]);
    for (int k = 0; k < 2; ++k)
      r[k] = scale * (model.across(k, 0) * u[0] + model.across(k, 1) * u[1] + model.across(k, 2) * u[2]);
    const T along = model.direction.x() * u[0] + model.direction.y() * u[1] + model.direction.z() * u[2];
    r[2] = along < T(0) ? T(scale * model.inv_sd_along) * along : T(0);
    return true;
  }
};

}  // namespace

ceres::CostFunction* make_root_direction_cost(const RootDirectionModel& model, const Eigen::Matrix3d* Q_t,
                                              const Eigen::Vector3d& v, double unit, double weight) {
  if (!v.allFinite()) throw InvalidArgument("root-direction term: non-finite vector");
  if (!Q_t) throw InvalidArgument("root-direction term: no reference rotation");
  if (!(unit > 0) || !std::isfinite(unit)) throw InvalidArgument("root-direction term: the unit must be positive");
  if (!(weight >= 0) || !std::isfinite(weight)) throw InvalidArgument("root-direction term: weight must be >= 0");
  return new ceres::AutoDiffCostFunction<RootDirectionFunctor, 3, 3>(
      new RootDirectionFunctor{model, Q_t, 1.0 / unit, std::sqrt(weight), v});
}

}  // namespace priortrack::costs
