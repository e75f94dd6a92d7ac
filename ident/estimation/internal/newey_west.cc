#include "ident/estimation/internal/newey_west.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <vector>

namespace ident {
namespace internal {

Eigen::VectorXd CorrelatedResidualStd(const Eigen::MatrixXd& Zw,
                                      const Eigen::MatrixXd& A,
                                      const Eigen::VectorXd& e,
                                      int n,
                                      double* median_ratio) {
  const Eigen::Index rows = Zw.rows(), r = Zw.cols(), N = rows / n;
  const Eigen::Index L = std::clamp<Eigen::Index>(N / 50, 20, 500);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(A);
  // G = A^-1 (Z_w^T diag(e)) summed per sample: r x N.
  Eigen::MatrixXd scores = Eigen::MatrixXd::Zero(r, N);
  for (Eigen::Index i = 0; i < rows; ++i) {
    scores.col(i / n) += Zw.row(i).transpose() * e(i);
  }
  scores = lu.solve(scores);
  // The same without correlation between samples, for the ratio.
  Eigen::MatrixXd white = Eigen::MatrixXd::Zero(r, rows);
  for (Eigen::Index i = 0; i < rows; ++i) {
    white.col(i) = Zw.row(i).transpose() * e(i);
  }
  white = lu.solve(white);
  Eigen::VectorXd std(r);
  std::vector<double> ratios;
  for (Eigen::Index k = 0; k < r; ++k) {
    const Eigen::RowVectorXd g = scores.row(k);
    double var = g.squaredNorm();
    for (Eigen::Index m = 1; m <= L && m < N; ++m) {
      const double w = 1.0 - static_cast<double>(m) / (L + 1);
      var += 2.0 * w * g.segment(m, N - m).dot(g.segment(0, N - m));
    }
    var = std::max(var, 0.0);
    std(k) = std::sqrt(var);
    const double uncorrelated = white.row(k).squaredNorm();
    if (uncorrelated > 0) ratios.push_back(var / uncorrelated);
  }
  if (median_ratio) {
    *median_ratio = 1.0;
    if (!ratios.empty()) {
      std::nth_element(
          ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
      *median_ratio = ratios[ratios.size() / 2];
    }
  }
  return std;
}

}  // namespace internal
}  // namespace ident
