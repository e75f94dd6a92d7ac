#include "ident/estimation/joint_weighted_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ident/support/error.h"
#include "ident/support/internal/dense_svd.h"

namespace ident {
namespace {

// min |R x - z| over the stacked joint factors, minimum norm in the
// column-scaled unknowns, with the determined unknowns and (R^T R)^+.
struct MinimumNormSolve {
  Eigen::VectorXd x;
  Eigen::MatrixXd inverse_normal;
  std::vector<bool> determined;
  int rank = 0;
  double condition_number = 0.0;
};

MinimumNormSolve SolveMinimumNorm(const Eigen::MatrixXd& R,
                                  const Eigen::VectorXd& z,
                                  double tolerance) {
  const Eigen::Index P = R.cols();
  MinimumNormSolve s;
  Eigen::VectorXd norms = R.colwise().norm();
  for (Eigen::Index j = 0; j < P; ++j) {
    if (!(norms(j) > 0)) norms(j) = 1.0;  // a zero column: undetermined
  }
  const Eigen::MatrixXd Rs = R * norms.cwiseInverse().asDiagonal();
  const DenseSvd svd = ComputeSvd(Rs, SvdVectors::kThinUFullV);
  const Eigen::VectorXd& sv = svd.singular_values;
  const double largest = sv.size() > 0 ? sv(0) : 0.0;
  while (s.rank < sv.size() && sv(s.rank) > tolerance * largest &&
         largest > 0) {
    ++s.rank;
  }
  s.condition_number = s.rank == P && sv(P - 1) > 0
                           ? largest / sv(P - 1)
                           : std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd V = svd.V;
  Eigen::VectorXd xs = Eigen::VectorXd::Zero(P);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(P, P);
  for (int k = 0; k < s.rank; ++k) {
    const double u_z = svd.U.col(k).dot(z);
    xs += V.col(k) * (u_z / sv(k));
    C += V.col(k) * V.col(k).transpose() / (sv(k) * sv(k));
  }
  s.x = xs.cwiseQuotient(norms);
  s.inverse_normal =
      norms.cwiseInverse().asDiagonal() * C * norms.cwiseInverse().asDiagonal();
  // Determined: (almost) no weight in the null space. 1e-6 of the squared
  // share separates structural combinations (weights of order 1) from
  // round-off.
  s.determined.assign(P, true);
  for (Eigen::Index k = s.rank; k < P; ++k) {
    for (Eigen::Index j = 0; j < P; ++j) {
      if (V(j, k) * V(j, k) > 1e-6) s.determined[j] = false;
    }
  }
  return s;
}

}  // namespace

JointWeightedFit::JointWeightedFit(int num_joints, int num_unknowns)
    : n_(num_joints),
      P_(num_unknowns),
      joints_(num_joints, StreamingLeastSquares(num_unknowns)),
      b_squared_(Eigen::VectorXd::Zero(num_joints)) {
  IDENT_DEMAND(num_joints > 0 && num_unknowns > 0);
}

void JointWeightedFit::AddRows(const Eigen::Ref<const Eigen::MatrixXd>& A,
                               const Eigen::Ref<const Eigen::VectorXd>& b) {
  IDENT_DEMAND(A.rows() == b.size() && A.cols() == P_ && A.rows() % n_ == 0);
  const Eigen::Index samples = A.rows() / n_;
  Eigen::MatrixXd A_j(samples, P_);
  Eigen::VectorXd b_j(samples);
  for (int j = 0; j < n_; ++j) {
    for (Eigen::Index s = 0; s < samples; ++s) {
      A_j.row(s) = A.row(s * n_ + j);
      b_j(s) = b(s * n_ + j);
    }
    joints_[j].AddRows(A_j, b_j);
    b_squared_(j) += b_j.squaredNorm();
  }
  samples_ += samples;
}

JointWeightedSolution JointWeightedFit::Solve(bool weighted,
                                              double rank_tolerance,
                                              double variance_factor) const {
  JointWeightedSolution out;
  auto stack = [this](const Eigen::VectorXd& weight) {
    Eigen::MatrixXd F((P_ + 1) * n_, P_ + 1);
    for (int j = 0; j < n_; ++j) {
      F.middleRows((P_ + 1) * j, P_ + 1) = weight(j) * joints_[j].factor();
    }
    StreamingLeastSquares all(P_);
    all.AddRows(F.leftCols(P_), F.col(P_), 0);
    return all.factor();
  };
  auto residual_squares = [this](const Eigen::VectorXd& x) {
    Eigen::VectorXd ss(n_);
    Eigen::VectorXd xm1(P_ + 1);
    xm1 << x, -1.0;
    for (int j = 0; j < n_; ++j) {
      ss(j) = (joints_[j].factor() * xm1).squaredNorm();
    }
    return ss;
  };
  if (samples_ == 0 || !(b_squared_.allFinite())) {
    out.termination_type = TerminationType::kNonFinite;
    out.message = samples_ == 0 ? "no rows" : "the rows are not finite";
    return out;
  }
  Eigen::MatrixXd F = stack(Eigen::VectorXd::Ones(n_));
  MinimumNormSolve s = SolveMinimumNorm(
      F.topLeftCorner(P_, P_), F.topRightCorner(P_, 1), rank_tolerance);
  if (!s.x.allFinite()) {
    out.termination_type = TerminationType::kNonFinite;
    out.message = "the solution is not finite";
    return out;
  }
  const double dof = CorrelatedResidualDof(
      static_cast<double>(samples_), static_cast<double>(s.rank) / n_,
      variance_factor);
  out.joint_sigma = (residual_squares(s.x) / dof).cwiseSqrt();
  Eigen::VectorXd weight = Eigen::VectorXd::Ones(n_);
  if (weighted) {
    // An exact fit leaves sigma_j = 0: floor it at the round-off of b.
    const double b_rms = std::sqrt(b_squared_.sum() / (samples_ * n_));
    weight = out.joint_sigma.cwiseMax(1e-14 * b_rms + 1e-300).cwiseInverse();
    F = stack(weight);
    s = SolveMinimumNorm(
        F.topLeftCorner(P_, P_), F.topRightCorner(P_, 1), rank_tolerance);
  }
  const double rows = static_cast<double>(samples_ * n_);
  const double weighted_rss = F(P_, P_) * F(P_, P_);
  const double variance =
      rows > s.rank
          ? weighted_rss / CorrelatedResidualDof(rows, s.rank, variance_factor)
          : 0.0;
  out.x = s.x;
  out.covariance = variance_factor * variance * s.inverse_normal;
  out.determined = s.determined;
  out.rank = s.rank;
  out.condition_number = s.condition_number;
  const Eigen::VectorXd ss = residual_squares(s.x);
  out.residual_rms = (ss / static_cast<double>(samples_)).cwiseSqrt();
  out.relative_error =
      b_squared_.sum() > 0 ? std::sqrt(ss.sum() / b_squared_.sum()) : 0.0;
  out.R = F.topLeftCorner(P_, P_);
  out.z = F.topRightCorner(P_, 1);
  out.weighted_rss = weighted_rss;
  if (!out.x.allFinite() || !out.covariance.allFinite()) {
    out.termination_type = TerminationType::kNonFinite;
    out.message = "the solution is not finite";
  } else if (s.rank < P_) {
    out.termination_type = TerminationType::kRankDeficient;
    out.message = internal::StrCat("rank ", s.rank, " of ", P_);
  } else {
    out.message = "converged";
  }
  return out;
}

}  // namespace ident
