#include "ident/support/internal/all_finite.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace ident {
namespace internal {
namespace {

// Every length around the vector widths, every position (in the vectors
// and in the tail), each kind of non-finite value, and the largest finite
// values, which must not count as overflow.
TEST(AllFinite, FindsANonFiniteValueAnywhereAndOnlyThen) {
  const double kNonFinite[] = {std::numeric_limits<double>::infinity(),
                               -std::numeric_limits<double>::infinity(),
                               std::numeric_limits<double>::quiet_NaN()};
  for (int count = 0; count <= 40; ++count) {
    std::vector<double> v(count + 1);
    for (int i = 0; i < count; ++i) {
      v[i] = i % 3 == 0 ? std::numeric_limits<double>::max()
                        : (i % 3 == 1 ? -1e-300 : 0.5 * i);
    }
    // The value after the end is never read.
    v[count] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(AllFinite(v.data(), count)) << count;
    for (int at = 0; at < count; ++at) {
      for (const double bad : kNonFinite) {
        const double kept = v[at];
        v[at] = bad;
        EXPECT_FALSE(AllFinite(v.data(), count)) << count << " " << at;
        v[at] = kept;
      }
    }
  }
}

TEST(AllFinite, UnalignedValues) {
  // Room for the last window read: from 21 + 3, 16 values.
  std::vector<double> v(40, 1.0);
  v[20] = std::numeric_limits<double>::infinity();
  for (int offset = 0; offset < 4; ++offset) {
    EXPECT_FALSE(AllFinite(v.data() + offset, 30));
    EXPECT_TRUE(AllFinite(v.data() + 21 + offset, 16));
  }
}

}  // namespace
}  // namespace internal
}  // namespace ident
