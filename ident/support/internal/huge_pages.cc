#include "ident/support/internal/huge_pages.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace ident {
namespace internal {

HugePageSpan HugePagesWithin(std::uintptr_t begin, std::size_t bytes) {
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  if (bytes < 2 * kHuge) return {};
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t last = (begin + bytes) & ~(kHuge - 1);
  return last > first ? HugePageSpan{first, last} : HugePageSpan{};
}

}  // namespace internal

void AdviseHugePages(void* data, std::size_t bytes) {
  const internal::HugePageSpan span =
      internal::HugePagesWithin(reinterpret_cast<std::uintptr_t>(data), bytes);
  if (span.first == span.last) return;
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  // Advice only: where it is refused the pages stay small.
  madvise(reinterpret_cast<void*>(span.first), span.last - span.first,
          MADV_HUGEPAGE);
#endif
}

}  // namespace ident
