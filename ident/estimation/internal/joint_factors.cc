#include "ident/estimation/internal/joint_factors.h"

#include <algorithm>

#include "ident/support/error.h"
#include "ident/support/internal/all_finite.h"

namespace ident {
namespace internal {

SampleRegressor::SampleRegressor(const RobotModel& model,
                                 const BaseParameters& base)
    : model_(model),
      base_(base),
      ws_(model),
      Y_(Eigen::MatrixXd::Zero(model.num_joints(), model.num_parameters())),
      q_(model.num_joints()),
      qd_(model.num_joints()),
      qdd_(model.num_joints()) {
  for (const int k : base.independent) {
    independent_offset_.push_back(static_cast<Eigen::Index>(k) *
                                  model.num_joints());
  }
}

const Eigen::MatrixXd& SampleRegressor::ComputeUnchecked(const JointLog& log,
                                                         Eigen::Index s) {
  // The log's rows are strided: copied once here, rather than into a
  // temporary allocated per sample by the regressor's Ref arguments.
  q_ = log.q.row(s).transpose();
  qd_ = log.qd.row(s).transpose();
  qdd_ = log.qdd.row(s).transpose();
  ComputeRegressorOverZeros(model_, q_, qd_, qdd_, &ws_, Y_);
  return Y_;
}

const Eigen::MatrixXd& SampleRegressor::Compute(const JointLog& log,
                                                Eigen::Index s) {
  ComputeUnchecked(log, s);
  // Finite states can still overflow the regressor (qd^2 of 1e200).
  if (!AllFinite(Y_.data(), Y_.size())) ThrowOverflow(log, s);
  return Y_;
}

void SampleRegressor::ThrowOverflow(const JointLog& log, Eigen::Index s) {
  internal::ThrowInputError(internal::StrCat(
      "log: sample at t = ",
      log.t(s),
      " s: expected states whose regressor is finite, got ",
      "an overflow (|q|, |qd| or |qdd| too large)"));
}

std::vector<std::vector<int>> ActiveColumns(const RobotModel& model,
                                            const BaseParameters& base) {
  const int n = model.num_joints();
  Eigen::MatrixXd Q, Qd, Qdd;
  RandomStates(model, 3, 12345, &Q, &Qd, &Qdd);
  const Eigen::MatrixXd W =
      BaseRegressor(base, ObservationMatrix(model, Q, Qd, Qdd));
  std::vector<std::vector<int>> active(n);
  for (int j = 0; j < n; ++j) {
    for (int k = 0; k < base.rank; ++k) {
      bool nonzero = false;
      for (int s = 0; s < 3; ++s) nonzero |= W(s * n + j, k) != 0.0;
      if (nonzero) active[j].push_back(k);
    }
  }
  return active;
}

PackedRows::PackedRows(const BaseParameters& base,
                       const std::vector<std::vector<int>>& active)
    : n_(static_cast<int>(active.size())), active_(active) {
  for (int j = 0; j < n_; ++j) {
    start_.push_back(width_);
    for (const int k : active_[j]) {
      y_offset_.push_back(static_cast<Eigen::Index>(base.independent[k]) * n_ +
                          j);
    }
    width_ += static_cast<Eigen::Index>(active_[j].size());
  }
  width_ += n_;
}

void PackedRows::Pack(const Eigen::MatrixXd& Y,
                      const JointLog& log,
                      Eigen::Index s,
                      double* out) const {
  const double* y = Y.data();
  const size_t values = y_offset_.size();
  for (size_t i = 0; i < values; ++i) out[i] = y[y_offset_[i]];
  for (int j = 0; j < n_; ++j) out[values + j] = log.tau(s, j);
}

JointFactors::JointFactors(const BaseParameters& base,
                           std::vector<std::vector<int>> active)
    : n_(static_cast<int>(active.size())),
      r_(base.rank),
      active_(std::move(active)),
      layout_(base, active_),
      batch_(kBatch * layout_.width()),
      tau_squared_(Eigen::VectorXd::Zero(n_)) {
  for (int j = 0; j < n_; ++j) {
    const int c = static_cast<int>(active_[j].size());
    factors_.emplace_back(std::max(1, c));
    // A joint without active columns keeps one zero column.
    chunks_.push_back(Eigen::MatrixXd::Zero(kChunk, std::max(1, c) + 1));
  }
  recent_ = factors_;
}

void JointFactors::Add(const RowBlock& A, const Eigen::VectorXd& b) {
  const Eigen::Index m = b.size() / n_;
  for (Eigen::Index first = 0; first < m; first += kChunk) {
    const Eigen::Index count = std::min(kChunk, m - first);
    for (int j = 0; j < n_; ++j) {
      const std::vector<int>& cols = active_[j];
      const Eigen::Index c = static_cast<Eigen::Index>(cols.size());
      Eigen::MatrixXd& rows = chunks_[j];
      const Eigen::Index row0 = first * n_ + j;
      for (Eigen::Index s = 0; s < count; ++s) {
        const double* row = A.row(row0 + s * n_).data();
        for (Eigen::Index k = 0; k < c; ++k) rows(s, k) = row[cols[k]];
      }
      double* torque = rows.col(rows.cols() - 1).data();
      for (Eigen::Index s = 0; s < count; ++s) torque[s] = b(row0 + s * n_);
    }
    FoldChunks(count);
  }
  samples_ += m;
}

void JointFactors::AddSamples(const JointLog& samples,
                              SampleRegressor* regressor) {
  const Eigen::Index m = samples.num_samples();
  for (Eigen::Index first = 0; first < m; first += kChunk) {
    const Eigen::Index count = std::min(kChunk, m - first);
    // kBatch samples at a time are packed (contiguous stores into a buffer
    // that stays in the L1 cache), then moved into the chunks a cache line
    // (kBatch samples of one column) at a time. Sample by sample, each
    // value went to a line of its own in chunks larger than the L1 cache.
    for (Eigen::Index s0 = 0; s0 < count; s0 += kBatch) {
      const Eigen::Index batch = std::min(kBatch, count - s0);
      const Eigen::Index width = layout_.width();
      for (Eigen::Index i = 0; i < batch; ++i) {
        const Eigen::Index s = first + s0 + i;
        layout_.Pack(regressor->ComputeUnchecked(samples, s), samples, s,
                     batch_.data() + i * width);
      }
      for (int j = 0; j < n_; ++j) {
        Eigen::MatrixXd& rows = chunks_[j];
        const Eigen::Index c = layout_.num_active(j);
        for (Eigen::Index k = 0; k <= c; ++k) {
          // Column c is the torque, at the end of the packed row.
          const double* from = batch_.data() + (k < c ? layout_.start(j) + k
                                                      : width - n_ + j);
          double* to = rows.col(k < c ? k : rows.cols() - 1).data() + s0;
          for (Eigen::Index i = 0; i < batch; ++i) to[i] = from[i * width];
        }
      }
    }
    // The overflow check on what folds, contiguous here: Y's other
    // entries are structural zeros, which the fold leaves out.
    CheckChunksFinite(samples, first, count);
    FoldChunks(count);
  }
  samples_ += m;
}

void JointFactors::AddPacked(const Eigen::Ref<const RowBlock>& packed) {
  IDENT_DEMAND(packed.cols() == layout_.width());
  const Eigen::Index m = packed.rows();
  const Eigen::Index torques = layout_.width() - n_;
  for (Eigen::Index first = 0; first < m; first += kChunk) {
    const Eigen::Index count = std::min(kChunk, m - first);
    for (Eigen::Index s = 0; s < count; ++s) {
      const double* values = packed.row(first + s).data();
      for (int j = 0; j < n_; ++j) {
        double* row = chunks_[j].data() + s;
        const double* own = values + layout_.start(j);
        const Eigen::Index c = layout_.num_active(j);
        for (Eigen::Index k = 0; k < c; ++k) row[k * kChunk] = own[k];
        row[(chunks_[j].cols() - 1) * kChunk] = values[torques + j];
      }
    }
    FoldChunks(count);
  }
  samples_ += m;
}

void JointFactors::CheckChunksFinite(const JointLog& samples,
                                     Eigen::Index first,
                                     Eigen::Index count) const {
  const auto finite = [&](Eigen::Index s) {
    for (int j = 0; j < n_; ++j) {
      if (!chunks_[j].row(s).allFinite()) return false;
    }
    return true;
  };
  for (int j = 0; j < n_; ++j) {
    const Eigen::MatrixXd& rows = chunks_[j];
    for (Eigen::Index k = 0; k < rows.cols(); ++k) {
      if (AllFinite(rows.col(k).data(), count)) continue;
      // The first sample with a non-finite value, for the message.
      for (Eigen::Index s = 0; s < count; ++s) {
        if (!finite(s)) SampleRegressor::ThrowOverflow(samples, first + s);
      }
    }
  }
}

void JointFactors::FoldChunks(Eigen::Index count) {
  for (int j = 0; j < n_; ++j) {
    auto rows = chunks_[j].topRows(count);
    // FoldRows overwrites the rows: a joint without active columns gets
    // its zero column back.
    if (active_[j].empty()) rows.col(0).setZero();
    tau_squared_(j) += rows.col(rows.cols() - 1).squaredNorm();
    recent_[j].FoldRows(rows);
  }
  recent_samples_ += count;
  if (recent_samples_ >= kRecentSamples) MergeRecent();
}

void JointFactors::Finish() {
  if (recent_samples_ > 0) MergeRecent();
}

void JointFactors::Merge(const JointFactors& other) {
  IDENT_DEMAND(recent_samples_ == 0 && other.recent_samples_ == 0 &&
               other.n_ == n_);
  for (int j = 0; j < n_; ++j) factors_[j].AddFactor(other.factors_[j]);
  tau_squared_ += other.tau_squared_;
  samples_ += other.samples_;
}

void JointFactors::AddTo(const Eigen::VectorXd& weight,
                         StreamingLeastSquares* all) const {
  IDENT_DEMAND(recent_samples_ == 0);
  for (int j = 0; j < n_; ++j) {
    const Eigen::MatrixXd& R = factors_[j].factor();
    const std::vector<int>& cols = active_[j];
    const int c = static_cast<int>(R.cols()) - 1;
    Eigen::MatrixXd R_full = Eigen::MatrixXd::Zero(R.rows(), r_);
    for (size_t k = 0; k < cols.size(); ++k) R_full.col(cols[k]) = R.col(k);
    all->AddRows(
        weight(j) * R_full, weight(j) * R.col(c), factors_[j].num_rows());
  }
}

Eigen::VectorXd JointFactors::ResidualSquares(
    const Eigen::VectorXd& beta) const {
  IDENT_DEMAND(recent_samples_ == 0);
  Eigen::VectorXd ss(n_);
  for (int j = 0; j < n_; ++j) {
    const Eigen::MatrixXd& R = factors_[j].factor();
    Eigen::VectorXd x = Eigen::VectorXd::Zero(R.cols());
    for (size_t k = 0; k < active_[j].size(); ++k) x(k) = beta(active_[j][k]);
    x(R.cols() - 1) = -1.0;
    ss(j) = (R * x).squaredNorm();
  }
  return ss;
}

void JointFactors::MergeRecent() {
  for (int j = 0; j < n_; ++j) {
    factors_[j].AddFactor(recent_[j]);
    recent_[j] = StreamingLeastSquares(recent_[j].factor().cols() - 1);
  }
  recent_samples_ = 0;
}

}  // namespace internal
}  // namespace ident
