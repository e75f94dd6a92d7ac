#pragma once

#include <cstddef>

namespace ident {
namespace internal {

/// Whether all `count` values from `values` are finite. It runs at the rate
/// of wide vector adds in independent lanes. Eigen's allFinite() tests one
/// value at a time, and a sum of v * 0 in one vector runs at the latency
/// of its adds.
/// This check runs on every regressor of a log (7 x 98 values a Panda sample).
bool AllFinite(const double* values, std::ptrdiff_t count);

}  // namespace internal
}  // namespace ident
