#pragma once

#include <Eigen/Core>
#include <vector>

namespace ident {

/// One second-order section y = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 +
/// a2 z^-2) x (a first-order one has b2 = a2 = 0).
struct BiquadSection {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
};

/// A digital low-pass as cascaded sections (numerically safer than one
/// high-order polynomial).
struct LowPassFilter {
  std::vector<BiquadSection> sections;
};

/// Butterworth low-pass of the given order by the bilinear transform with
/// the cut-off prewarped. With zero_phase = true the design is for the
/// forward-backward use of ZeroPhaseFilter: the combined response, not each
/// pass, has gain 1/sqrt(2) at cutoff_hz.
/// @throws InputError unless 1 <= order <= 16 and 0 < cutoff < fs/2.
LowPassFilter ButterworthLowPass(int order,
                                 double cutoff_hz,
                                 double sample_rate_hz,
                                 bool zero_phase = true);

/// Filters each column forward and then backward (no phase lag), with the
/// ends padded by odd reflection and each pass started in the steady state
/// of its first input, so that the ends carry no start-up transient.
Eigen::MatrixXd ZeroPhaseFilter(const LowPassFilter& filter,
                                const Eigen::Ref<const Eigen::MatrixXd>& x);

/// The samples ZeroPhaseFilter pads each end of a signal of `length`
/// samples with (odd reflections): ZeroPhaseSettling, at least 16, at most
/// length - 1.
Eigen::Index ZeroPhasePadding(const LowPassFilter& filter,
                              Eigen::Index length);

/// Samples after which the slowest pole of `filter` has forgotten its
/// start by 1e-9 (from the poles alone, no signal is filtered).
Eigen::Index ZeroPhaseSettling(const LowPassFilter& filter);

/// Samples at each end of a signal that ZeroPhaseFilter's end padding
/// reaches: the lag beyond which the zero-phase impulse response holds less
/// than 1e-3 of its absolute sum (the odd reflection is exact to first
/// order only, so the filtered curvature near the ends carries the padding's
/// error over this many samples). limit + 1 when longer than `limit`,
/// found without filtering anything longer than 24 limits.
Eigen::Index ZeroPhaseTransient(const LowPassFilter& filter,
                                Eigen::Index limit);

/// ZeroPhaseFilter one signal at a time, for signals too many or too long
/// to hold twice (the columns of a full-rate regressor): the padded work
/// vector is kept from call to call. Gives ZeroPhaseFilter's values, to the
/// bit.
class ZeroPhaseSignalFilter {
 public:
  /// For signals of `length` samples (at least 1).
  ZeroPhaseSignalFilter(const LowPassFilter& filter, Eigen::Index length);

  /// The filtered signal, valid until the next call.
  using Signal = Eigen::Ref<const Eigen::VectorXd, 0, Eigen::InnerStride<>>;
  Eigen::VectorBlock<const Eigen::VectorXd> Filter(const Signal& x);

 private:
  const LowPassFilter& filter_;
  Eigen::Index n_, pad_;
  Eigen::VectorXd work_;
};

/// First derivative of each column by central differences (second order;
/// one-sided second-order differences at the ends). Uniform step dt.
Eigen::MatrixXd CentralDifference(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                  double dt);

/// The d-th derivative (d = 0, 1, 2) of each column by a Savitzky-Golay
/// filter: least-squares polynomial of degree `degree` over `window` samples
/// (odd), evaluated at each sample (shifted windows at the ends).
/// @throws InputError unless window is odd, > degree, and <= rows.
Eigen::MatrixXd SavitzkyGolay(const Eigen::Ref<const Eigen::MatrixXd>& x,
                              double dt,
                              int window,
                              int degree,
                              int derivative);

/// The rows kept by decimation by `factor` (every factor-th from the first).
Eigen::MatrixXd KeepEvery(const Eigen::Ref<const Eigen::MatrixXd>& x,
                          int factor);

}  // namespace ident
