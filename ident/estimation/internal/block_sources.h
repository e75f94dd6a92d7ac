#pragma once

// Where the rows of a log come from when it is folded into the estimate:
// a prepared log in memory (with its parallel filter), a log file read
// block by block, and the evenly spaced samples kept for the plots. Only
// identification.cc includes this.
#include <Eigen/Core>
#include <future>
#include <memory>
#include <vector>

#include "ident/dynamics/regressor.h"
#include "ident/estimation/base_parameters.h"
#include "ident/estimation/identification.h"
#include "ident/estimation/internal/joint_factors.h"
#include "ident/estimation/internal/two_lane_fold.h"
#include "ident/logs/internal/computed_signal_filter.h"
#include "ident/logs/log_checks.h"
#include "ident/logs/log_preparation.h"
#include "ident/logs/log_reader.h"
#include "ident/model/robot_model.h"
#include "ident/support/error.h"

namespace ident {
namespace internal {

// A source of the base-regressor rows W_b and torques, block by block and
// sample-major (row s*n + j is joint j of sample s): the passes that need
// the rows themselves (the robust and consistent fits, validation).
class RowSource {
 public:
  virtual ~RowSource() = default;
  // The next block and the times of its samples; false at the end.
  virtual bool Next(RowBlock* A, Eigen::VectorXd* b, Eigen::VectorXd* t) = 0;
};

// A prepared log in memory, segment after segment, block by block. Without
// a parallel filter a block holds the kept samples' states; with one
// (decimation, torque cut-off) the same low-pass runs over tau and the
// segment's full-rate W_b before the kept rows are taken, and a block holds
// those rows, packed (PackedRows).
class PreparedBlocks : public BlockSource, public RowSource {
 public:
  PreparedBlocks(const RobotModel& model,
                 const BaseParameters& base,
                 const PreparedSegments& prepared,
                 int block_samples)
      : model_(model),
        base_(base),
        prepared_(prepared),
        block_(std::max(1, block_samples)),
        layout_(base, ActiveColumns(model, base)),
        regressor_(model, base),
        second_regressor_(model, base) {}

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

  // Back to the first sample, for another pass; a segment's filtered rows
  // are kept when it is the only one (they are not filtered twice).
  void Rewind() {
    segment_ = 0;
    next_ = 0;
  }

  bool Next(FoldBlock* block) override {
    while (segment_ < prepared_.segments.size() &&
           next_ >= static_cast<Eigen::Index>(
                        prepared_.segments[segment_].kept.size())) {
      ++segment_;
      next_ = 0;
    }
    if (segment_ >= prepared_.segments.size()) return false;
    const PreparedLog& segment = prepared_.segments[segment_];
    const JointLog& log = segment.log;
    const int n = model_.num_joints();
    const Eigen::Index total = static_cast<Eigen::Index>(segment.kept.size());
    const Eigen::Index count = std::min<Eigen::Index>(block_, total - next_);
    const Eigen::Index* kept = segment.kept.data() + next_;
    JointLog& samples = block->samples;
    samples.t.resize(count);
    for (Eigen::Index c = 0; c < count; ++c) samples.t(c) = log.t(kept[c]);
    block->rows_given = segment.parallel_filter.has_value();
    if (block->rows_given) {
      if (filtered_segment_ != segment_) FilterSegment(segment);
      block->packed = filtered_.middleRows(next_, count);
    } else {
      samples.q.resize(count, n);
      samples.qd.resize(count, n);
      samples.qdd.resize(count, n);
      samples.tau.resize(count, n);
      for (Eigen::Index c = 0; c < count; ++c) {
        samples.q.row(c) = log.q.row(kept[c]);
        samples.qd.row(c) = log.qd.row(kept[c]);
        samples.qdd.row(c) = log.qdd.row(kept[c]);
        samples.tau.row(c) = log.tau.row(kept[c]);
      }
    }
    next_ += count;
    return true;
  }

  bool Next(RowBlock* A, Eigen::VectorXd* b, Eigen::VectorXd* t) override {
    if (!Next(&block_rows_)) return false;
    t->swap(block_rows_.samples.t);
    const Eigen::Index count = t->size();
    A->resize(count * model_.num_joints(), base_.rank);
    b->resize(count * model_.num_joints());
    for (Eigen::Index c = 0; c < count; ++c) {
      if (block_rows_.rows_given) {
        layout_.Unpack(block_rows_.packed.row(c).data(), c, A, b);
      } else {
        regressor_.WriteBaseRows(block_rows_.samples, c, c, A, b);
      }
    }
    return true;
  }

 private:
  // The kept samples' rows of W_b and tau, packed, low-passed in parallel
  // at the full rate: the rows are computed as the filter needs them, never
  // all held (3.5 GB for a Panda at 1M samples), and only their active
  // values are filtered (the others stay zero).
  void FilterSegment(const PreparedLog& segment) {
    const JointLog& log = segment.log;
    SampleRegressor* regressors[2] = {&regressor_, &second_regressor_};
    const ComputeSamples packed_rows = [&](Eigen::Index first,
                                           Eigen::Index count,
                                           double* out,
                                           Eigen::Index stride,
                                           int thread) {
      for (Eigen::Index s = 0; s < count; ++s) {
        const Eigen::MatrixXd& Y = regressors[thread]->Compute(log, first + s);
        layout_.Pack(Y, log, first + s, out + s * stride);
      }
    };
    filtered_ = ZeroPhaseFilterComputed(*segment.parallel_filter,
                                        log.num_samples(),
                                        layout_.width(),
                                        packed_rows,
                                        segment.kept);
    filtered_segment_ = segment_;
  }

  const RobotModel& model_;
  const BaseParameters& base_;
  const PreparedSegments& prepared_;
  Eigen::Index block_;
  PackedRows layout_;
  SampleRegressor regressor_, second_regressor_;
  FoldBlock block_rows_;  // the block Next(A, b, t) turns into rows
  RowMajorMatrix filtered_;  // the kept samples' packed rows, filtered
  // The segment whose rows filtered_ holds (none: past the last).
  size_t filtered_segment_ = static_cast<size_t>(-1);
  size_t segment_ = 0;
  Eigen::Index next_ = 0;
};

// A log file's samples read block by block: memory stays bounded whatever
// the log's length (no filtering, rates taken from the log).
class StreamedBlocks : public BlockSource {
 public:
  // Every sample read passes `checks` first (units, fingerprint, noise;
  // none: nullptr).
  StreamedBlocks(LogReader* reader,
                 LogChecks* checks,
                 double min_speed,
                 int block_samples)
      : reader_(reader),
        checks_(checks),
        min_speed_(min_speed),
        block_(std::max(1, block_samples)) {}

  bool Next(FoldBlock* block) override {
    JointLog& samples = block->samples;
    const Eigen::Index rows = reader_->ReadBlock(block_, &samples);
    if (rows == 0) return false;
    if (checks_) checks_->Add(samples);
    block->rows_given = false;
    if (min_speed_ > 0) KeepMoving(&samples);
    return true;
  }

 private:
  // Drops the samples where some joint moves slower than min_speed_.
  void KeepMoving(JointLog* samples) const {
    const Eigen::Index rows = samples->t.size();
    Eigen::Index used = 0;
    for (Eigen::Index s = 0; s < rows; ++s) {
      if (BelowMinSpeed(samples->qd, s, min_speed_)) continue;
      if (used != s) {
        samples->t(used) = samples->t(s);
        samples->q.row(used) = samples->q.row(s);
        samples->qd.row(used) = samples->qd.row(s);
        samples->qdd.row(used) = samples->qdd.row(s);
        samples->tau.row(used) = samples->tau.row(s);
      }
      ++used;
    }
    const Eigen::Index n = samples->q.cols();
    samples->t.conservativeResize(used);
    samples->q.conservativeResize(used, n);
    samples->qd.conservativeResize(used, n);
    samples->qdd.conservativeResize(used, n);
    samples->tau.conservativeResize(used, n);
  }

  LogReader* reader_;
  LogChecks* checks_;
  double min_speed_;
  Eigen::Index block_;
};

// A log file read again for the rows of its samples (a second pass, with
// the estimate: the residuals' correlation). The next block is parsed on
// another thread while this one's rows are built.
class StreamedRows : public RowSource {
 public:
  StreamedRows(const RobotModel& model,
               const BaseParameters& base,
               const std::string& path,
               const LogFormat& format,
               double min_speed,
               int block_samples)
      : reader_(path, model, format),
        blocks_(&reader_, nullptr, min_speed, block_samples),
        regressor_(model, base),
        n_(model.num_joints()),
        rank_(base.rank) {
    ReadAhead();
  }

  ~StreamedRows() override {
    if (ahead_.valid()) ahead_.wait();
  }

  bool Next(RowBlock* A, Eigen::VectorXd* b, Eigen::VectorXd* t) override {
    if (!ahead_.valid() || !ahead_.get()) return false;
    std::swap(block_, spare_);
    ReadAhead();
    const JointLog& samples = block_.samples;
    const Eigen::Index count = samples.t.size();
    A->resize(count * n_, rank_);
    b->resize(count * n_);
    for (Eigen::Index c = 0; c < count; ++c) {
      regressor_.WriteBaseRows(samples, c, c, A, b);
    }
    *t = samples.t;
    return true;
  }

 private:
  void ReadAhead() {
    ahead_ = std::async(std::launch::async,
                        [this] { return blocks_.Next(&spare_); });
  }

  LogReader reader_;
  StreamedBlocks blocks_;
  SampleRegressor regressor_;
  FoldBlock block_, spare_;  // rows built from block_, spare_ being read
  std::future<bool> ahead_;
  int n_;
  int rank_;
};

// Keeps about 1000 evenly spaced samples of an unknown-length stream: every
// `stride`-th, the stride doubling (and every other kept one dropped) when
// 2000 are held.
class PlotSamples {
 public:
  // The block's samples, the first of them sample `first_sample` of the
  // stream; the rows of the ones kept are built here when not given, and
  // unpacked (`layout`) when given.
  void Offer(const FoldBlock& block,
             Eigen::Index first_sample,
             SampleRegressor* regressor,
             const PackedRows& layout) {
    for (Eigen::Index s = 0; s < block.num_samples(); ++s) {
      const Eigen::Index sample = first_sample + s;
      if (sample % stride_ != 0) continue;
      index_.push_back(sample);
      t_.push_back(block.samples.t(s));
      rows_.resize(layout.num_joints(), regressor->base().rank);
      torques_.resize(layout.num_joints());
      if (block.rows_given) {
        layout.Unpack(block.packed.row(s).data(), 0, &rows_, &torques_);
      } else {
        regressor->WriteBaseRows(block.samples, s, 0, &rows_, &torques_);
      }
      // Into the storage of a sample dropped before, if any: no allocation
      // (and no fresh pages) per kept sample once 2000 are held.
      const size_t kept = index_.size() - 1;
      if (A_.size() == kept) {
        A_.emplace_back();
        b_.emplace_back();
      }
      A_[kept] = rows_;
      b_[kept] = torques_;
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
      A_[out].swap(A_[i]);
      b_[out].swap(b_[i]);
      ++out;
    }
    index_.resize(out);
    t_.resize(out);
  }
  Eigen::Index stride_ = 1;
  std::vector<Eigen::Index> index_;
  std::vector<double> t_;
  // The kept samples' rows and torques, index_.size() of them; the ones
  // after are storage to reuse.
  std::vector<Eigen::MatrixXd> A_;
  std::vector<Eigen::VectorXd> b_;
  RowBlock rows_;  // a sample's rows being built
  Eigen::VectorXd torques_;
};

}  // namespace internal
}  // namespace ident
