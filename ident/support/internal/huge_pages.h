#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

namespace ident {

/// Asks the kernel to back the 2 MB-aligned part of [data, data + bytes)
/// with huge pages (Linux transparent huge pages in "madvise" mode, as
/// Debian ships it). Called on a large array before anything is written
/// into it, it turns 512 first-touch page faults (11-15 us each on the
/// virtual machines we measure on) into one. Does nothing for arrays under
/// 4 MB, or where the system has no such advice.
void AdviseHugePages(void* data, std::size_t bytes);

/// A rows x cols matrix, not initialised, its memory so advised: for the
/// arrays as long as a log.
template <typename Matrix>
Matrix UntouchedMatrix(Eigen::Index rows, Eigen::Index cols) {
  Matrix m(rows, cols);
  AdviseHugePages(m.data(), sizeof(typename Matrix::Scalar) *
                                static_cast<std::size_t>(m.size()));
  return m;
}

namespace internal {

/// The whole 2 MB pages inside [begin, begin + bytes), as [first, last);
/// empty (first == last) under 4 MB.
struct HugePageSpan {
  std::uintptr_t first = 0, last = 0;
};
HugePageSpan HugePagesWithin(std::uintptr_t begin, std::size_t bytes);

}  // namespace internal
}  // namespace ident
