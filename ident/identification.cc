#include "ident/identification.h"

#include <Eigen/QR>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <random>
#include <thread>

#include "ident/error.h"
#include "ident/regressor.h"

namespace ident {
namespace {

// Blocks of base-regressor rows are row-major: a sample's n rows are then
// one contiguous stretch of n * r values, written in order (a column-major
// block had each sample write to r places a block's height apart, the
// slowest step of reading a log), and each joint's row is contiguous where
// JointFactors gathers it.
using RowBlock =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Writes samples of a log as rows of the base regressor W_b and torques,
// with its scratch memory allocated once.
class BaseRowWriter {
 public:
  BaseRowWriter(const RobotModel& model, const BaseParameters& base)
      : model_(model),
        base_(base),
        ws_(model),
        Y_(model.num_joints(), model.num_parameters()),
        q_(model.num_joints()),
        qd_(model.num_joints()),
        qdd_(model.num_joints()) {}

  // Sample s of the log as rows [row*n, row*n + n) of A and b.
  template <typename Matrix>
  void Write(const JointLog& log,
             Eigen::Index s,
             Eigen::Index row,
             Matrix* A,
             Eigen::VectorXd* b) {
    const int n = model_.num_joints();
    // The log's rows are strided: copied once here, rather than into a
    // temporary allocated per sample by the regressor's Ref arguments.
    q_ = log.q.row(s).transpose();
    qd_ = log.qd.row(s).transpose();
    qdd_ = log.qdd.row(s).transpose();
    ComputeRegressor(model_, q_, qd_, qdd_, &ws_, Y_);
    // Finite states can still overflow the regressor (qd^2 of 1e200). The
    // sum of 0 * y is 0 unless some y is infinite or NaN, and unlike
    // allFinite() it vectorises (this runs for every sample of a log).
    IDENT_THROW_UNLESS((Y_.array() * 0.0).sum() == 0.0,
                       "log: sample at t = ",
                       log.t(s),
                       " s: expected states whose regressor is finite, got ",
                       "an overflow (|q|, |qd| or |qdd| too large)");
    // Column by column: each independent column of Y is n contiguous
    // values, so its index is read once per n entries.
    for (int k = 0; k < base_.rank; ++k) {
      const double* y = Y_.col(base_.independent[k]).data();
      for (int j = 0; j < n; ++j) (*A)(row * n + j, k) = y[j];
    }
    for (int j = 0; j < n; ++j) (*b)(row * n + j) = log.tau(s, j);
  }

 private:
  const RobotModel& model_;
  const BaseParameters& base_;
  RegressorWorkspace ws_;
  Eigen::MatrixXd Y_;
  Eigen::VectorXd q_, qd_, qdd_;
};

// A source of the base-regressor rows W_b and torques, block by block and
// sample-major (row s*n + j is joint j of sample s).
class RowSource {
 public:
  virtual ~RowSource() = default;
  // The next block and the times of its samples; false at the end.
  virtual bool Next(RowBlock* A,
                    Eigen::VectorXd* b,
                    Eigen::VectorXd* t) = 0;
  // Scale of the least-squares variance for correlated rows (see
  // PreparedLog::noise_variance_factor), averaged over the rows.
  virtual double noise_variance_factor() const { return 1.0; }
};

// Another source's blocks, made on a second thread while the caller folds
// the ones before into its factors: reading and building the rows (the
// parsing, the regressor) overlap the QR updates on two cores. One thread
// for the whole log, up to kDepth blocks ahead, so that a slow block on
// either side does not stall the other (a thread per block cost 4 000
// thread starts for 1M samples). The blocks and their order are the inner
// source's, so the estimate is the same to the bit.
class ReadAheadRows : public RowSource {
 public:
  explicit ReadAheadRows(RowSource* inner) : inner_(inner) {}
  ~ReadAheadRows() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    if (producer_.joinable()) producer_.join();
  }

  bool Next(RowBlock* A,
            Eigen::VectorXd* b,
            Eigen::VectorXd* t) override {
    if (!producer_.joinable()) producer_ = std::thread([this] { Produce(); });
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return ready_ > 0; });
    Slot& slot = slots_[first_];
    if (slot.error) std::rethrow_exception(slot.error);
    if (!slot.more) return false;
    // Swapped, not copied: the slot keeps the caller's old buffers to fill.
    A->swap(slot.A);
    b->swap(slot.b);
    t->swap(slot.t);
    first_ = (first_ + 1) % kDepth;
    --ready_;
    lock.unlock();
    changed_.notify_all();
    return true;
  }
  double noise_variance_factor() const override {
    return inner_->noise_variance_factor();
  }

 private:
  static constexpr int kDepth = 4;
  struct Slot {
    RowBlock A;
    Eigen::VectorXd b, t;
    bool more = false;
    std::exception_ptr error;
  };

  void Produce() {
    for (int next = 0;; next = (next + 1) % kDepth) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [this] { return stop_ || ready_ < kDepth; });
        if (stop_) return;
      }
      // The slot is the producer's alone until ready_ counts it.
      Slot& slot = slots_[next];
      try {
        slot.more = inner_->Next(&slot.A, &slot.b, &slot.t);
      } catch (...) {
        slot.error = std::current_exception();
      }
      const bool last = !slot.more || slot.error;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ++ready_;
      }
      changed_.notify_all();
      if (last) return;
    }
  }

  RowSource* inner_;
  std::thread producer_;
  std::mutex mutex_;
  std::condition_variable changed_;
  Slot slots_[kDepth];
  int first_ = 0;  // the oldest block not yet taken
  int ready_ = 0;  // blocks made and not yet taken
  bool stop_ = false;
};

// Rows of a prepared log in memory, segment after segment. Without a
// parallel filter W_b is built per block; with one (decimation, torque
// cut-off) the same low-pass runs over tau and the segment's full-rate W_b
// before the kept rows are taken.
class PreparedRows : public RowSource {
 public:
  PreparedRows(const RobotModel& model,
               const BaseParameters& base,
               const PreparedSegments& prepared,
               int block_samples)
      : model_(model),
        base_(base),
        prepared_(prepared),
        block_(std::max(1, block_samples)),
        writer_(model, base) {}

  double noise_variance_factor() const override {
    double weighted = 0.0;
    Eigen::Index rows = 0;
    for (const PreparedLog& s : prepared_.segments) {
      const Eigen::Index kept = static_cast<Eigen::Index>(s.kept.size());
      weighted += s.noise_variance_factor * static_cast<double>(kept);
      rows += kept;
    }
    return rows > 0 ? weighted / static_cast<double>(rows) : 1.0;
  }

  bool Next(RowBlock* A,
            Eigen::VectorXd* b,
            Eigen::VectorXd* t) override {
    while (segment_ < prepared_.segments.size() &&
           next_ >= static_cast<Eigen::Index>(
                        prepared_.segments[segment_].kept.size())) {
      ++segment_;
      next_ = 0;
      filtered_ = false;
    }
    if (segment_ >= prepared_.segments.size()) return false;
    const PreparedLog& segment = prepared_.segments[segment_];
    const int n = model_.num_joints();
    const Eigen::Index total = static_cast<Eigen::Index>(segment.kept.size());
    const Eigen::Index count = std::min<Eigen::Index>(block_, total - next_);
    const int r = base_.rank;
    t->resize(count);
    for (Eigen::Index c = 0; c < count; ++c) {
      (*t)(c) = segment.log.t(segment.kept[next_ + c]);
    }
    if (segment.parallel_filter) {
      if (!filtered_) FilterSegment(segment);
      *A = filtered_W_b_.middleRows(next_ * n, count * n);
      *b = filtered_tau_.middleRows(next_ * n, count * n);
    } else {
      A->resize(count * n, r);
      b->resize(count * n);
      for (Eigen::Index c = 0; c < count; ++c) {
        writer_.Write(segment.log, segment.kept[next_ + c], c, A, b);
      }
    }
    next_ += count;
    return true;
  }

 private:
  // W_b and tau of every sample of the segment, low-passed in parallel.
  void FilterSegment(const PreparedLog& segment) {
    const int n = model_.num_joints();
    const Eigen::Index N = segment.log.num_samples();
    Eigen::MatrixXd W_b(N * n, base_.rank);
    Eigen::VectorXd tau(N * n);
    for (Eigen::Index s = 0; s < N; ++s) {
      writer_.Write(segment.log, s, s, &W_b, &tau);
    }
    filtered_W_b_ = ParallelFilterAndSelect(segment, n, W_b);
    filtered_tau_ = ParallelFilterAndSelect(segment, n, tau);
    filtered_ = true;
  }

  const RobotModel& model_;
  const BaseParameters& base_;
  const PreparedSegments& prepared_;
  Eigen::Index block_;
  BaseRowWriter writer_;
  Eigen::MatrixXd filtered_W_b_, filtered_tau_;
  bool filtered_ = false;
  size_t segment_ = 0;
  Eigen::Index next_ = 0;
};

// Rows read straight from a log file block by block: memory stays bounded
// whatever the log's length (no filtering, rates taken from the log).
class StreamedRows : public RowSource {
 public:
  StreamedRows(const RobotModel& model,
               const BaseParameters& base,
               LogReader* reader,
               double min_speed,
               int block_samples)
      : model_(model),
        base_(base),
        reader_(reader),
        min_speed_(min_speed),
        block_(std::max(1, block_samples)),
        writer_(model, base) {}

  bool Next(RowBlock* A,
            Eigen::VectorXd* b,
            Eigen::VectorXd* t) override {
    const int n = model_.num_joints();
    const int r = base_.rank;
    const Eigen::Index rows = reader_->ReadBlock(block_, &block_log_);
    if (rows == 0) return false;
    A->resize(rows * n, r);
    b->resize(rows * n);
    t->resize(rows);
    Eigen::Index used = 0;
    for (Eigen::Index s = 0; s < rows; ++s) {
      if (min_speed_ > 0 &&
          block_log_.qd.row(s).cwiseAbs().minCoeff() < min_speed_) {
        continue;
      }
      writer_.Write(block_log_, s, used, A, b);
      (*t)(used) = block_log_.t(s);
      ++used;
    }
    A->conservativeResize(used * n, r);
    b->conservativeResize(used * n);
    t->conservativeResize(used);
    return true;
  }

 private:
  const RobotModel& model_;
  const BaseParameters& base_;
  LogReader* reader_;
  double min_speed_;
  Eigen::Index block_;
  BaseRowWriter writer_;
  JointLog block_log_;
};

// Per joint, the triangular factor of [W_b,j tau_j] over all its rows: one
// pass over the data then gives OLS, the per-joint noise, WLS and the
// per-joint residuals of any beta, since |tau_j - W_b,j beta|^2 =
// |R_j [beta; -1]|^2.
//
// Joint j's rows are zero in the columns of links before j (Y is block
// upper triangular), so each factor keeps only the columns that can be
// non-zero for its joint: for a 7-joint arm this more than halves the QR
// work, which dominates long logs.
class JointFactors {
 public:
  JointFactors(int r, std::vector<std::vector<int>> active)
      : n_(static_cast<int>(active.size())),
        r_(r),
        active_(std::move(active)),
        tau_squared_(Eigen::VectorXd::Zero(n_)) {
    for (int j = 0; j < n_; ++j) {
      factors_.emplace_back(std::max<int>(1, active_[j].size()));
    }
    recent_ = factors_;
    int widest = 1;
    for (const std::vector<int>& cols : active_) {
      widest = std::max<int>(widest, cols.size());
    }
    chunk_.resize(kChunk, widest + 1);
  }

  void Add(const RowBlock& A, const Eigen::VectorXd& b) {
    const Eigen::Index m = b.size() / n_;
    for (Eigen::Index first = 0; first < m; first += kChunk) {
      const Eigen::Index count = std::min(kChunk, m - first);
      for (int j = 0; j < n_; ++j) {
        const std::vector<int>& cols = active_[j];
        const Eigen::Index c = static_cast<Eigen::Index>(cols.size());
        const Eigen::Index width = std::max<Eigen::Index>(1, c) + 1;
        auto rows = chunk_.topLeftCorner(count, width);
        if (c == 0) rows.col(0).setZero();
        const Eigen::Index row0 = first * n_ + j;
        for (Eigen::Index s = 0; s < count; ++s) {
          const double* row = A.row(row0 + s * n_).data();
          for (Eigen::Index k = 0; k < c; ++k) rows(s, k) = row[cols[k]];
        }
        auto torque = rows.col(rows.cols() - 1);
        for (Eigen::Index s = 0; s < count; ++s) {
          torque(s) = b(row0 + s * n_);
        }
        tau_squared_(j) += torque.squaredNorm();
        recent_[j].FoldRows(rows);
      }
      recent_samples_ += count;
      if (recent_samples_ >= kRecentSamples) MergeRecent();
    }
    samples_ += m;
  }

  // Folds in the samples added last; before the factors are used.
  void Finish() {
    if (recent_samples_ > 0) MergeRecent();
  }

  // Adds the weighted joint factors to a least-squares problem in all r
  // base parameters.
  void AddTo(const Eigen::VectorXd& weight, StreamingLeastSquares* all) const {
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

  Eigen::VectorXd ResidualSquares(const Eigen::VectorXd& beta) const {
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

  Eigen::Index samples() const { return samples_; }
  const Eigen::VectorXd& tau_squared() const { return tau_squared_; }

 private:
  int n_, r_;
  std::vector<std::vector<int>> active_;
  // The factors fold a few samples at a time into those of the last
  // kRecentSamples, which then fold into the whole log's: the whole-log
  // factor is rewritten once per 4096 samples, not once per chunk, so its
  // round-off grows as it did with 4096-sample blocks.
  static constexpr Eigen::Index kRecentSamples = 4096;
  // Samples folded in at a time: each joint's rows of them (active columns
  // and torque) are gathered into a matrix that stays in the L1 cache
  // through the QR update.
  static constexpr Eigen::Index kChunk = 64;
  void MergeRecent() {
    for (int j = 0; j < n_; ++j) {
      factors_[j].AddFactor(recent_[j]);
      recent_[j] = StreamingLeastSquares(recent_[j].factor().cols() - 1);
    }
    recent_samples_ = 0;
  }

  std::vector<StreamingLeastSquares> factors_, recent_;
  Eigen::Index recent_samples_ = 0;
  Eigen::MatrixXd chunk_;  // one joint's rows of a few samples
  Eigen::VectorXd tau_squared_;
  Eigen::Index samples_ = 0;
};

// For each joint, the base columns that can be non-zero in its rows: the
// union of the non-zeros of Y at a few random states (structural zeros stay
// exactly zero, everything else is non-zero at generic states).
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

// Keeps about 1000 evenly spaced samples of an unknown-length stream: every
// `stride`-th, the stride doubling (and every other kept one dropped) when
// 2000 are held.
class PlotSamples {
 public:
  void Offer(const RowBlock& A,
             const Eigen::VectorXd& b,
             const Eigen::VectorXd& t,
             int n,
             Eigen::Index first_sample) {
    for (Eigen::Index s = 0; s < b.size() / n; ++s) {
      const Eigen::Index sample = first_sample + s;
      if (sample % stride_ != 0) continue;
      index_.push_back(sample);
      t_.push_back(t(s));
      A_.push_back(A.middleRows(s * n, n));
      b_.push_back(b.segment(s * n, n));
      if (index_.size() >= 2000) Thin();
    }
  }
  void Fill(const Eigen::VectorXd& beta, IdentificationResult* r) const {
    const Eigen::Index k = static_cast<Eigen::Index>(index_.size());
    const Eigen::Index n = k ? b_[0].size() : 0;
    r->plot_t.resize(k);
    r->plot_measured.resize(k, n);
    r->plot_predicted.resize(k, n);
    for (Eigen::Index i = 0; i < k; ++i) {
      r->plot_t(i) = t_[i];
      r->plot_measured.row(i) = b_[i].transpose();
      r->plot_predicted.row(i) = (A_[i] * beta).transpose();
    }
  }

 private:
  void Thin() {
    stride_ *= 2;
    size_t out = 0;
    for (size_t i = 0; i < index_.size(); ++i) {
      if (index_[i] % stride_ != 0) continue;
      index_[out] = index_[i];
      t_[out] = t_[i];
      A_[out] = A_[i];
      b_[out] = b_[i];
      ++out;
    }
    index_.resize(out);
    t_.resize(out);
    A_.resize(out);
    b_.resize(out);
  }
  Eigen::Index stride_ = 1;
  std::vector<Eigen::Index> index_;
  std::vector<double> t_;
  std::vector<Eigen::MatrixXd> A_;
  std::vector<Eigen::VectorXd> b_;
};

// The estimate from the joint factors of every log.
LeastSquaresSolution SolveFactors(const std::vector<JointFactors>& logs,
                                  int r,
                                  const Eigen::VectorXd& weight,
                                  double tolerance) {
  StreamingLeastSquares all(r);
  for (const JointFactors& f : logs) f.AddTo(weight, &all);
  return all.Solve(tolerance);
}

// One pass over the rows of every log (a source each), then the estimates
// from the joint factors, and the figures of each log.
IdentificationResult Estimate(const std::vector<RowSource*>& sources,
                              const RobotModel& model,
                              const BaseParameters& base,
                              const IdentificationOptions& options,
                              PlotSamples* plot) {
  const int n = model.num_joints();
  IdentificationResult result;
  result.method = options.method;
  result.base = base;
  const int r = result.base.rank;
  const std::vector<std::vector<int>> active = ActiveColumns(model, base);
  std::vector<JointFactors> logs;
  RowBlock A;
  Eigen::VectorXd b, t;
  Eigen::Index samples = 0;
  Eigen::VectorXd tau_squared = Eigen::VectorXd::Zero(n);
  double factor_sum = 0.0;
  for (RowSource* rows : sources) {
    logs.emplace_back(r, active);
    while (rows->Next(&A, &b, &t)) {
      plot->Offer(A, b, t, n, samples + logs.back().samples());
      logs.back().Add(A, b);
    }
    logs.back().Finish();
    samples += logs.back().samples();
    tau_squared += logs.back().tau_squared();
    factor_sum += rows->noise_variance_factor() *
                  static_cast<double>(logs.back().samples());
  }
  result.noise_variance_factor =
      samples > 0 ? factor_sum / static_cast<double>(samples) : 1.0;
  result.samples = samples;
  for (const JointFactors& f : logs) {
    result.logs.emplace_back();
    result.logs.back().samples = f.samples();
  }
  // Records a solve; false when it did not converge (the result says why).
  auto usable = [&result](const LeastSquaresSolution& solution) {
    result.condition_number = solution.condition_number;
    if (solution.termination_type == TerminationType::kConverged) return true;
    result.termination_type = solution.termination_type;
    result.undetermined = solution.undetermined;
    result.message = solution.message;
    return false;
  };
  auto residual_squares = [&logs, n](const Eigen::VectorXd& beta) {
    Eigen::VectorXd ss = Eigen::VectorXd::Zero(n);
    for (const JointFactors& f : logs) ss += f.ResidualSquares(beta);
    return ss;
  };
  LeastSquaresSolution solution = SolveFactors(
      logs, r, Eigen::VectorXd::Ones(n), options.rank_tolerance);
  if (!usable(solution)) return result;
  // Per-joint noise from the OLS residuals: sigma_j^2 = |rho_j|^2 / (N - r/n).
  const double dof = std::max(1.0, result.samples - static_cast<double>(r) / n);
  result.joint_sigma = (residual_squares(solution.x) / dof).cwiseSqrt();
  if (options.method == EstimationMethod::kWls) {
    // An exact fit (noise-free data) leaves sigma_j = 0: floor it at the
    // round-off of the torques so that the weights stay finite.
    const double tau_rms =
        std::sqrt(tau_squared.sum() / (result.samples * n));
    const Eigen::VectorXd floor =
        Eigen::VectorXd::Constant(n, 1e-14 * tau_rms + 1e-300);
    solution = SolveFactors(logs,
                            r,
                            result.joint_sigma.cwiseMax(floor).cwiseInverse(),
                            options.rank_tolerance);
    if (!usable(solution)) return result;
  }
  result.beta = solution.x;
  // Covariance sigma^2 (W^T W)^-1 of the (weighted) problem, scaled for
  // the correlation that filtering or interpolation put between rows.
  result.beta_std = (result.noise_variance_factor * solution.residual_variance *
                     solution.inverse_normal_matrix.diagonal())
                        .cwiseSqrt();
  const ResidualFigures figures = FiguresFromResidualSquares(
      residual_squares(result.beta), tau_squared.sum(), result.samples);
  result.residual_rms = figures.rms;
  result.relative_error = figures.relative_error;
  for (size_t i = 0; i < logs.size(); ++i) {
    const JointFactors& f = logs[i];
    const ResidualFigures own = FiguresFromResidualSquares(
        f.ResidualSquares(result.beta), f.tau_squared().sum(), f.samples());
    result.logs[i].residual_rms = own.rms;
    result.logs[i].relative_error = own.relative_error;
  }
  result.message = "converged";
  plot->Fill(result.beta, &result);
  return result;
}

// The consistent fit on the same weighting as the linear estimate: W and
// tau reduced by QR to R beta - z.
ConsistentSummary FitConsistentlyToRows(const RobotModel& model,
                                        const BaseParameters& base,
                                        const Eigen::MatrixXd& W,
                                        const Eigen::VectorXd& tau,
                                        const IdentificationResult& linear,
                                        const IdentificationOptions& options) {
  const int n = model.num_joints();
  Eigen::VectorXd weight = Eigen::VectorXd::Ones(n);
  if (linear.method == EstimationMethod::kWls) {
    const double floor = 1e-14 * std::max(1.0, tau.cwiseAbs().maxCoeff());
    weight = linear.joint_sigma.cwiseMax(floor).cwiseInverse();
  }
  const Eigen::Index samples = W.rows() / n;
  // The fit of the (weighted) rows of the given samples, through the QR
  // reduction R beta - z.
  auto fit_samples = [&](const std::vector<Eigen::Index>& rows_of,
                         const std::optional<DynamicParameters>& start) {
    Eigen::MatrixXd Ww(rows_of.size() * n, W.cols());
    Eigen::VectorXd tw(rows_of.size() * n);
    for (size_t s = 0; s < rows_of.size(); ++s) {
      for (int j = 0; j < n; ++j) {
        Ww.row(s * n + j) = weight(j) * W.row(rows_of[s] * n + j);
        tw(s * n + j) = weight(j) * tau(rows_of[s] * n + j);
      }
    }
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Ww);
    const Eigen::Index r = W.cols();
    const Eigen::MatrixXd R =
        qr.matrixQR().topRows(r).triangularView<Eigen::Upper>();
    const Eigen::VectorXd z = (qr.householderQ().transpose() * tw).head(r);
    return FitConsistently(
        model, base, R, z, start, model.parameters(), options.consistent);
  };
  std::vector<Eigen::Index> all(samples);
  for (Eigen::Index s = 0; s < samples; ++s) all[s] = s;
  const ConsistentFit fit = fit_samples(all, model.parameters());
  ConsistentSummary summary;
  summary.converged = fit.converged;
  summary.message = fit.message;
  summary.parameters = fit.parameters;
  summary.beta = fit.beta;
  summary.iterations = fit.iterations;
  const double tau_norm = tau.norm();
  summary.relative_error =
      tau_norm > 0 ? (tau - W * fit.beta).norm() / tau_norm : 0.0;
  summary.all_links_valid = true;
  for (int i = 0; i < n; ++i) {
    summary.all_links_valid &= IsPhysicallyValid(
        Eigen::Matrix<double, 10, 1>(fit.parameters.links.col(i)), 1e-9);
  }
  // Block bootstrap: refits on blocks of samples drawn with replacement
  // (blocks keep the noise's correlation in time), from the fit itself.
  const ConsistentFitOptions& c = options.consistent;
  if (c.bootstrap > 1 && fit.converged) {
    const Eigen::Index block = std::max(1, c.bootstrap_block);
    const Eigen::Index blocks = std::max<Eigen::Index>(1, samples / block);
    std::mt19937 rng(c.bootstrap_seed);
    std::uniform_int_distribution<Eigen::Index> pick(0, blocks - 1);
    Eigen::MatrixXd betas(base.rank, c.bootstrap);
    Eigen::MatrixXd standards(model.num_parameters(), c.bootstrap);
    for (int b = 0; b < c.bootstrap; ++b) {
      std::vector<Eigen::Index> rows_of;
      for (Eigen::Index k = 0; k < blocks; ++k) {
        const Eigen::Index first = pick(rng) * block;
        for (Eigen::Index s = first; s < std::min(first + block, samples);
             ++s) {
          rows_of.push_back(s);
        }
      }
      const ConsistentFit again = fit_samples(rows_of, fit.parameters);
      betas.col(b) = again.beta;
      standards.col(b) = model.ToVector(again.parameters);
    }
    auto spread = [](const Eigen::MatrixXd& x) {
      const Eigen::VectorXd mean = x.rowwise().mean();
      return ((x.colwise() - mean).rowwise().squaredNorm() /
              std::max<Eigen::Index>(1, x.cols() - 1))
          .cwiseSqrt()
          .eval();
    };
    summary.beta_std = spread(betas);
    summary.standard_std = spread(standards);
    summary.bootstrap = c.bootstrap;
  }
  return summary;
}

}  // namespace

const char* EstimationMethodName(EstimationMethod method) {
  switch (method) {
    case EstimationMethod::kOls: return "ols";
    case EstimationMethod::kWls: return "wls";
    case EstimationMethod::kTls: return "tls";
    case EstimationMethod::kIv: return "iv";
    case EstimationMethod::kDidim: return "didim";
  }
  return "?";
}

IdentificationResult Identify(const RobotModel& model,
                              const JointLog& log,
                              const IdentificationOptions& options) {
  return Identify(model, std::vector<JointLog>{log}, options);
}

IdentificationResult Identify(const RobotModel& model,
                              const std::vector<JointLog>& logs,
                              const IdentificationOptions& options) {
  IDENT_THROW_UNLESS(!logs.empty(), "identify: expected a log, got none");
  std::vector<PreparedSegments> prepared;
  for (size_t i = 0; i < logs.size(); ++i) {
    IDENT_THROW_UNLESS(logs[i].has_torque,
                       "log ",
                       i + 1,
                       ": expected torque columns tau1..tau",
                       model.num_joints(),
                       ", got none");
    prepared.push_back(PrepareSegments(logs[i], options.preparation));
  }
  const BaseParameters base = ComputeBaseParameters(model, options.base);
  // One row source per log, fresh for each pass.
  auto sources = [&] {
    std::vector<std::unique_ptr<PreparedRows>> rows;
    for (const PreparedSegments& p : prepared) {
      rows.push_back(std::make_unique<PreparedRows>(
          model, base, p, options.block_samples));
    }
    return rows;
  };
  auto pointers = [](const std::vector<std::unique_ptr<PreparedRows>>& rows) {
    std::vector<RowSource*> out;
    for (const auto& r : rows) out.push_back(r.get());
    return out;
  };
  // What preparation did to each log, beside its figures.
  auto with_preparation = [&prepared](IdentificationResult result) {
    for (size_t i = 0; i < result.logs.size(); ++i) {
      LogFigures& log = result.logs[i];
      log.prepared = true;
      log.clock = prepared[i].clock;
      log.segments = static_cast<int>(prepared[i].segments.size());
      log.dropped_segments = prepared[i].dropped_segments;
      log.dropped_samples = prepared[i].dropped_samples;
      log.reversal_samples = prepared[i].reversal_samples;
    }
    return result;
  };
  PlotSamples plot;
  const auto first_pass = sources();
  std::vector<std::unique_ptr<ReadAheadRows>> ahead;
  std::vector<RowSource*> first;
  for (const auto& rows : first_pass) {
    ahead.push_back(std::make_unique<ReadAheadRows>(rows.get()));
    first.push_back(ahead.back().get());
  }
  if (options.loss == RobustLoss::kNone && !options.physically_consistent &&
      options.friction == FrictionModel::kLinear) {
    return with_preparation(Estimate(first, model, base, options, &plot));
  }
  // Robust: from the OLS estimate (which also checks the rank), over the
  // whole W_b and tau.
  IdentificationOptions linear = options;
  if (options.loss != RobustLoss::kNone) linear.method = EstimationMethod::kOls;
  IdentificationResult result =
      with_preparation(Estimate(first, model, base, linear, &plot));
  if (result.termination_type != TerminationType::kConverged) return result;
  const int n = model.num_joints(), r = base.rank;
  Eigen::MatrixXd W(result.samples * n, r);
  Eigen::VectorXd tau(result.samples * n);
  {
    RowBlock A;
    Eigen::VectorXd b, t;
    Eigen::Index row = 0;
    const auto second_pass = sources();
    for (RowSource* again : pointers(second_pass)) {
      while (again->Next(&A, &b, &t)) {
        W.middleRows(row, A.rows()) = A;
        tau.segment(row, b.size()) = b;
        row += A.rows();
      }
    }
  }
  if (options.friction != FrictionModel::kLinear) {
    IDENT_THROW_UNLESS(options.preparation.decimation == 1,
                       "friction model: expected no decimation (the curves "
                       "are fitted on the samples as logged), got ",
                       options.preparation.decimation);
    Eigen::MatrixXd qd(result.samples, n);
    Eigen::Index row = 0;
    for (const PreparedSegments& p : prepared) {
      for (const PreparedLog& segment : p.segments) {
        for (const Eigen::Index k : segment.kept) {
          qd.row(row++) = segment.log.qd.row(k);
        }
      }
    }
    const double floor = 1e-12 * std::max(1.0, tau.cwiseAbs().maxCoeff());
    result.friction = FitNonlinearFriction(model,
                                           base,
                                           W,
                                           tau,
                                           qd,
                                           result.beta,
                                           result.joint_sigma.cwiseMax(floor),
                                           options.friction);
    result.friction_model = options.friction;
  }
  if (options.physically_consistent && options.consistent.bootstrap > 1) {
    const Eigen::Index samples = result.samples;
    const Eigen::Index block = std::max(1, options.consistent.bootstrap_block);
    // One block holding (nearly) the whole log resamples it unchanged: the
    // spread would be 0, not an uncertainty.
    IDENT_THROW_UNLESS(2 * block <= samples,
                       "bootstrap block: expected at most half of the ",
                       samples,
                       " samples used (",
                       samples / 2,
                       "), got ",
                       block);
  }
  if (options.physically_consistent) {
    result.consistent =
        FitConsistentlyToRows(model, base, W, tau, result, options);
  }
  if (options.loss == RobustLoss::kNone) return result;
  Eigen::VectorXd scale = options.robust_scale;
  if (scale.size() == 1) scale = Eigen::VectorXd::Constant(n, scale(0));
  IDENT_THROW_UNLESS(scale.size() == 0 || scale.size() == n,
                     "robust scale: expected 1 or ",
                     n,
                     " values, got ",
                     scale.size());
  IDENT_THROW_UNLESS((scale.array() > 0).all(),
                     "robust scale: expected positive values");
  const RobustFit fit =
      FitRobustly(W, tau, n, result.beta, options.loss, scale);
  if (!fit.converged) {
    result.termination_type = TerminationType::kNonFinite;
    result.message = std::string(RobustLossName(options.loss)) +
                     " fit did not converge: " + fit.message;
    return result;
  }
  result.beta = fit.beta;
  result.beta_std = fit.beta_std;
  // The figures of the robust estimate, overall and per log.
  auto figures_of_rows = [&](Eigen::Index first_row, Eigen::Index rows) {
    Eigen::VectorXd ss = Eigen::VectorXd::Zero(n);
    const auto t = tau.segment(first_row, rows);
    AddResidualSquares(t - W.middleRows(first_row, rows) * result.beta, &ss);
    return FiguresFromResidualSquares(ss, t.squaredNorm(), rows / n);
  };
  const ResidualFigures figures = figures_of_rows(0, tau.size());
  result.residual_rms = figures.rms;
  result.relative_error = figures.relative_error;
  Eigen::Index first_row = 0;
  for (LogFigures& log : result.logs) {
    const ResidualFigures own = figures_of_rows(first_row, log.samples * n);
    log.residual_rms = own.rms;
    log.relative_error = own.relative_error;
    first_row += log.samples * n;
  }
  result.robust = RobustSummary{options.loss,
                                RobustLossTuning(options.loss),
                                fit.scale,
                                fit.down_weighted,
                                fit.rows,
                                fit.iterations};
  result.message = "converged";
  plot.Fill(result.beta, &result);
  return result;
}

bool CanStream(const IdentificationOptions& options) {
  const PreparationOptions& p = options.preparation;
  return p.cutoff_hz == 0 && !p.derive_rates && p.decimation == 1 &&
         p.margin == 0 && p.torque_cutoff_hz == 0 &&
         p.resampling.rate_hz == 0 && options.loss == RobustLoss::kNone &&
         !options.physically_consistent &&
         options.friction == FrictionModel::kLinear;
}

IdentificationResult IdentifyStreaming(const RobotModel& model,
                                       const std::string& path,
                                       const LogFormat& format,
                                       const IdentificationOptions& options,
                                       const ProgressCallback& progress) {
  return IdentifyStreaming(
      model, std::vector<std::string>{path}, format, options, progress);
}

IdentificationResult IdentifyStreaming(const RobotModel& model,
                                       const std::vector<std::string>& paths,
                                       const LogFormat& format,
                                       const IdentificationOptions& options,
                                       const ProgressCallback& progress) {
  IDENT_THROW_UNLESS(CanStream(options),
                     "streaming identification: expected "
                     "no filtering, derivation, resampling, decimation or "
                     "margin");
  IDENT_THROW_UNLESS(!paths.empty(), "identify: expected a log, got none");
  std::vector<std::unique_ptr<LogReader>> readers;
  for (const std::string& path : paths) {
    readers.push_back(std::make_unique<LogReader>(path, model, format));
    const LogReader& reader = *readers.back();
    IDENT_THROW_UNLESS(reader.has_velocity() && reader.has_acceleration(),
                       path,
                       ": expected qd and qdd columns to stream (or prepare "
                       "the log in memory to derive them)");
    IDENT_THROW_UNLESS(reader.has_torque(), path, ": expected torque columns");
  }
  const BaseParameters base = ComputeBaseParameters(model, options.base);
  // Report progress every block, counting over all logs.
  class WithProgress : public RowSource {
   public:
    WithProgress(std::unique_ptr<RowSource> inner,
                 const ProgressCallback& callback,
                 Eigen::Index* seen)
        : inner_(std::move(inner)), callback_(callback), seen_(seen) {}
    bool Next(RowBlock* A,
              Eigen::VectorXd* b,
              Eigen::VectorXd* t) override {
      const bool more = inner_->Next(A, b, t);
      if (more && callback_) callback_(*seen_ += t->size());
      return more;
    }

   private:
    std::unique_ptr<RowSource> inner_;
    const ProgressCallback& callback_;
    Eigen::Index* seen_;
  };
  Eigen::Index seen = 0;
  std::vector<std::unique_ptr<StreamedRows>> streamed;
  std::vector<std::unique_ptr<WithProgress>> sources;
  std::vector<RowSource*> pointers;
  for (const auto& reader : readers) {
    streamed.push_back(std::make_unique<StreamedRows>(
        model, base, reader.get(), options.preparation.min_speed,
        options.block_samples));
    sources.push_back(std::make_unique<WithProgress>(
        std::make_unique<ReadAheadRows>(streamed.back().get()), progress,
        &seen));
    pointers.push_back(sources.back().get());
  }
  PlotSamples plot;
  IdentificationResult result = Estimate(pointers, model, base, options, &plot);
  for (size_t i = 0; i < result.logs.size(); ++i) {
    IDENT_THROW_UNLESS(result.logs[i].samples > 0,
                       paths[i],
                       ": expected samples, got none");
  }
  return result;
}

ValidationResult Validate(const RobotModel& model,
                          const IdentificationResult& estimate,
                          const JointLog& log,
                          const PreparationOptions& preparation) {
  IDENT_THROW_UNLESS(estimate.termination_type == TerminationType::kConverged,
                     "validation: expected a converged estimate");
  IDENT_THROW_UNLESS(log.has_torque, "validation log: expected torque columns");
  const PreparedSegments prepared = PrepareSegments(log, preparation);
  PreparedRows rows(model, estimate.base, prepared, 4096);
  const int n = model.num_joints();
  Eigen::VectorXd ss = Eigen::VectorXd::Zero(n);
  double tau_squared = 0.0;
  RowBlock A;
  Eigen::VectorXd b, t;
  while (rows.Next(&A, &b, &t)) {
    AddResidualSquares(b - A * estimate.beta, &ss);
    tau_squared += b.squaredNorm();
  }
  ValidationResult v;
  v.samples = prepared.num_kept();
  const ResidualFigures figures =
      FiguresFromResidualSquares(ss, tau_squared, v.samples);
  v.residual_rms = figures.rms;
  v.relative_error = figures.relative_error;
  return v;
}

}  // namespace ident
