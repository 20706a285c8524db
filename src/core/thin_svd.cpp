#include "priortrack/core/thin_svd.h"

#include <Eigen/SVD>
#include <string>

#include "priortrack/core/error.h"

namespace priortrack {

ThinSvd thin_svd(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  if (A.size() == 0)
    throw InvalidArgument("thin SVD: expected a non-empty matrix, found " + std::to_string(A.rows()) + "x" +
                          std::to_string(A.cols()));
  if (!A.allFinite()) throw InvalidArgument("thin SVD: expected finite entries");
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinV);
  return {svd.singularValues(), svd.matrixV()};
}

}  // namespace priortrack
