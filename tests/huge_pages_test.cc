#include "ident/support/internal/huge_pages.h"

#include <gtest/gtest.h>

namespace ident {
namespace {

constexpr std::uintptr_t kMB = std::uintptr_t{1} << 20;

TEST(HugePages, AdviseOnlyTheWholeAlignedPagesInside) {
  using internal::HugePagesWithin;
  // Under two huge pages: nothing.
  EXPECT_EQ(HugePagesWithin(64 * kMB, 4 * kMB - 1).first,
            HugePagesWithin(64 * kMB, 4 * kMB - 1).last);
  // Aligned at both ends: all of it.
  EXPECT_EQ(HugePagesWithin(64 * kMB, 8 * kMB).first, 64 * kMB);
  EXPECT_EQ(HugePagesWithin(64 * kMB, 8 * kMB).last, 72 * kMB);
  // Unaligned (malloc's header): the aligned interior, never outside.
  const auto span = HugePagesWithin(64 * kMB + 16, 8 * kMB);
  EXPECT_EQ(span.first, 66 * kMB);
  EXPECT_EQ(span.last, 72 * kMB);
  // 4 MB starting 1 MB past a boundary: the one whole page inside.
  const auto one = HugePagesWithin(65 * kMB, 4 * kMB);
  EXPECT_EQ(one.first, 66 * kMB);
  EXPECT_EQ(one.last, 68 * kMB);
}

TEST(HugePages, AdvisedMatricesHoldWhatIsWritten) {
  Eigen::MatrixXd m = UntouchedMatrix<Eigen::MatrixXd>(1 << 20, 3);
  ASSERT_EQ(m.rows(), 1 << 20);
  m.setConstant(2.5);
  EXPECT_EQ(m.sum(), 2.5 * 3 * (1 << 20));
  const Eigen::VectorXd small = UntouchedMatrix<Eigen::VectorXd>(10, 1);
  EXPECT_EQ(small.size(), 10);
}

}  // namespace
}  // namespace ident
