#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "ident/logs/signal_processing.h"

namespace ident {

/// Writes samples [first, first + count) of every signal into `out`,
/// sample-major: sample first + k's `width` values from out + k * stride
/// on. `thread` (0 or 1) says which of the two threads calls, for callers
/// with scratch memory per thread.
using ComputeSamples =
    std::function<void(Eigen::Index first,
                       Eigen::Index count,
                       double* out,
                       Eigen::Index stride,
                       int thread)>;

using RowMajorMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// ZeroPhaseFilter of `width` signals of `length` samples that are
/// computed, not stored (the columns of a full-rate regressor), returning
/// their filtered values at the samples `kept` (increasing) only, a row
/// each.
///
/// The forward pass runs once over the whole length keeping only the
/// filter's state every `chunk` samples; the backward pass then goes over
/// the chunks from the last, computing each one's samples again and its
/// forward pass from the kept state. So each sample is computed twice, and
/// memory holds (pad + chunk + length / chunk) * width values instead of
/// twice length * width (7 GB for a 7-joint regressor at 1M samples). The
/// samples are computed on two threads, one of which also filters the
/// chunk computed before. Gives ZeroPhaseFilter's values, to the bit.
RowMajorMatrix ZeroPhaseFilterComputed(const LowPassFilter& filter,
                                       Eigen::Index length,
                                       Eigen::Index width,
                                       const ComputeSamples& compute,
                                       const std::vector<Eigen::Index>& kept,
                                       Eigen::Index chunk = 2048);

}  // namespace ident
