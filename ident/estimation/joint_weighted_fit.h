#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ident/estimation/least_squares.h"

namespace ident {

/// The outcome of a JointWeightedFit: the minimum-norm least-squares
/// solution, which for the unknowns the data determine is the unique one.
struct JointWeightedSolution {
  TerminationType termination_type = TerminationType::kConverged;
  std::string message;
  Eigen::VectorXd x;
  /// sigma^2 (A^T A)^+ of the weighted problem (scaled by the caller's noise
  /// variance factor): the covariance of the determined unknowns.
  Eigen::MatrixXd covariance;
  /// Per unknown: whether the data determine it (it is orthogonal to the
  /// null space of the column-scaled A).
  std::vector<bool> determined;
  int rank = 0;
  double condition_number = 0.0;  // of the column-scaled (weighted) A
  Eigen::VectorXd joint_sigma;    // per joint, from the OLS residuals
  Eigen::VectorXd residual_rms;   // per joint, of x
  double relative_error = 0.0;    // |A x - b| / |b|, unweighted
  /// The weighted problem reduced by QR: |R x - z|^2 is its cost up to a
  /// constant (for a nonlinear fit on the same data).
  Eigen::MatrixXd R;
  Eigen::VectorXd z;
  double weighted_rss = 0.0;  // |R x - z|^2's constant: the weighted RSS
};

/// Least squares on rows stacked sample-major (row i belongs to joint
/// i % num_joints), by one triangular factor per joint: OLS, the noise of
/// each joint from its OLS residuals, then WLS with those weights
/// (Gautier's weighting), as the base-parameter estimate does. Memory does
/// not grow with the rows.
class JointWeightedFit {
 public:
  JointWeightedFit(int num_joints, int num_unknowns);

  void AddRows(const Eigen::Ref<const Eigen::MatrixXd>& A,
               const Eigen::Ref<const Eigen::VectorXd>& b);

  /// OLS, or WLS when `weighted`. Rank deficiency is not a failure: the
  /// undetermined unknowns are flagged and get the minimum-norm value.
  /// `rank_tolerance` is relative to the largest singular value of the
  /// column-scaled A; `variance_factor` scales the covariance for rows
  /// correlated by filtering.
  JointWeightedSolution Solve(bool weighted,
                              double rank_tolerance,
                              double variance_factor = 1.0) const;

  Eigen::Index samples() const { return samples_; }

 private:
  int n_, P_;
  std::vector<StreamingLeastSquares> joints_;
  Eigen::VectorXd b_squared_;
  Eigen::Index samples_ = 0;
};

}  // namespace ident
