#include "ident/logs/signal_processing.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <complex>

#include "ident/support/error.h"
#include "ident/support/internal/huge_pages.h"

namespace ident {

LowPassFilter ButterworthLowPass(int order,
                                 double cutoff_hz,
                                 double sample_rate_hz,
                                 bool zero_phase) {
  IDENT_THROW_UNLESS(order >= 1 && order <= 16,
                     "low-pass order: expected 1 to 16, got ",
                     order);
  IDENT_THROW_UNLESS(sample_rate_hz > 0 && std::isfinite(sample_rate_hz),
                     "sample rate: expected a positive number, got ",
                     sample_rate_hz);
  IDENT_THROW_UNLESS(cutoff_hz > 0 && cutoff_hz < 0.5 * sample_rate_hz,
                     "low-pass cut-off: expected between 0 and the Nyquist ",
                     "frequency ",
                     0.5 * sample_rate_hz,
                     " Hz, got ",
                     cutoff_hz);
  // Prewarped analog cut-off. Forward-backward squares the magnitude, so
  // each pass is designed for |H|^2 = 1/sqrt(2) at the cut-off:
  // (tan(wc/2) / tan(wc'/2))^(2N) = sqrt(2) - 1.
  double warped = std::tan(M_PI * cutoff_hz / sample_rate_hz);
  if (zero_phase) {
    warped /= std::pow(std::sqrt(2.0) - 1.0, 1.0 / (2.0 * order));
  }
  const double K = 2.0 * sample_rate_hz;
  const double wc = K * warped;
  LowPassFilter filter;
  for (int k = 0; k < order / 2; ++k) {
    // Conjugate pole pair of the analog prototype, scaled by wc.
    const double angle = M_PI * (2.0 * k + order + 1) / (2.0 * order);
    const double re = wc * std::cos(angle);  // < 0
    const double mag2 = wc * wc;
    const double a0 = K * K - 2.0 * re * K + mag2;
    BiquadSection s;
    s.b0 = mag2 / a0;
    s.b1 = 2.0 * mag2 / a0;
    s.b2 = mag2 / a0;
    s.a1 = (2.0 * mag2 - 2.0 * K * K) / a0;
    s.a2 = (K * K + 2.0 * re * K + mag2) / a0;
    filter.sections.push_back(s);
  }
  if (order % 2 == 1) {
    const double a0 = K + wc;
    BiquadSection s;
    s.b0 = wc / a0;
    s.b1 = wc / a0;
    s.a1 = (wc - K) / a0;
    filter.sections.push_back(s);
  }
  return filter;
}

namespace {

// One causal pass of the cascade over x, in place, starting from the steady
// state of a constant input x(0) (every section has unit DC gain).
void CausalPass(const LowPassFilter& filter, Eigen::VectorXd* x) {
  for (const BiquadSection& s : filter.sections) {
    const double u0 = (*x)(0);
    // Transposed direct form II; steady state for constant input u (y = u).
    double z2 = (s.b2 - s.a2) * u0;
    double z1 = (s.b1 - s.a1) * u0 + z2;
    for (Eigen::Index k = 0; k < x->size(); ++k) {
      const double u = (*x)(k);
      const double y = s.b0 * u + z1;
      z1 = s.b1 * u - s.a1 * y + z2;
      z2 = s.b2 * u - s.a2 * y;
      (*x)(k) = y;
    }
  }
}

}  // namespace

Eigen::Index ZeroPhaseSettling(const LowPassFilter& filter) {
  // The slowest pole (radius r) forgets its start by 1e-9 after
  // log(1e-9) / log(r) samples; 64 when every pole is at the origin. A
  // pole on the unit circle (a cut-off so low that 1 - r rounds to 0)
  // never forgets: the longest settling there is.
  double slowest = 0.0;
  for (const BiquadSection& s : filter.sections) {
    const double r = s.a2 != 0.0 ? std::sqrt(std::abs(s.a2)) : std::abs(s.a1);
    slowest = std::max(slowest, r);
  }
  constexpr Eigen::Index kNever = static_cast<Eigen::Index>(1e15);
  if (!(slowest < 1.0)) return kNever;
  if (!(slowest > 0.0)) return 64;
  const double settle = std::ceil(std::log(1e-9) / std::log(slowest));
  return settle < 1e15 ? static_cast<Eigen::Index>(settle) : kNever;
}

Eigen::Index ZeroPhasePadding(const LowPassFilter& filter,
                              Eigen::Index length) {
  IDENT_DEMAND(length >= 1);
  // Odd reflection about the end points keeps value and slope continuous;
  // it is made long enough for the slowest pole to forget the start, so a
  // ramp passes unchanged up to the ends.
  return std::min<Eigen::Index>(
      length - 1, std::max<Eigen::Index>(ZeroPhaseSettling(filter), 16));
}

Eigen::Index ZeroPhaseTransient(const LowPassFilter& filter,
                                Eigen::Index limit) {
  IDENT_DEMAND(limit >= 0);
  // The 1e-3 tail is reached near a third of the 1e-9 settling: a filter
  // settling after more than 12 limits has a transient beyond the limit,
  // and is not worth an impulse response.
  const Eigen::Index settle = ZeroPhaseSettling(filter);
  if (settle > 12 * std::max<Eigen::Index>(limit, 1)) return limit + 1;
  const Eigen::Index half = std::max<Eigen::Index>(settle, 16);
  Eigen::VectorXd impulse = Eigen::VectorXd::Zero(2 * half + 1);
  impulse(half) = 1.0;
  const Eigen::VectorXd h = ZeroPhaseFilter(filter, impulse).cwiseAbs();
  // Tail mass beyond lag k, on both sides, against the whole.
  const double total = h.sum();
  double tail = 0.0;
  for (Eigen::Index k = half; k >= 1; --k) {
    tail += h(half - k) + h(half + k);
    if (tail > 1e-3 * total) return std::min(k, limit + 1);
  }
  return 0;
}

ZeroPhaseSignalFilter::ZeroPhaseSignalFilter(const LowPassFilter& filter,
                                             Eigen::Index length)
    : filter_(filter), n_(length), pad_(ZeroPhasePadding(filter, length)) {
  work_ = UntouchedMatrix<Eigen::VectorXd>(n_ + 2 * pad_, 1);
}

Eigen::VectorBlock<const Eigen::VectorXd> ZeroPhaseSignalFilter::Filter(
    const Signal& x) {
  IDENT_DEMAND(x.size() == n_);
  for (Eigen::Index k = 0; k < pad_; ++k) {
    work_(k) = 2.0 * x(0) - x(pad_ - k);
    work_(pad_ + n_ + k) = 2.0 * x(n_ - 1) - x(n_ - 2 - k);
  }
  work_.segment(pad_, n_) = x;
  CausalPass(filter_, &work_);
  work_.reverseInPlace();
  CausalPass(filter_, &work_);
  work_.reverseInPlace();
  return static_cast<const Eigen::VectorXd&>(work_).segment(pad_, n_);
}

Eigen::MatrixXd ZeroPhaseFilter(const LowPassFilter& filter,
                                const Eigen::Ref<const Eigen::MatrixXd>& x) {
  Eigen::MatrixXd out = UntouchedMatrix<Eigen::MatrixXd>(x.rows(), x.cols());
  if (x.rows() == 0) return out;
  ZeroPhaseSignalFilter signal_filter(filter, x.rows());
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    out.col(c) = signal_filter.Filter(x.col(c));
  }
  return out;
}

Eigen::MatrixXd CentralDifference(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                  double dt) {
  const Eigen::Index n = x.rows();
  IDENT_THROW_UNLESS(
      n >= 3, "differentiation: expected at least 3 samples, ", "got ", n);
  IDENT_THROW_UNLESS(
      dt > 0, "differentiation: expected a positive step, got ", dt);
  Eigen::MatrixXd d = UntouchedMatrix<Eigen::MatrixXd>(n, x.cols());
  d.middleRows(1, n - 2) =
      (x.bottomRows(n - 2) - x.topRows(n - 2)) / (2.0 * dt);
  d.row(0) = (-3.0 * x.row(0) + 4.0 * x.row(1) - x.row(2)) / (2.0 * dt);
  d.row(n - 1) =
      (3.0 * x.row(n - 1) - 4.0 * x.row(n - 2) + x.row(n - 3)) / (2.0 * dt);
  return d;
}

Eigen::MatrixXd SavitzkyGolay(const Eigen::Ref<const Eigen::MatrixXd>& x,
                              double dt,
                              int window,
                              int degree,
                              int derivative) {
  const Eigen::Index n = x.rows();
  IDENT_THROW_UNLESS(window % 2 == 1 && window > degree && window <= n,
                     "--savitzky-golay: expected an odd window larger than the ",
                     "degree ",
                     degree,
                     " and at most the ",
                     n,
                     " samples of the segment, got ",
                     window);
  IDENT_THROW_UNLESS(derivative >= 0 && derivative <= 2 && derivative <= degree,
                     "--savitzky-golay: expected derivative 0, 1 or 2 (at most "
                     "the degree), got ",
                     derivative);
  const int half = window / 2;
  // Least-squares fit over offsets 0..window-1; row e of the pseudo-inverse
  // gives the polynomial coefficient e.
  Eigen::MatrixXd A(window, degree + 1);
  for (int j = 0; j < window; ++j) {
    for (int e = 0; e <= degree; ++e) A(j, e) = std::pow(j - half, e);
  }
  const Eigen::MatrixXd fit =
      A.colPivHouseholderQr().solve(Eigen::MatrixXd::Identity(window, window));
  // Weights for the d-th derivative at offset t from the window centre:
  // sum_e c_e e (e-1).. t^(e-d).
  auto weights = [&](int t) {
    Eigen::RowVectorXd w = Eigen::RowVectorXd::Zero(window);
    for (int e = derivative; e <= degree; ++e) {
      double factor = 1.0;
      for (int f = 0; f < derivative; ++f) factor *= e - f;
      w += factor * std::pow(t, e - derivative) * fit.row(e);
    }
    return Eigen::RowVectorXd(w / std::pow(dt, derivative));
  };
  const Eigen::RowVectorXd centre = weights(0);
  Eigen::MatrixXd out = UntouchedMatrix<Eigen::MatrixXd>(n, x.cols());
  for (Eigen::Index k = half; k < n - half; ++k) {
    out.row(k) = centre * x.middleRows(k - half, window);
  }
  for (int k = 0; k < half && k < n; ++k) {
    out.row(k) = weights(k - half) * x.topRows(window);
    out.row(n - 1 - k) = weights(half - k) * x.bottomRows(window);
  }
  return out;
}

Eigen::MatrixXd KeepEvery(const Eigen::Ref<const Eigen::MatrixXd>& x,
                          int factor) {
  IDENT_THROW_UNLESS(
      factor >= 1, "decimation: expected a factor >= 1, got ", factor);
  const Eigen::Index rows = (x.rows() + factor - 1) / factor;
  Eigen::MatrixXd out(rows, x.cols());
  for (Eigen::Index k = 0; k < rows; ++k) out.row(k) = x.row(k * factor);
  return out;
}

}  // namespace ident
