#ifndef IDENT_DENSE_SVD_H_
#define IDENT_DENSE_SVD_H_

#include <Eigen/Core>

namespace ident {

// Which singular vectors ComputeSvd returns besides the singular values.
enum class SvdVectors { kNone, kFullV, kThinUFullV };

struct DenseSvd {
  Eigen::VectorXd singular_values;  // descending, min(rows, cols) of them
  Eigen::MatrixXd U;                // thin (rows x min), when asked for
  Eigen::MatrixXd V;                // full (cols x cols), when asked for
};

// The SVD of a dense matrix: divide and conquer, which is Jacobi's one-sided
// method below 16 columns and stays fast at thousands of them. Eigen's SVDs
// are heavy templates (about 40 s of compile time in every translation unit
// that instantiates the divide-and-conquer one), so they are compiled once,
// here, and every module asks this function.
DenseSvd ComputeSvd(const Eigen::Ref<const Eigen::MatrixXd>& A,
                    SvdVectors vectors = SvdVectors::kNone);

// Only the singular values, descending.
Eigen::VectorXd SingularValues(const Eigen::Ref<const Eigen::MatrixXd>& A);

}  // namespace ident

#endif  // IDENT_DENSE_SVD_H_
