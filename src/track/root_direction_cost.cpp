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

RootDirectionModel RootDirectionModel::at_pose(const RootDirectionModel& one_mean, const RootUpGivenPose& regression,
                                               const Eigen::VectorXd& pose, double min_sd) {
  if (pose.size() != regression.pose_mean.size() || !pose.allFinite()) return one_mean;
  const RootFrameStatistics at = regression.at(pose);
  return at.directed() ? from(at, min_sd) : one_mean;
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

struct RootTurnFunctor {
  Eigen::Vector3d mean;
  Eigen::Matrix3d whiten;  // sqrt(weight) L^-1
  const Eigen::Matrix3d* Q_prev;
  const Eigen::Matrix3d* Q;
  double c;  // 1 / unit
  template <typename T>
  bool operator()(const T* phi_prev, const T* phi, T* r) const {
    // M = o_prev^T o = Q_prev^T exp(phi_prev)^T exp(phi) Q
    T Rp[9], R[9];  // column-major
    ceres::AngleAxisToRotationMatrix(phi_prev, Rp);
    ceres::AngleAxisToRotationMatrix(phi, R);
    Eigen::Map<const Eigen::Matrix<T, 3, 3>> Ep(Rp), E(R);
    const Eigen::Matrix<T, 3, 3> M = Q_prev->cast<T>().transpose() * Ep.transpose() * E * Q->cast<T>();
    T m[9];
    Eigen::Map<Eigen::Matrix<T, 3, 3>> m_map(m);
    m_map = M;
    T w[3];
    ceres::RotationMatrixToAngleAxis(m, w);
    const Eigen::Matrix<T, 3, 1> d(c * w[0] - T(mean.x()), c * w[1] - T(mean.y()), c * w[2] - T(mean.z()));
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r_map(r);
    r_map = whiten.cast<T>() * d;
    return true;
  }
};

}  // namespace

RootTurnModel RootTurnModel::from(const RootFrameStatistics& stats, double min_sd) {
  if (!(min_sd > 0) || !std::isfinite(min_sd)) throw InvalidArgument("root-turn term: the floor of its standard deviations must be positive");
  const Eigen::LLT<Eigen::Matrix3d> llt(stats.covariance + min_sd * min_sd * Eigen::Matrix3d::Identity());
  if (llt.info() != Eigen::Success || !stats.mean.allFinite()) throw InvalidArgument("root-turn term: the covariance is not positive");
  RootTurnModel m;
  m.mean = stats.mean;
  m.inv_L = Eigen::Matrix3d(llt.matrixL()).inverse();
  return m;
}

ceres::CostFunction* make_root_turn_cost(const RootTurnModel& model, const Eigen::Matrix3d* Q_prev, const Eigen::Matrix3d* Q_t,
                                         double unit, double weight) {
  if (!Q_prev || !Q_t) throw InvalidArgument("root-turn term: no reference rotation");
  if (!(unit > 0) || !std::isfinite(unit)) throw InvalidArgument("root-turn term: the unit must be positive");
  if (!(weight >= 0) || !std::isfinite(weight)) throw InvalidArgument("root-turn term: weight must be >= 0");
  return new ceres::AutoDiffCostFunction<RootTurnFunctor, 3, 3, 3>(
      new RootTurnFunctor{model.mean, std::sqrt(weight) * model.inv_L, Q_prev, Q_t, 1.0 / unit});
}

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
