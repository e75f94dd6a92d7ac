#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "ident/estimation/internal/block_sources.h"

namespace ident {
namespace internal {

// What the residuals of a linear estimate say of their correlation in
// time, and the standard deviations that account for it.
struct CorrelatedStd {
  // Per joint: the lag-1 autocorrelation of the residuals, and the samples
  // that carry as much information as independent ones would
  // (N gamma_0 / long-run variance).
  Eigen::VectorXd lag1, effective_samples;
  // Per base parameter: sqrt of diag(P Omega P), Omega the long-run
  // covariance of the scores W_b^T e by batch means (two offset grids of
  // batches of `batch` samples).
  Eigen::VectorXd beta_std;
  Eigen::Index batch = 0;
  Eigen::Index samples = 0;
  // Per joint (columns), the residuals' autocorrelation at lags 0 ..
  // kResidualLags samples (row 1 is lag1), and their histogram over
  // +-kHistogramSigmas scale_j in kHistogramBins bins, with the residuals
  // below and above it.
  Eigen::MatrixXd autocorrelation;
  Eigen::MatrixXi histogram;
  Eigen::VectorXi below, above;
};

constexpr int kResidualLags = 32;
constexpr int kHistogramBins = 40;
constexpr double kHistogramSigmas = 5.0;

// One pass over `sources` (the rows the estimate was fitted to, in time
// order) with the estimate `beta` of rows weighted per joint by `weight`,
// whose weighted normal matrix has the inverse `P`. The batch length, on
// a ladder of 8 x 4^i with at least 20 batches: Andrews' AR(1) rule from
// the largest lag-1 autocorrelation of the joints, 2 x 1.1447 (alpha
// N)^(1/3), then longer while the median variance still grows by 20 % a
// level (a slow component, model error, under white noise).
// The histogram's bins are over the unweighted residual tau - W_b beta,
// scaled per joint by `scale` (the noise model's sigma_j).
CorrelatedStd EstimateCorrelatedStd(const std::vector<RowSource*>& sources,
                                    const Eigen::VectorXd& beta,
                                    const Eigen::VectorXd& weight,
                                    const Eigen::MatrixXd& P,
                                    const Eigen::VectorXd& scale,
                                    int n);

}  // namespace internal
}  // namespace ident
