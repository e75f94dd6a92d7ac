#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <vector>

#include "ident/logs/log_reader.h"
#include "ident/logs/log_resampling.h"
#include "ident/logs/signal_processing.h"

namespace ident {

enum class DerivativeMethod { kCentralDifference, kSavitzkyGolay };

/// How a log is prepared for identification.
struct PreparationOptions {
  /// Zero-phase Butterworth low-pass on q (0: none) [Hz], and its order.
  double cutoff_hz = 0.0;
  int order = 4;
  /// Velocities and accelerations: derived from the (filtered) positions
  /// when the log has none, or always when `derive_rates` is set.
  bool derive_rates = false;
  DerivativeMethod method = DerivativeMethod::kCentralDifference;
  int savitzky_golay_window = 11;  // samples, odd
  int savitzky_golay_degree = 3;
  /// Keep every k-th sample after the same anti-alias low-pass is applied to
  /// the torques and to the regressor columns ("parallel filtering").
  int decimation = 1;
  /// Samples dropped at each end of each segment (after filtering, before
  /// decimation); kMarginFromFilters: the filters' transients
  /// (EdgeTransientsOf), so that no sample the end padding reaches is fitted.
  static constexpr int kMarginFromFilters = -1;
  int margin = kMarginFromFilters;
  /// Drop samples where some |qd_i| is below this [rad/s or m/s]: sign(qd)
  /// is ill-defined there (0: keep all).
  double min_speed = 0.0;
  /// Zero-phase Butterworth low-pass on the torques [Hz] (0: none), applied
  /// in parallel to the regressor columns so that tau = W beta still holds;
  /// with decimation the lower of the two cut-offs is used.
  double torque_cutoff_hz = 0.0;
  /// Irregular clocks and gaps (PrepareSegments).
  ResamplingOptions resampling;
};

/// Samples at each end of a segment that each filter in use reaches from
/// the segment's ends; they add up, for each filter works on the output of
/// the one before (the parallel one on rows built from the filtered and
/// derived states).
struct EdgeTransients {
  Eigen::Index position_filter = 0;  // --cutoff
  Eigen::Index derivative = 0;       // central differences or Savitzky-Golay
  Eigen::Index parallel_filter = 0;  // --torque-cutoff, decimation
  Eigen::Index total() const {
    return position_filter + derivative + parallel_filter;
  }
};

/// The transients of the filters `options` use at `rate_hz` on a log with
/// or without logged rates, each computed from its impulse response
/// (ZeroPhaseTransient); a filter reaching past `limit` samples counts as
/// limit + 1.
EdgeTransients EdgeTransientsOf(const PreparationOptions& options,
                                double rate_hz,
                                bool derive,
                                Eigen::Index limit);

/// A log ready for identification: full-rate states (filtered, with
/// rates), the rows to keep, and the filter to apply in parallel to the
/// torques and to the regressor before keeping them.
struct PreparedLog {
  JointLog log;                    // q, qd, qdd and tau at the full rate
  std::vector<Eigen::Index> kept;  // rows that survive margin, decimation
                                   // and the speed test, increasing
  /// Low-pass run over tau and W before the kept rows are taken: the
  /// decimation anti-alias and the torque cut-off (none when neither).
  std::optional<LowPassFilter> parallel_filter;
  double sample_period = 0.0;
  /// Samples dropped at each end, and whether they came from the filters'
  /// transients (or from PreparationOptions::margin).
  Eigen::Index margin = 0;
  bool margin_from_filters = false;
  EdgeTransients transients;
  /// Long-run over pointwise variance of white torque noise in the kept
  /// rows (NoiseVarianceFactor), by which the least-squares variance of
  /// beta is scaled: rows of low-passed or interpolated torques are
  /// correlated, and sigma^2 (W^T W)^-1 alone would understate it.
  double noise_variance_factor = 1.0;
  /// Pointwise variance of white torque noise in the kept rows over that
  /// of the log (WhiteNoiseGain of the parallel filter).
  double white_noise_gain = 1.0;
};

/// The variance of white noise through the zero-phase filter over its
/// variance before (the impulse response's sum of squares); 1 without.
double WhiteNoiseGain(const std::optional<LowPassFilter>& filter);

/// For white noise through the zero-phase filter and kept every k-th
/// sample: sum_m R(m k) / R(0), R the autocorrelation of the filter's
/// impulse response (unit DC gain). 1 without a filter.
double NoiseVarianceFactor(const std::optional<LowPassFilter>& filter, int k);

/// Whether preparing `log` needs its samples on a uniform grid: a filter
/// (position or torque cut-off, decimation's parallel filter), a
/// derivative (derive_rates, Savitzky-Golay, or rates the log lacks) or a
/// resampling rate asked for. Without one the samples are fitted as
/// logged, whatever the clock, so that every path (streamed or in memory,
/// with or without the robust or consistent fit) fits the same samples.
bool NeedsUniformGrid(const PreparationOptions& options, const JointLog& log);

/// Whether q-dot and q-ddot come from the positions (by the options or for
/// want of logged ones) rather than from the log.
bool DerivesRates(const PreparationOptions& options, const JointLog& log);

/// Filters, differentiates and selects one segment. The time step must be
/// uniform (to 1e-6 relative) where NeedsUniformGrid. The filters'
/// transients must leave at least half the segment, whatever the margin.
/// What is kept as logged (t, tau, unfiltered q, logged rates) is moved
/// from an rvalue log rather than copied.
/// @throws InputError for a non-uniform or too short log, bad options, or
/// filters whose transients do not fit (naming the lowest cut-off that
/// does).
PreparedLog PrepareLog(JointLog log, const PreparationOptions& options);

/// A stretch of a log's time that is not fitted, and why: the filters'
/// transients or --margin at a segment's ends, a gap in the clock, a
/// segment too short to prepare, resampled samples across a velocity
/// reversal, or samples below --min-speed.
struct DroppedSpan {
  enum class Reason { kMargin, kGap, kShortSegment, kReversal, kSlow };
  Reason reason = Reason::kMargin;
  double from = 0.0, to = 0.0;  // s, the first and last sample's times
  Eigen::Index samples = 0;     // on the grid (0 for a gap)
};
const char* DroppedSpanReasonName(DroppedSpan::Reason reason);

/// A whole log prepared: split at its gaps, each segment resampled onto a
/// uniform grid and prepared on its own (no filter or derivative crosses a
/// gap).
struct PreparedSegments {
  std::vector<PreparedLog> segments;
  ClockSummary clock;
  /// Samples dropped at each end of each segment, as in PreparedLog.
  Eigen::Index margin = 0;
  bool margin_from_filters = false;
  EdgeTransients transients;
  /// Segments too short to prepare (fewer than MinimumSegmentSamples), and
  /// their samples on the uniform grid.
  int dropped_segments = 0;
  Eigen::Index dropped_samples = 0;
  /// Resampled samples left out because they fall between two logged
  /// samples across a velocity reversal (see UniformSegments).
  Eigen::Index reversal_samples = 0;
  /// Where, in time order, and the times of the log's first and last
  /// samples.
  std::vector<DroppedSpan> dropped_spans;
  double t_first = 0.0, t_last = 0.0;
  Eigen::Index num_kept() const;
};

/// Whether sample k of `qd` is too slow to fit (--min-speed): some joint's
/// |qd| below min_speed, where sign(qd) is ill-defined. Never for 0.
inline bool BelowMinSpeed(const Eigen::MatrixXd& qd, Eigen::Index k,
                          double min_speed) {
  return min_speed > 0 && qd.row(k).cwiseAbs().minCoeff() < min_speed;
}

/// Samples a segment needs for the options with `margin` samples dropped
/// at each end: 16, the Savitzky-Golay window, and four times the filters'
/// transients (they may reach a quarter of a segment from each end,
/// whatever the margin).
Eigen::Index MinimumSegmentSamples(const PreparationOptions& options,
                                   Eigen::Index margin,
                                   const EdgeTransients& transients);

/// ResampleUniformly, then PrepareLog on every segment long enough (a log
/// passed as an rvalue is not copied when uniform and without gaps).
/// @throws InputError when no segment is long enough, or as PrepareLog.
PreparedSegments PrepareSegments(JointLog log,
                                 const PreparationOptions& options);

/// Writes the n rows (n x cols) of full-rate sample s of a prepared log's
/// stacked signal into `rows` (rows s*n .. s*n+n-1 of the stack, as in the
/// observation matrix W). It is called from two threads at once, `thread`
/// (0 or 1) saying which, for scratch memory of each.
using SampleRowsWriter = std::function<void(
    Eigen::Index s, Eigen::Ref<Eigen::MatrixXd> rows, int thread)>;

/// The rows of the kept samples of a stacked signal written sample by
/// sample, low-passed first by the decimation filter of `prepared` if it has
/// one; applied to W and to tau it keeps tau = W beta exact. The full-rate
/// stack is never held (ZeroPhaseFilterComputed): each sample is written
/// twice instead.
Eigen::MatrixXd ParallelFilteredRows(const PreparedLog& prepared,
                                     int n,
                                     Eigen::Index cols,
                                     const SampleRowsWriter& write);

}  // namespace ident
