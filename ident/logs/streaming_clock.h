#pragma once

#include <Eigen/Core>
#include <vector>

#include "ident/logs/log_resampling.h"

namespace ident {

/// A log's clock seen one block at a time (a streamed log, never held
/// whole), for the report: its first and last time, largest step, median
/// step and profile (ClockSummary's fields) in memory that does not grow
/// with the log.
class StreamingClock {
 public:
  /// The next samples' times, in order.
  void Add(const Eigen::VectorXd& t);

  /// The clock so far: resampled false (a streamed log is fitted as
  /// logged), sample_period the median step. The median is that of an
  /// evenly strided subset of at most 2^16 steps; gaps counts the steps
  /// above max_gap_steps times it among those above 3 times the median
  /// of the first 1000 steps (all of them, unless the rate grows more
  /// than threefold after the start).
  ClockSummary Summary(double max_gap_steps) const;
  double first() const { return first_; }
  double last() const { return last_; }

 private:
  void AddStep(double time, double step);

  Eigen::Index samples_ = 0;
  double first_ = 0.0, last_ = 0.0, largest_ = 0.0;
  // Every stride_-th step (the stride doubles as the subset fills).
  std::vector<double> subset_;
  Eigen::Index stride_ = 1, steps_ = 0;
  // The profile: bins of per_bin_ steps (pairs merge as they fill).
  std::vector<double> profile_t_, profile_step_;
  Eigen::Index per_bin_ = 1, in_bin_ = 0;
  // Steps that may be gaps, once the first 1000 steps set the bar.
  double candidate_above_ = 0.0;
  std::vector<double> candidates_;
};

}  // namespace ident
