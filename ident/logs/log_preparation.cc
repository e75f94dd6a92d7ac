#include "ident/logs/log_preparation.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>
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

bool DerivesRates(const PreparationOptions& options, const JointLog& log) {
  return options.derive_rates || !log.has_velocity || !log.has_acceleration;
}

namespace {

// One low-pass for tau and W: the decimation's anti-alias (80 % of the
// decimated Nyquist frequency) or the torque cut-off, the lower one (0:
// none).
double ParallelCutoff(const PreparationOptions& options, double rate) {
  double cutoff = options.torque_cutoff_hz;
  if (options.decimation > 1) {
    const double anti_alias = 0.8 * 0.5 * rate / options.decimation;
    if (cutoff == 0 || anti_alias < cutoff) cutoff = anti_alias;
  }
  return cutoff;
}

// The margin of a segment: given, or the filters' transients.
struct Margin {
  Eigen::Index samples = 0;
  bool from_filters = false;
  EdgeTransients transients;
};

Margin MarginOf(const PreparationOptions& options,
                const EdgeTransients& transients) {
  Margin m;
  m.transients = transients;
  m.from_filters = options.margin == PreparationOptions::kMarginFromFilters;
  m.samples = m.from_filters ? transients.total() : options.margin;
  return m;
}

// The lowest value of the cut-off `field` (the others as given) whose
// filters' transients leave half of `samples`; 0 when none up to a fifth
// of the rate does.
double LowestFittingCutoff(PreparationOptions options,
                           double PreparationOptions::*field,
                           double rate,
                           bool derive,
                           Eigen::Index samples) {
  const Eigen::Index limit = samples / 4;
  auto fits = [&](double cutoff) {
    options.*field = cutoff;
    return EdgeTransientsOf(options, rate, derive, limit).total() <= limit;
  };
  // Up to a fifth of the rate the transient only shortens as the cut-off
  // rises (nearer Nyquist the poles approach the unit circle again).
  double low = options.*field, high = 0.2 * rate;
  if (low >= high) return 0.0;
  if (!fits(high)) return 0.0;
  for (int i = 0; i < 60 && high > low * (1 + 1e-3); ++i) {
    const double middle = std::sqrt(low * high);
    (fits(middle) ? high : low) = middle;
  }
  return high;
}

// Refuses filters whose transients leave less than half of the longest
// segment, naming what each takes and the lowest cut-offs that fit.
[[noreturn]] void RefuseTransients(const PreparationOptions& options,
                                   double rate,
                                   bool derive,
                                   Eigen::Index longest) {
  const EdgeTransients t = EdgeTransientsOf(options, rate, derive, longest);
  std::ostringstream message;
  message << std::setprecision(3)
          << "log: expected filter transients of at most " << longest / 4
          << " samples at each end (a quarter of the longest segment, "
          << longest << " samples at " << rate << " Hz), got " << t.total()
          << " (position filter " << t.position_filter << ", derivative "
          << t.derivative << ", torque or anti-alias filter "
          << t.parallel_filter << ")";
  const char* with_others =
      options.cutoff_hz > 0 && options.torque_cutoff_hz > 0
          ? " with the other as given"
          : "";
  auto lowest = [&](double PreparationOptions::*field, const char* name) {
    if (options.*field == 0) return;
    const double f = LowestFittingCutoff(options, field, rate, derive, longest);
    if (f > 0) {
      // Rounded up to the digits printed, so that the value named fits.
      const double unit =
          std::pow(10.0, std::floor(std::log10(f)) - 2);
      message << "; the lowest " << name << " the log allows"
              << with_others << " is " << std::ceil(f / unit) * unit
              << " Hz";
    } else {
      message << "; no " << name << " is enough" << with_others;
    }
  };
  lowest(&PreparationOptions::cutoff_hz, "--cutoff");
  lowest(&PreparationOptions::torque_cutoff_hz, "--torque-cutoff");
  if (options.decimation > 1) {
    // The anti-alias filter's cut-off falls as the factor grows.
    PreparationOptions fewer = options;
    while (fewer.decimation > 1 &&
           4 * EdgeTransientsOf(fewer, rate, derive, longest / 4).total() >
               longest) {
      --fewer.decimation;
    }
    message << "; the largest --decimate the log allows"
            << (fewer.decimation > 1 ? "" : " (with the filters as given)")
            << " is " << fewer.decimation;
  }
  throw InputError(message.str());
}

PreparedLog PrepareWithMargin(JointLog log,
                              const PreparationOptions& options,
                              const Margin& margin);

}  // namespace

EdgeTransients EdgeTransientsOf(const PreparationOptions& options,
                                double rate_hz,
                                bool derive,
                                Eigen::Index limit) {
  EdgeTransients t;
  if (options.cutoff_hz > 0) {
    IDENT_THROW_UNLESS(options.cutoff_hz < 0.5 * rate_hz,
                       "--cutoff: expected below the Nyquist frequency ",
                       0.5 * rate_hz, " Hz, got ", options.cutoff_hz);
    t.position_filter = ZeroPhaseTransient(
        ButterworthLowPass(options.order, options.cutoff_hz, rate_hz), limit);
  }
  if (derive) {
    // Central differences of central differences: one-sided at the end
    // sample and once more beside it.
    t.derivative = options.method == DerivativeMethod::kCentralDifference
                       ? 2
                       : (options.savitzky_golay_window - 1) / 2;
  }
  const double parallel = ParallelCutoff(options, rate_hz);
  if (parallel > 0 && parallel < 0.5 * rate_hz) {
    t.parallel_filter = ZeroPhaseTransient(
        ButterworthLowPass(options.order, parallel, rate_hz), limit);
  }
  return t;
}

PreparedLog PrepareLog(JointLog log, const PreparationOptions& options) {
  const Eigen::Index N = log.num_samples();
  IDENT_THROW_UNLESS(N >= 3, "log: expected at least 3 samples, got ", N);
  Margin margin;
  if (NeedsUniformGrid(options, log)) {
    const double rate = 1.0 / UniformStep(log.t, "log: sample");
    const bool derive = DerivesRates(options, log);
    margin = MarginOf(options, EdgeTransientsOf(options, rate, derive, N / 4));
    if (4 * margin.transients.total() > N) {
      RefuseTransients(options, rate, derive, N);
    }
  } else {
    margin = MarginOf(options, EdgeTransients{});
  }
  return PrepareWithMargin(std::move(log), options, margin);
}

namespace {

PreparedLog PrepareWithMargin(JointLog log,
                              const PreparationOptions& options,
                              const Margin& margin) {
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
  IDENT_THROW_UNLESS(options.margin >= PreparationOptions::kMarginFromFilters,
                     "--margin: expected a number of samples >= 0, got ",
                     options.margin);
  IDENT_THROW_UNLESS(2 * margin.samples < N,
                     "--margin: expected 0 to ",
                     (N - 1) / 2,
                     " samples, got ",
                     margin.samples);
  IDENT_THROW_UNLESS(options.torque_cutoff_hz >= 0 &&
                         std::isfinite(options.torque_cutoff_hz),
                     "--torque-cutoff: expected a frequency > 0 [Hz] (0: no ",
                     "filter), got ",
                     options.torque_cutoff_hz);
  IDENT_THROW_UNLESS(options.min_speed >= 0,
                     "--min-speed: expected >= 0, ",
                     "got ",
                     options.min_speed);

  PreparedLog out;
  out.sample_period = dt;
  out.margin = margin.samples;
  out.margin_from_filters = margin.from_filters;
  out.transients = margin.transients;
  const double rate = 1.0 / dt;
  const bool derive = DerivesRates(options, log);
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
  const double parallel_cutoff = ParallelCutoff(options, rate);
  if (parallel_cutoff > 0) {
    IDENT_THROW_UNLESS(parallel_cutoff < 0.5 * rate,
                       "--torque-cutoff: expected below the Nyquist frequency ",
                       0.5 * rate,
                       " Hz, got ",
                       parallel_cutoff);
    out.parallel_filter =
        ButterworthLowPass(options.order, parallel_cutoff, rate);
    out.noise_variance_factor =
        NoiseVarianceFactor(out.parallel_filter, options.decimation);
    out.white_noise_gain = WhiteNoiseGain(out.parallel_filter);
  }
  for (Eigen::Index k = margin.samples; k < N - margin.samples;
       k += options.decimation) {
    if (BelowMinSpeed(out.log.qd, k, options.min_speed)) continue;
    out.kept.push_back(k);
  }
  IDENT_THROW_UNLESS(!out.kept.empty(),
                     "log preparation: expected samples to remain after the "
                     "filter margins, --margin, --decimate and --min-speed, "
                     "got none");
  return out;
}

}  // namespace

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

namespace {

// The zero-phase impulse response, long enough for the slowest pole to die
// out (unit DC gain).
Eigen::VectorXd ZeroPhaseImpulseResponse(const LowPassFilter& filter) {
  Eigen::Index length = 1024;
  Eigen::VectorXd h;
  for (;; length *= 2) {
    Eigen::VectorXd impulse = Eigen::VectorXd::Zero(length);
    impulse(length / 2) = 1.0;
    h = ZeroPhaseFilter(filter, impulse);
    const double tail = h.head(length / 8).cwiseAbs().maxCoeff();
    if (tail < 1e-9 * h.cwiseAbs().maxCoeff() || length > (1 << 24)) break;
  }
  return h;
}

}  // namespace

double NoiseVarianceFactor(const std::optional<LowPassFilter>& filter, int k) {
  if (!filter) return 1.0;
  const Eigen::VectorXd h = ZeroPhaseImpulseResponse(*filter);
  auto R = [&h](Eigen::Index lag) {
    const Eigen::Index n = h.size() - lag;
    return n > 0 ? h.head(n).dot(h.tail(n)) : 0.0;
  };
  double sum = R(0);
  for (Eigen::Index m = 1; m * k < h.size(); ++m) sum += 2.0 * R(m * k);
  return sum / R(0);
}

double WhiteNoiseGain(const std::optional<LowPassFilter>& filter) {
  return filter ? ZeroPhaseImpulseResponse(*filter).squaredNorm() : 1.0;
}

Eigen::Index PreparedSegments::num_kept() const {
  Eigen::Index kept = 0;
  for (const PreparedLog& s : segments) {
    kept += static_cast<Eigen::Index>(s.kept.size());
  }
  return kept;
}

Eigen::Index MinimumSegmentSamples(const PreparationOptions& options,
                                   Eigen::Index margin,
                                   const EdgeTransients& transients) {
  // Below 16 samples a filter or a derivative is all ends.
  Eigen::Index minimum = std::max<Eigen::Index>(16, 2 * margin + 1);
  minimum = std::max(minimum, 4 * transients.total());
  if (options.method == DerivativeMethod::kSavitzkyGolay) {
    minimum = std::max<Eigen::Index>(minimum, options.savitzky_golay_window);
  }
  return minimum;
}

const char* DroppedSpanReasonName(DroppedSpan::Reason reason) {
  switch (reason) {
    case DroppedSpan::Reason::kMargin: return "margin";
    case DroppedSpan::Reason::kGap: return "gap";
    case DroppedSpan::Reason::kShortSegment: return "short segment";
    case DroppedSpan::Reason::kReversal: return "reversal";
    case DroppedSpan::Reason::kSlow: return "below min speed";
  }
  return "";
}

namespace {

// The runs of samples k in [begin, end) of t where `dropped(k)`, as spans.
template <typename Predicate>
void AppendRuns(const Eigen::VectorXd& t, Eigen::Index begin, Eigen::Index end,
                DroppedSpan::Reason reason, Predicate dropped,
                std::vector<DroppedSpan>* spans) {
  for (Eigen::Index k = begin; k < end;) {
    if (!dropped(k)) {
      ++k;
      continue;
    }
    const Eigen::Index first = k;
    while (k < end && dropped(k)) ++k;
    spans->push_back({reason, t(first), t(k - 1), k - first});
  }
}

}  // namespace

PreparedSegments PrepareSegments(JointLog log,
                                 const PreparationOptions& options) {
  const bool uniform_grid = NeedsUniformGrid(options, log);
  const bool derive = DerivesRates(options, log);
  ResamplingOptions resampling = options.resampling;
  resampling.keep_clock = !uniform_grid;
  UniformSegments uniform = ResampleUniformly(std::move(log), resampling);
  PreparedSegments out;
  out.clock = uniform.clock;
  Eigen::Index longest = 0;
  for (const JointLog& segment : uniform.segments) {
    longest = std::max(longest, segment.num_samples());
  }
  // One grid for every segment, so one set of transients.
  const double rate = 1.0 / uniform.clock.sample_period;
  const Margin margin = MarginOf(
      options,
      uniform_grid ? EdgeTransientsOf(options, rate, derive, longest / 4)
                   : EdgeTransients{});
  out.margin = margin.samples;
  out.margin_from_filters = margin.from_filters;
  out.transients = margin.transients;
  const Eigen::Index minimum =
      MinimumSegmentSamples(options, margin.samples, margin.transients);
  out.t_first = uniform.segments.front().t(0);
  out.t_last = uniform.segments.back().t(uniform.segments.back().num_samples() - 1);
  std::vector<DroppedSpan>& spans = out.dropped_spans;
  double previous_end = 0.0;  // the last sample's time of the segment before
  for (size_t i = 0; i < uniform.segments.size(); ++i) {
    JointLog& segment = uniform.segments[i];
    const Eigen::Index N = segment.num_samples();
    if (i > 0) {
      spans.push_back(
          {DroppedSpan::Reason::kGap, previous_end, segment.t(0), 0});
    }
    previous_end = segment.t(N - 1);
    if (N < minimum) {
      ++out.dropped_segments;
      out.dropped_samples += N;
      spans.push_back({DroppedSpan::Reason::kShortSegment, segment.t(0),
                       segment.t(N - 1), N});
      continue;
    }
    PreparedLog prepared =
        PrepareWithMargin(std::move(segment), options, margin);
    const Eigen::VectorXd& t = prepared.log.t;
    const Eigen::Index m = std::min(margin.samples, N / 2);
    if (m > 0) {
      spans.push_back({DroppedSpan::Reason::kMargin, t(0), t(m - 1), m});
    }
    if (options.min_speed > 0) {
      AppendRuns(t, m, N - m, DroppedSpan::Reason::kSlow,
                 [&](Eigen::Index k) {
                   return BelowMinSpeed(prepared.log.qd, k, options.min_speed);
                 },
                 &spans);
    }
    if (!uniform.across_reversal.empty()) {
      const std::vector<bool>& reversal = uniform.across_reversal[i];
      AppendRuns(t, m, N - m, DroppedSpan::Reason::kReversal,
                 [&](Eigen::Index k) { return bool(reversal[k]); }, &spans);
    }
    if (m > 0) {
      spans.push_back({DroppedSpan::Reason::kMargin, t(N - m), t(N - 1), m});
    }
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
  const Eigen::Index without_transients =
      MinimumSegmentSamples(options, margin.samples, EdgeTransients{});
  if (out.segments.empty() && longest >= without_transients) {
    RefuseTransients(options, rate, derive, longest);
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
                     " samples (the minimum grows with --margin, "
                     "--savitzky-golay and the filters' transients)");
  return out;
}

}  // namespace ident
