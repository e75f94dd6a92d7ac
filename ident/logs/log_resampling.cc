#include "ident/logs/log_resampling.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "ident/support/error.h"
#include "ident/support/internal/huge_pages.h"

namespace ident {
namespace {

// Relative spread of the steps below which a clock counts as uniform.
constexpr double kUniformTolerance = 1e-6;

// Slopes of each column of y at the samples of the uneven grid t: the
// derivative of the parabola through each sample and its two neighbours,
// one-sided at the ends.
Eigen::MatrixXd ThreePointSlopes(const Eigen::Ref<const Eigen::VectorXd>& t,
                                 const Eigen::Ref<const Eigen::MatrixXd>& y) {
  const Eigen::Index N = t.size();
  Eigen::MatrixXd m(N, y.cols());
  m.row(0) = (y.row(1) - y.row(0)) / (t(1) - t(0));
  m.row(N - 1) = (y.row(N - 1) - y.row(N - 2)) / (t(N - 1) - t(N - 2));
  for (Eigen::Index k = 1; k + 1 < N; ++k) {
    const double h0 = t(k) - t(k - 1), h1 = t(k + 1) - t(k);
    m.row(k) = (h0 * h0 * (y.row(k + 1) - y.row(k)) +
                h1 * h1 * (y.row(k) - y.row(k - 1))) /
               (h0 * h1 * (h0 + h1));
  }
  return m;
}

// Samples [first, last] of a log on the grid t(first) + j h.
JointLog ResamplePiece(const JointLog& log,
                       Eigen::Index first,
                       Eigen::Index last,
                       double h,
                       std::vector<bool>* across_reversal,
                       double* noise_variance_factor) {
  const Eigen::Index count = last - first + 1;
  const auto t = log.t.segment(first, count);
  const int n = static_cast<int>(log.q.cols());
  // The piece's rows where they are: at 1M samples each copy would be
  // 56 MB of fresh memory per column block.
  using Rows = Eigen::Ref<const Eigen::MatrixXd>;
  auto piece = [&](const Eigen::MatrixXd& x) -> Rows {
    return x.middleRows(x.size() ? first : 0, x.size() ? count : 0);
  };
  const Rows q = piece(log.q), qd = piece(log.qd), qdd = piece(log.qdd),
             tau = piece(log.tau);
  // Hermite slopes: the logged derivative, else three-point ones.
  const Eigen::MatrixXd q_three_point =
      log.has_velocity ? Eigen::MatrixXd() : ThreePointSlopes(t, q);
  const Eigen::MatrixXd qd_three_point =
      log.has_velocity && !log.has_acceleration ? ThreePointSlopes(t, qd)
                                                : Eigen::MatrixXd();
  const Rows q_slope = log.has_velocity ? qd : Rows(q_three_point);
  const Rows qd_slope = !log.has_velocity    ? Rows(qd_three_point)
                        : log.has_acceleration ? qdd
                                               : Rows(qd_three_point);
  const double span = t(count - 1) - t(0);
  const Eigen::Index J = static_cast<Eigen::Index>(
                             std::floor(span / h * (1.0 + 1e-12) + 1e-9)) +
                         1;
  JointLog out;
  out.has_velocity = log.has_velocity;
  out.has_acceleration = log.has_acceleration;
  out.has_torque = log.has_torque;
  out.t = UntouchedMatrix<Eigen::VectorXd>(J, 1);
  out.q = UntouchedMatrix<Eigen::MatrixXd>(J, n);
  out.qd = UntouchedMatrix<Eigen::MatrixXd>(log.has_velocity ? J : 0, n);
  out.qdd = UntouchedMatrix<Eigen::MatrixXd>(log.has_acceleration ? J : 0, n);
  out.tau = UntouchedMatrix<Eigen::MatrixXd>(log.has_torque ? J : 0, n);
  across_reversal->assign(J, false);
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(count);  // w_k
  double pointwise = 0.0;                                  // sum a^2 + b^2
  Eigen::Index k = 0;  // interval [t(k), t(k+1)] holding the grid point
  for (Eigen::Index j = 0; j < J; ++j) {
    const double x = std::min(t(0) + static_cast<double>(j) * h, t(count - 1));
    while (k + 2 < count && t(k + 1) < x) ++k;
    const double step = t(k + 1) - t(k);
    const double s = std::clamp((x - t(k)) / step, 0.0, 1.0);
    // Cubic Hermite basis.
    const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s),
                 h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
    auto hermite = [&](const Rows& y, const Rows& m) {
      return (h00 * y.row(k) + h10 * step * m.row(k) + h01 * y.row(k + 1) +
              h11 * step * m.row(k + 1))
          .eval();
    };
    auto linear = [&](const Rows& y) {
      return ((1 - s) * y.row(k) + s * y.row(k + 1)).eval();
    };
    weight(k) += 1 - s;
    weight(k + 1) += s;
    pointwise += (1 - s) * (1 - s) + s * s;
    (*across_reversal)[j] =
        s > 0 && s < 1 &&
        (q_slope.row(k).array() * q_slope.row(k + 1).array() < 0).any();
    out.t(j) = t(0) + static_cast<double>(j) * h;
    out.q.row(j) = hermite(q, q_slope);
    if (log.has_velocity) out.qd.row(j) = hermite(qd, qd_slope);
    if (log.has_acceleration) out.qdd.row(j) = linear(qdd);
    if (log.has_torque) out.tau.row(j) = linear(tau);
  }
  *noise_variance_factor = weight.squaredNorm() / pointwise;
  return out;
}

// Samples [first, last] of a log as they are.
JointLog Piece(const JointLog& log, Eigen::Index first, Eigen::Index last) {
  const Eigen::Index count = last - first + 1;
  JointLog out;
  out.has_velocity = log.has_velocity;
  out.has_acceleration = log.has_acceleration;
  out.has_torque = log.has_torque;
  out.t = log.t.segment(first, count);
  out.q = log.q.middleRows(first, count);
  if (log.qd.size()) out.qd = log.qd.middleRows(first, count);
  if (log.qdd.size()) out.qdd = log.qdd.middleRows(first, count);
  if (log.tau.size()) out.tau = log.tau.middleRows(first, count);
  return out;
}

}  // namespace

double UniformStep(const Eigen::Ref<const Eigen::VectorXd>& t,
                   const char* where) {
  const Eigen::Index N = t.size();
  IDENT_DEMAND(N >= 2);
  const double dt = (t(N - 1) - t(0)) / static_cast<double>(N - 1);
  for (Eigen::Index k = 1; k < N; ++k) {
    const double step = t(k) - t(k - 1);
    IDENT_THROW_UNLESS(std::abs(step - dt) <= kUniformTolerance * dt,
                       where,
                       " ",
                       k + 1,
                       ": expected a uniform time step of ",
                       dt,
                       " s, got ",
                       step,
                       " s");
  }
  return dt;
}

double MedianStep(const Eigen::Ref<const Eigen::VectorXd>& t) {
  IDENT_DEMAND(t.size() >= 2);
  std::vector<double> steps(t.size() - 1);
  for (Eigen::Index k = 0; k + 1 < t.size(); ++k) steps[k] = t(k + 1) - t(k);
  const size_t mid = steps.size() / 2;
  std::nth_element(steps.begin(), steps.begin() + mid, steps.end());
  double median = steps[mid];
  if (steps.size() % 2 == 0) {
    median = 0.5 * (median +
                    *std::max_element(steps.begin(), steps.begin() + mid));
  }
  return median;
}

// The most memory resampling may take (q, qd, qdd, tau and t per sample).
constexpr double kMaxResampledBytes = 8e9;

UniformSegments ResampleUniformly(JointLog log,
                                  const ResamplingOptions& options) {
  const Eigen::Index N = log.num_samples();
  IDENT_THROW_UNLESS(N >= 3, "log: expected at least 3 samples, got ", N);
  IDENT_THROW_UNLESS(std::isfinite(options.rate_hz) && options.rate_hz >= 0,
                     "--resample-rate: expected a frequency > 0 [Hz] (0: the ",
                     "median step), got ",
                     options.rate_hz);
  IDENT_THROW_UNLESS(options.max_gap_steps > 1 &&
                         std::isfinite(options.max_gap_steps),
                     "--max-gap: expected a finite number of median steps ",
                     "> 1, got ",
                     options.max_gap_steps);
  for (Eigen::Index k = 1; k < N; ++k) {
    IDENT_THROW_UNLESS(log.t(k) > log.t(k - 1),
                       "log: sample ",
                       k + 1,
                       ": expected time to increase, got ",
                       log.t(k),
                       " after ",
                       log.t(k - 1));
  }
  UniformSegments out;
  ClockSummary& clock = out.clock;
  clock.median_step = MedianStep(log.t);
  const double gap = options.max_gap_steps * clock.median_step;
  bool uniform = true;
  std::vector<Eigen::Index> starts = {0};
  const Eigen::Index per_bin = (N - 1 + kClockProfileBins - 1) / kClockProfileBins;
  for (Eigen::Index k = 1; k < N; ++k) {
    const double step = log.t(k) - log.t(k - 1);
    clock.largest_step = std::max(clock.largest_step, step);
    if ((k - 1) % per_bin == 0) {
      clock.profile_t.push_back(log.t(k - 1));
      clock.profile_step.push_back(step);
    } else {
      clock.profile_step.back() = std::max(clock.profile_step.back(), step);
    }
    if (step > gap) {
      ++clock.gaps;
      starts.push_back(k);
      continue;
    }
    uniform &= std::abs(step - clock.median_step) <=
               kUniformTolerance * clock.median_step;
  }
  starts.push_back(N);
  if (options.keep_clock && (!uniform || starts.size() > 2)) {
    clock.sample_period = clock.median_step;
    out.segments.push_back(std::move(log));
    out.noise_variance_factor.push_back(1.0);
    return out;
  }
  const double h =
      options.rate_hz > 0 ? 1.0 / options.rate_hz : clock.median_step;
  clock.resampled = !uniform || std::abs(h - clock.median_step) >
                                    kUniformTolerance * clock.median_step;
  clock.sample_period = h;
  if (clock.resampled) {
    // The samples the new clock makes, counted before any is made: a rate
    // far above the log's would fill the memory, one far below it leaves
    // no segment.
    double samples = 0.0, longest = 0.0;
    for (size_t p = 0; p + 1 < starts.size(); ++p) {
      const double span = log.t(starts[p + 1] - 1) - log.t(starts[p]);
      longest = std::max(longest, std::floor(span / h) + 1);
      samples += std::floor(span / h) + 1;
    }
    const double bytes = samples * (4.0 * log.q.cols() + 1) * sizeof(double);
    IDENT_THROW_UNLESS(bytes <= kMaxResampledBytes,
                       "--resample-rate: expected at most ",
                       kMaxResampledBytes / 1e9, " GB of resampled samples, ",
                       "got ", 1.0 / h, " Hz: ", samples, " samples, ",
                       bytes / 1e9, " GB");
    IDENT_THROW_UNLESS(longest >= 3,
                       "--resample-rate: expected a rate that leaves a "
                       "segment of at least 3 samples, got ", 1.0 / h,
                       " Hz: at most ", longest, " samples");
  }
  if (!clock.resampled && starts.size() == 2) {
    // Exactly as logged: the mean step (equal to the median to 1e-6).
    clock.sample_period =
        (log.t(N - 1) - log.t(0)) / static_cast<double>(N - 1);
    out.segments.push_back(std::move(log));
    out.noise_variance_factor.push_back(1.0);
    return out;
  }
  for (size_t p = 0; p + 1 < starts.size(); ++p) {
    const Eigen::Index first = starts[p], last = starts[p + 1] - 1;
    if (last - first + 1 < 2) continue;  // a lone sample between two gaps
    if (clock.resampled) {
      out.across_reversal.emplace_back();
      out.noise_variance_factor.emplace_back();
      out.segments.push_back(ResamplePiece(log,
                                           first,
                                           last,
                                           h,
                                           &out.across_reversal.back(),
                                           &out.noise_variance_factor.back()));
    } else {
      out.segments.push_back(Piece(log, first, last));
      out.noise_variance_factor.push_back(1.0);
    }
  }
  return out;
}

}  // namespace ident
