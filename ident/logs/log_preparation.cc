#include "ident/logs/log_preparation.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "ident/logs/internal/computed_signal_filter.h"
#include "ident/support/error.h"
#include "ident/support/internal/huge_pages.h"

namespace ident {

bool NeedsUniformGrid(const PreparationOptions& options, const JointLog& log) {
  return options.cutoff_hz != 0 || options.torque_cutoff_hz != 0 ||
         options.decimation != 1 || options.derive_rates ||
         options.method == DerivativeMethod::kSavitzkyGolay ||
         options.resampling.rate_hz != 0 || !log.has_velocity ||
         !log.has_acceleration;
}

PreparedLog PrepareLog(JointLog log, const PreparationOptions& options) {
  const Eigen::Index N = log.num_samples();
  IDENT_THROW_UNLESS(N >= 3, "log: expected at least 3 samples, got ", N);
  // Nothing filters or derives: the clock may be irregular, and the period
  // reported is its median step.
  const double dt = NeedsUniformGrid(options, log)
                        ? UniformStep(log.t, "log: sample")
                        : MedianStep(log.t);
  IDENT_THROW_UNLESS(options.cutoff_hz >= 0 && std::isfinite(options.cutoff_hz),
                     "cutoff: expected a frequency > 0 [Hz] (0: no filter), "
                     "got ",
                     options.cutoff_hz);
  IDENT_THROW_UNLESS(options.decimation >= 1,
                     "decimation: expected a factor ",
                     ">= 1, got ",
                     options.decimation);
  IDENT_THROW_UNLESS(options.margin >= 0 && 2 * options.margin < N,
                     "margin: expected 0 to ",
                     (N - 1) / 2,
                     " samples, got ",
                     options.margin);
  IDENT_THROW_UNLESS(options.torque_cutoff_hz >= 0 &&
                         std::isfinite(options.torque_cutoff_hz),
                     "torque cutoff: expected a frequency > 0 [Hz] (0: no ",
                     "filter), got ",
                     options.torque_cutoff_hz);
  IDENT_THROW_UNLESS(options.min_speed >= 0,
                     "minimum speed: expected >= 0, ",
                     "got ",
                     options.min_speed);

  PreparedLog out;
  out.sample_period = dt;
  const double rate = 1.0 / dt;
  const bool derive =
      options.derive_rates || !log.has_velocity || !log.has_acceleration;
  // Taken field by field: what is kept as logged is moved, what is filtered
  // or derived is written once (at 1M samples each 7-joint column block is
  // 56 MB of fresh memory).
  out.log.t = std::move(log.t);
  out.log.tau = std::move(log.tau);
  out.log.has_velocity = log.has_velocity;
  out.log.has_acceleration = log.has_acceleration;
  out.log.has_torque = log.has_torque;
  if (!derive) {
    out.log.qd = std::move(log.qd);
    out.log.qdd = std::move(log.qdd);
  }
  if (options.cutoff_hz > 0) {
    const LowPassFilter f =
        ButterworthLowPass(options.order, options.cutoff_hz, rate);
    out.log.q = ZeroPhaseFilter(f, log.q);
  } else {
    out.log.q = std::move(log.q);
  }
  if (derive) {
    if (options.method == DerivativeMethod::kCentralDifference) {
      out.log.qd = CentralDifference(out.log.q, dt);
      out.log.qdd = CentralDifference(out.log.qd, dt);
    } else {
      const int w = options.savitzky_golay_window;
      const int d = options.savitzky_golay_degree;
      out.log.qd = SavitzkyGolay(out.log.q, dt, w, d, 1);
      out.log.qdd = SavitzkyGolay(out.log.q, dt, w, d, 2);
    }
    out.log.has_velocity = out.log.has_acceleration = true;
  }
  // One low-pass for tau and W: the decimation's anti-alias (80 % of the
  // decimated Nyquist frequency) or the torque cut-off, the lower one.
  double parallel_cutoff = options.torque_cutoff_hz;
  if (options.decimation > 1) {
    const double anti_alias = 0.8 * 0.5 * rate / options.decimation;
    if (parallel_cutoff == 0 || anti_alias < parallel_cutoff) {
      parallel_cutoff = anti_alias;
    }
  }
  if (parallel_cutoff > 0) {
    IDENT_THROW_UNLESS(parallel_cutoff < 0.5 * rate,
                       "torque cutoff: expected below the Nyquist frequency ",
                       0.5 * rate,
                       " Hz, got ",
                       parallel_cutoff);
    out.parallel_filter =
        ButterworthLowPass(options.order, parallel_cutoff, rate);
    out.noise_variance_factor =
        NoiseVarianceFactor(out.parallel_filter, options.decimation);
  }
  for (Eigen::Index k = options.margin; k < N - options.margin;
       k += options.decimation) {
    if (options.min_speed > 0 &&
        out.log.qd.row(k).cwiseAbs().minCoeff() < options.min_speed) {
      continue;
    }
    out.kept.push_back(k);
  }
  IDENT_THROW_UNLESS(!out.kept.empty(),
                     "log preparation: expected samples ",
                     "to remain after the margin, decimation and speed test, ",
                     "got none");
  return out;
}

Eigen::MatrixXd ParallelFilteredRows(const PreparedLog& prepared,
                                     int n,
                                     Eigen::Index cols,
                                     const SampleRowsWriter& write) {
  const Eigen::Index kept = static_cast<Eigen::Index>(prepared.kept.size());
  Eigen::MatrixXd out = UntouchedMatrix<Eigen::MatrixXd>(kept * n, cols);
  if (!prepared.parallel_filter) {
    for (Eigen::Index k = 0; k < kept; ++k) {
      write(prepared.kept[k], out.middleRows(k * n, n), 0);
    }
    return out;
  }
  // A sample's n x cols rows are one row of n * cols signals.
  Eigen::MatrixXd scratch[2] = {Eigen::MatrixXd(n, cols),
                                Eigen::MatrixXd(n, cols)};
  const ComputeSamples compute = [&](Eigen::Index first,
                                     Eigen::Index count,
                                     double* rows,
                                     Eigen::Index stride,
                                     int thread) {
    for (Eigen::Index s = 0; s < count; ++s) {
      write(first + s, scratch[thread], thread);
      Eigen::Map<RowMajorMatrix>(rows + s * stride, n, cols) = scratch[thread];
    }
  };
  const RowMajorMatrix filtered =
      ZeroPhaseFilterComputed(*prepared.parallel_filter,
                              prepared.log.num_samples(),
                              n * cols,
                              compute,
                              prepared.kept);
  for (Eigen::Index k = 0; k < kept; ++k) {
    out.middleRows(k * n, n) =
        Eigen::Map<const RowMajorMatrix>(filtered.row(k).data(), n, cols);
  }
  return out;
}

double NoiseVarianceFactor(const std::optional<LowPassFilter>& filter, int k) {
  if (!filter) return 1.0;
  // The impulse response, long enough for the slowest pole to die out.
  Eigen::Index length = 1024;
  Eigen::VectorXd h;
  for (;; length *= 2) {
    Eigen::VectorXd impulse = Eigen::VectorXd::Zero(length);
    impulse(length / 2) = 1.0;
    h = ZeroPhaseFilter(*filter, impulse);
    const double tail = h.head(length / 8).cwiseAbs().maxCoeff();
    if (tail < 1e-9 * h.cwiseAbs().maxCoeff() || length > (1 << 24)) break;
  }
  auto R = [&h](Eigen::Index lag) {
    const Eigen::Index n = h.size() - lag;
    return n > 0 ? h.head(n).dot(h.tail(n)) : 0.0;
  };
  double sum = R(0);
  for (Eigen::Index m = 1; m * k < h.size(); ++m) sum += 2.0 * R(m * k);
  return sum / R(0);
}

Eigen::Index PreparedSegments::num_kept() const {
  Eigen::Index kept = 0;
  for (const PreparedLog& s : segments) {
    kept += static_cast<Eigen::Index>(s.kept.size());
  }
  return kept;
}

Eigen::Index MinimumSegmentSamples(const PreparationOptions& options) {
  // Below 16 samples a filter or a derivative is all ends.
  Eigen::Index minimum = std::max(16, 2 * options.margin + 1);
  if (options.method == DerivativeMethod::kSavitzkyGolay) {
    minimum = std::max<Eigen::Index>(minimum, options.savitzky_golay_window);
  }
  return minimum;
}

PreparedSegments PrepareSegments(JointLog log,
                                 const PreparationOptions& options) {
  ResamplingOptions resampling = options.resampling;
  resampling.keep_clock = !NeedsUniformGrid(options, log);
  UniformSegments uniform = ResampleUniformly(std::move(log), resampling);
  PreparedSegments out;
  out.clock = uniform.clock;
  const Eigen::Index minimum = MinimumSegmentSamples(options);
  Eigen::Index longest = 0;
  for (size_t i = 0; i < uniform.segments.size(); ++i) {
    JointLog& segment = uniform.segments[i];
    longest = std::max(longest, segment.num_samples());
    if (segment.num_samples() < minimum) {
      ++out.dropped_segments;
      out.dropped_samples += segment.num_samples();
      continue;
    }
    PreparedLog prepared = PrepareLog(std::move(segment), options);
    // A filter's correlation dominates that of the interpolation, which
    // only matters without one (their product would count it twice).
    if (!prepared.parallel_filter) {
      prepared.noise_variance_factor = uniform.noise_variance_factor[i];
    }
    if (!uniform.across_reversal.empty()) {
      const std::vector<bool>& reversal = uniform.across_reversal[i];
      const auto end = std::remove_if(
          prepared.kept.begin(), prepared.kept.end(), [&](Eigen::Index k) {
            return reversal[k];
          });
      out.reversal_samples += prepared.kept.end() - end;
      prepared.kept.erase(end, prepared.kept.end());
      if (prepared.kept.empty()) continue;
    }
    out.segments.push_back(std::move(prepared));
  }
  IDENT_THROW_UNLESS(!out.segments.empty(),
                     "log: expected a segment of at least ",
                     minimum,
                     " samples between gaps (steps above ",
                     options.resampling.max_gap_steps,
                     " median steps of ",
                     out.clock.median_step,
                     " s), got ",
                     uniform.segments.size(),
                     " segments of at most ",
                     longest,
                     " samples");
  return out;
}

}  // namespace ident
