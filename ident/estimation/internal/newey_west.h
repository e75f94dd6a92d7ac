#pragma once

#include <Eigen/Core>

namespace ident {
namespace internal {

// Standard deviations of an estimate whose error is A^-1 sum_i z_i e_i
// (rows z_i of the weighted instruments or regressor, weighted residuals
// e_i) when the residuals are correlated in time (Newey-West): per
// parameter k the scores g_k(t) = (A^-1 sum_j z_(t,j) e_(t,j))_k summed
// over the joints of sample t, and Var = sum over lags |m| <= L of
// (1 - |m|/(L+1)) sum_t g_k(t) g_k(t-m). Noise in derived rates enters
// W_b through a low-pass, so the residuals of closed-loop logs are
// correlated over many samples and sigma^2 (Z^T W)^-1 ... alone would not
// be the spread. Also returns, per parameter, that variance over the one
// for uncorrelated residuals (their median is reported).
Eigen::VectorXd CorrelatedResidualStd(const Eigen::MatrixXd& Zw,
                                      const Eigen::MatrixXd& A,
                                      const Eigen::VectorXd& e,
                                      int n,
                                      double* median_ratio);

}  // namespace internal
}  // namespace ident
