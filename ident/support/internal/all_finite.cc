#include "ident/support/internal/all_finite.h"

#include "ident/support/internal/avx2_clone.h"
#include "ident/support/internal/quad.h"

namespace ident {
namespace internal {

using quad::Load;
using quad::Quad;

IDENT_ALSO_FOR_AVX2
bool AllFinite(const double* values, std::ptrdiff_t count) {
  // v - v is 0 for a finite v and NaN for an infinite or NaN one; once a
  // NaN is in a lane, the lane stays NaN. Four lanes of vectors, so that
  // the adds do not wait for each other.
  Quad a = {0, 0, 0, 0}, b = a, c = a, d = a;
  std::ptrdiff_t i = 0;
  for (; i + 16 <= count; i += 16) {
    const Quad v0 = Load(values + i), v1 = Load(values + i + 4),
               v2 = Load(values + i + 8), v3 = Load(values + i + 12);
    a += v0 - v0;
    b += v1 - v1;
    c += v2 - v2;
    d += v3 - v3;
  }
  const Quad all = (a + b) + (c + d);
  double rest = (all[0] + all[1]) + (all[2] + all[3]);
  for (; i < count; ++i) rest += values[i] - values[i];
  return rest == 0.0;
}

}  // namespace internal
}  // namespace ident
