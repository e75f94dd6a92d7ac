#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace ident {

enum class TerminationType { kConverged, kRankDeficient, kNonFinite };

/// The solution of a linear least-squares problem min |A x - b|.
struct LeastSquaresSolution {
  TerminationType termination_type = TerminationType::kConverged;
  std::string message;
  Eigen::VectorXd x;
  /// (A^T A)^-1: times sigma^2 it is the covariance of x.
  Eigen::MatrixXd inverse_normal_matrix;
  double residual_sum_of_squares = 0.0;
  Eigen::Index num_rows = 0;
  /// sigma^2 = |A x - b|^2 / (rows - unknowns).
  double residual_variance = 0.0;
  /// Condition number of A with its columns scaled to unit norm (the
  /// scaling makes it independent of the parameters' units).
  double condition_number = 0.0;
  /// Singular values of the column-scaled A, largest first (P of them; the
  /// last P - rows are 0 with fewer rows than unknowns).
  Eigen::VectorXd singular_values;
  /// Unknowns the data cannot determine (kRankDeficient): those with a
  /// large share in the null space of the column-scaled A.
  std::vector<int> undetermined;
};

/// Least squares by QR, fed block by block: it keeps only the (P+1)x(P+1)
/// triangular factor of [A b], so memory does not grow with the rows, and
/// it never forms the normal equations.
class StreamingLeastSquares {
 public:
  explicit StreamingLeastSquares(int num_unknowns);

  /// Appends rows A x = b (weights, if any, already applied). The rows may
  /// stand for more original rows (another accumulator's factor): pass how
  /// many, for the degrees of freedom.
  void AddRows(const Eigen::Ref<const Eigen::MatrixXd>& A,
               const Eigen::Ref<const Eigen::VectorXd>& b,
               Eigen::Index represented_rows = -1);

  /// Folds rows [A b] (P+1 columns, overwritten) into the factor: the same
  /// as AddRows without its copy, for callers that gather rows themselves.
  /// Best with some tens of rows at a time, which stay in the L1 cache.
  void FoldRows(Eigen::Ref<Eigen::MatrixXd> rows,
                Eigen::Index represented_rows = -1);

  /// Adds the rows another accumulator (of as many unknowns) has seen.
  void AddFactor(const StreamingLeastSquares& other);

  /// The (P+1)x(P+1) triangular factor R of [A b] so far: any x has
  /// |A x - b|^2 = |R [x; -1]|^2.
  const Eigen::MatrixXd& factor() const { return R_; }

  /// Solves with what has been added. `rank_tolerance` is relative to the
  /// largest singular value of the column-scaled A.
  LeastSquaresSolution Solve(double rank_tolerance = 1e-10) const;

  Eigen::Index num_rows() const { return rows_; }

 private:
  int P_;
  Eigen::MatrixXd R_;  // (P+1) x (P+1), upper triangular factor of [A b]
  Eigen::Index rows_ = 0;
  bool finite_ = true;
  Eigen::MatrixXd chunk_;  // rows being folded in (AddRows)
  Eigen::VectorXd dots_;   // FoldRows' dot products of a reflection
};

/// How well a fit explains torques stacked sample-major (row i belongs to
/// joint i % n): RMS residual per joint and |e| / |tau| over all rows.
struct ResidualFigures {
  Eigen::VectorXd rms;
  double relative_error = 0.0;
};

/// Adds the squares of `residuals` (sample-major) to their joints' sums.
void AddResidualSquares(const Eigen::VectorXd& residuals,
                        Eigen::VectorXd* squares_per_joint);

/// The figures from per-joint sums of squared residuals, the sum of squared
/// torques and the number of samples.
ResidualFigures FiguresFromResidualSquares(
    const Eigen::VectorXd& squares_per_joint,
    double tau_squared,
    Eigen::Index samples);

/// The degrees of freedom of residuals whose noise is correlated between
/// rows (filtered or interpolated torques), `factor` its long-run over its
/// pointwise variance (1 for white noise): E|e|^2 = sigma^2 (rows -
/// factor * unknowns). The fit's columns, low-passed like the noise, take
/// out `unknowns` of its independent components, each worth `factor` rows
/// of pointwise variance; rows - unknowns would understate sigma^2 by up to
/// 1.8x for a 2 Hz torque filter on a 10 s, 100 Hz log of 62 parameters.
/// At least 1 (the caller refuses logs that leave too few).
double CorrelatedResidualDof(double rows, double unknowns, double factor);

}  // namespace ident
