#include "ident/support/internal/dense_svd.h"

#include <Eigen/SVD>

namespace ident {

DenseSvd ComputeSvd(const Eigen::Ref<const Eigen::MatrixXd>& A,
                    SvdVectors vectors) {
  unsigned int options = 0;
  if (vectors == SvdVectors::kFullV) options = Eigen::ComputeFullV;
  if (vectors == SvdVectors::kThinUFullV) {
    options = Eigen::ComputeThinU | Eigen::ComputeFullV;
  }
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(A, options);
  DenseSvd out;
  out.singular_values = svd.singularValues();
  if (svd.computeU()) out.U = svd.matrixU();
  if (svd.computeV()) out.V = svd.matrixV();
  return out;
}

Eigen::VectorXd SingularValues(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  return ComputeSvd(A).singular_values;
}

}  // namespace ident
