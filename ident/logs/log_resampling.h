#pragma once

#include <Eigen/Core>
#include <vector>

#include "ident/logs/log_reader.h"

namespace ident {

/// How the clock of a log is made uniform before filtering and derivation.
struct ResamplingOptions {
  /// Rate of the uniform grid [Hz]; 0: the median step of the log, and no
  /// resampling at all when every step already equals it (to 1e-6).
  double rate_hz = 0.0;
  /// A step longer than this many median steps is a gap: the log is split
  /// there into segments, never interpolated across.
  double max_gap_steps = 10.0;
  /// The samples are wanted as logged (nothing filters or derives them):
  /// the log stays one segment, its clock summarised but neither split
  /// nor resampled.
  bool keep_clock = false;
};

/// What was done to the clock of one log.
struct ClockSummary {
  bool resampled = false;
  double median_step = 0.0;    // of the log as recorded [s]
  double largest_step = 0.0;   // [s]
  double sample_period = 0.0;  // of the uniform segments [s]
  int gaps = 0;                // steps above max_gap_steps * median_step
  /// The largest step in each of up to kClockProfileBins runs of equal
  /// sample counts, and the time each run starts [s], as recorded.
  std::vector<double> profile_t, profile_step;
};

constexpr int kClockProfileBins = 500;

/// A log split at its gaps, each segment on a uniform grid.
struct UniformSegments {
  std::vector<JointLog> segments;
  /// Per segment, the grid samples interpolated between two logged samples
  /// where some joint's velocity changes sign (empty when not resampled).
  /// There the torque mixes both Coulomb branches and matches no state:
  /// identification leaves them out.
  std::vector<std::vector<bool>> across_reversal;
  /// Per segment, how much linear interpolation understates white torque
  /// noise for least squares: its long-run variance over its pointwise
  /// one, sum_k w_k^2 / sum_j (a_j^2 + b_j^2) with w_k the total weight of
  /// logged sample k (1 when not resampled).
  std::vector<double> noise_variance_factor;
  ClockSummary clock;
};

/// Splits a log at its gaps and resamples each piece onto a uniform grid
/// starting at its first sample. Positions are interpolated by cubic
/// Hermite polynomials (slopes from qd when logged, else from the
/// three-point derivative on the uneven grid), qd likewise from qdd, and
/// qdd and tau linearly: at control rates the interpolation error is far
/// below the noise, and no filter sees the jitter as high-frequency noise.
/// A log already uniform and without gaps becomes the one segment as it is
/// (moved, not copied, when passed as an rvalue).
/// @throws InputError for time that does not increase or bad options.
UniformSegments ResampleUniformly(JointLog log,
                                  const ResamplingOptions& options);

/// The step of a uniform clock, (t(N-1) - t(0)) / (N-1), after checking
/// that every step equals it to 1e-6 (the rule ResampleUniformly uses).
/// @throws InputError "<where> K: expected a uniform time step of ..., got
/// ..." naming the first step that is not.
double UniformStep(const Eigen::Ref<const Eigen::VectorXd>& t,
                   const char* where);

/// The median of the steps t(k+1) - t(k).
double MedianStep(const Eigen::Ref<const Eigen::VectorXd>& t);

}  // namespace ident
