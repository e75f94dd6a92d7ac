#pragma once

#include <Eigen/Core>
#include <vector>

#include "ident/dynamics/regressor.h"
#include "ident/estimation/base_parameters.h"
#include "ident/estimation/least_squares.h"
#include "ident/logs/log_reader.h"
#include "ident/model/robot_model.h"

namespace ident {
namespace internal {

// The pieces identification folds a log into, one pass over its samples
// (used by identification.cc and two_lane_fold.cc).

/// Rows of the base regressor W_b, sample-major (row s*n + j is joint j of
/// sample s), row-major: a sample's n rows are one contiguous stretch.
using RowBlock =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// The regressor Y of one sample at a time, with its scratch memory
/// allocated once (one per thread).
class SampleRegressor {
 public:
  SampleRegressor(const RobotModel& model, const BaseParameters& base);

  /// Y (n x p, column-major) of sample s of the log.
  /// @throws InputError naming the sample's time when Y overflows.
  const Eigen::MatrixXd& Compute(const JointLog& log, Eigen::Index s);

  /// The same without the overflow check, for a caller that checks the
  /// values it keeps and calls ThrowOverflow.
  const Eigen::MatrixXd& ComputeUnchecked(const JointLog& log, Eigen::Index s);

  /// The overflow error of sample s.
  [[noreturn]] static void ThrowOverflow(const JointLog& log, Eigen::Index s);

  /// Sample s as rows [row*n, row*n + n) of W_b and tau in *A and *b.
  template <typename Matrix>
  void WriteBaseRows(const JointLog& log,
                     Eigen::Index s,
                     Eigen::Index row,
                     Matrix* A,
                     Eigen::VectorXd* b) {
    const Eigen::Index n = Y_.rows();
    Compute(log, s);
    if constexpr (Matrix::IsRowMajor) {
      // Row by row: the stores are contiguous, the loads from Y (in the L1
      // cache) gathered.
      for (Eigen::Index j = 0; j < n; ++j) {
        double* a = &(*A)(row * n + j, 0);
        const double* y = Y_.data() + j;
        for (int k = 0; k < base_.rank; ++k) a[k] = y[independent_offset_[k]];
      }
    } else {
      // Column by column: each independent column of Y is n contiguous
      // values, so its index is read once per n entries.
      for (int k = 0; k < base_.rank; ++k) {
        const double* y = Y_.col(base_.independent[k]).data();
        for (Eigen::Index j = 0; j < n; ++j) (*A)(row * n + j, k) = y[j];
      }
    }
    for (Eigen::Index j = 0; j < n; ++j) (*b)(row * n + j) = log.tau(s, j);
  }

  const BaseParameters& base() const { return base_; }

 private:
  const RobotModel& model_;
  const BaseParameters& base_;
  RegressorWorkspace ws_;
  // Zeroed once and written only by the regressor: its structural zeros
  // stay in place from sample to sample.
  Eigen::MatrixXd Y_;
  Eigen::VectorXd q_, qd_, qdd_;
  // Where each independent column of Y starts (independent[k] * n).
  std::vector<Eigen::Index> independent_offset_;
};

/// For each joint, the base columns that can be non-zero in its rows: the
/// union of the non-zeros of Y at a few random states (structural zeros stay
/// zero, everything else is non-zero at generic states). A column left out
/// can still carry round-off at other states: 1e-31 of the row for the
/// Panda and the TX40, the square of cos(pi/2) = 6e-17 of a DH twist.
std::vector<std::vector<int>> ActiveColumns(const RobotModel& model,
                                            const BaseParameters& base);

/// A sample's rows of W_b and tau packed into one row of values: joint 0's
/// active columns (ActiveColumns, in order), joint 1's, ..., then the n
/// torques. Only what can be non-zero is held: 207 + 7 values a Panda
/// sample instead of 434 + 7, which is what the parallel filter runs over.
class PackedRows {
 public:
  PackedRows(const BaseParameters& base,
             const std::vector<std::vector<int>>& active);

  Eigen::Index width() const { return width_; }
  int num_joints() const { return n_; }
  /// Where joint j's active values start in a packed row; its torque is at
  /// width() - n + j.
  Eigen::Index start(int j) const { return start_[j]; }
  Eigen::Index num_active(int j) const {
    return static_cast<Eigen::Index>(active_[j].size());
  }

  /// Sample s of `log` packed into out[0, width()), from its regressor Y.
  void Pack(const Eigen::MatrixXd& Y,
            const JointLog& log,
            Eigen::Index s,
            double* out) const;

  /// A packed row as the sample's n rows of W_b (zero where inactive) and
  /// torques: rows [row*n, row*n + n) of *A and *b.
  template <typename Matrix>
  void Unpack(const double* packed,
              Eigen::Index row,
              Matrix* A,
              Eigen::VectorXd* b) const {
    const Eigen::Index torques = width_ - n_;
    for (int j = 0; j < n_; ++j) {
      const Eigen::Index i = row * n_ + j;
      A->row(i).setZero();
      const double* values = packed + start_[j];
      const std::vector<int>& cols = active_[j];
      for (size_t k = 0; k < cols.size(); ++k) (*A)(i, cols[k]) = values[k];
      (*b)(i) = packed[torques + j];
    }
  }

 private:
  int n_;
  std::vector<std::vector<int>> active_;
  // Where each packed value is in Y (n x p, column-major), joint after
  // joint.
  std::vector<Eigen::Index> y_offset_;
  std::vector<Eigen::Index> start_;
  Eigen::Index width_ = 0;
};

/// Per joint, the triangular factor of [W_b,j tau_j] over all its rows: one
/// pass over the data then gives OLS, the per-joint noise, WLS and the
/// per-joint residuals of any beta, since |tau_j - W_b,j beta|^2 =
/// |R_j [beta; -1]|^2.
///
/// Joint j's rows are zero in the columns of links before j (Y is block
/// upper triangular), so each factor keeps only the columns that can be
/// non-zero for its joint (ActiveColumns): for a 7-joint arm this more than
/// halves the QR work, which dominates long logs.
class JointFactors {
 public:
  JointFactors(const BaseParameters& base,
               std::vector<std::vector<int>> active);

  /// Rows of W_b and tau (sample-major) already built.
  void Add(const RowBlock& A, const Eigen::VectorXd& b);

  /// The samples of a log (t, q, qd, qdd, tau): each joint's active columns
  /// of Y go straight into the rows that fold, with no W_b in between.
  void AddSamples(const JointLog& samples, SampleRegressor* regressor);

  /// Samples already packed (layout()), one a row.
  void AddPacked(const Eigen::Ref<const RowBlock>& packed);

  /// The packing of this factor's active columns.
  const PackedRows& layout() const { return layout_; }

  /// Folds in the samples added last; before the factors are used.
  void Finish();

  /// Adds the rows of another log part's factors (both finished).
  void Merge(const JointFactors& other);

  /// Adds the weighted joint factors to a least-squares problem in all r
  /// base parameters.
  void AddTo(const Eigen::VectorXd& weight, StreamingLeastSquares* all) const;

  /// |tau_j - W_b,j beta|^2 for each joint j.
  Eigen::VectorXd ResidualSquares(const Eigen::VectorXd& beta) const;

  Eigen::Index samples() const { return samples_; }
  const Eigen::VectorXd& tau_squared() const { return tau_squared_; }

 private:
  // Samples folded in at a time: each joint's rows of them (active columns
  // and torque) are gathered into a matrix that stays in the L1 cache
  // through the QR update.
  static constexpr Eigen::Index kChunk = 64;
  // Samples packed at a time before they go into the chunks: a cache line
  // of each column.
  static constexpr Eigen::Index kBatch = 8;
  // The factors fold a chunk at a time into those of the last
  // kRecentSamples, which then fold into the whole log's: the whole-log
  // factor is rewritten once per 4096 samples, not once per chunk, so its
  // round-off grows as it did with 4096-sample blocks.
  static constexpr Eigen::Index kRecentSamples = 4096;

  // Throws the overflow error of the first of the chunks' first `count`
  // samples (samples first, first + 1, ...) with a non-finite value.
  void CheckChunksFinite(const JointLog& samples,
                         Eigen::Index first,
                         Eigen::Index count) const;
  // Folds the first `count` rows of every joint's chunk.
  void FoldChunks(Eigen::Index count);
  void MergeRecent();

  int n_, r_;
  std::vector<std::vector<int>> active_;
  PackedRows layout_;
  std::vector<StreamingLeastSquares> factors_, recent_;
  Eigen::Index recent_samples_ = 0;
  // Per joint, kChunk rows of its active columns and torque.
  std::vector<Eigen::MatrixXd> chunks_;
  // kBatch packed samples (AddSamples).
  std::vector<double> batch_;
  Eigen::VectorXd tau_squared_;
  Eigen::Index samples_ = 0;
};

}  // namespace internal
}  // namespace ident
