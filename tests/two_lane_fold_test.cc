#include "ident/estimation/internal/two_lane_fold.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "ident/logs/measurement_simulation.h"
#include "ident/support/error.h"
#include "tests/test_support.h"

namespace ident {
namespace internal {
namespace {

// A simulated log's samples in blocks of `block` samples. The samples in
// `overflow_at` get a speed whose regressor overflows, and the time 1000 +
// their block's index, which the error then names; reading block `fail_at`
// (if any) throws, as a bad cell would.
class SimulatedBlocks : public BlockSource {
 public:
  SimulatedBlocks(const JointLog& log, Eigen::Index block)
      : log_(log), block_(block) {}
  std::vector<Eigen::Index> overflow_at;
  long fail_at = -1;
  std::vector<Eigen::Index> sizes;  // of the first blocks, if not `block`

  bool Next(FoldBlock* out) override {
    IDENT_THROW_UNLESS(blocks_ != fail_at, "log.csv: block ", blocks_,
                       ": expected a number");
    const Eigen::Index first = first_;
    if (first >= log_.num_samples()) return false;
    const Eigen::Index size =
        blocks_ < static_cast<long>(sizes.size()) ? sizes[blocks_] : block_;
    const Eigen::Index count = std::min(size, log_.num_samples() - first);
    first_ += count;
    JointLog& s = out->samples;
    s.t = log_.t.segment(first, count);
    s.q = log_.q.middleRows(first, count);
    s.qd = log_.qd.middleRows(first, count);
    s.qdd = log_.qdd.middleRows(first, count);
    s.tau = log_.tau.middleRows(first, count);
    for (const Eigen::Index k : overflow_at) {
      if (k < first || k >= first + count) continue;
      s.qd(k - first, 0) = 1e200;
      s.t(k - first) = 1000 + blocks_;
    }
    out->rows_given = false;
    ++blocks_;
    return true;
  }

 private:
  const JointLog& log_;
  Eigen::Index block_;
  long blocks_ = 0;
  Eigen::Index first_ = 0;
};

struct Fixture {
  RobotModel model = testing::LoadDataset("puma560");
  BaseParameters base = ComputeBaseParameters(model);
  JointLog log = SimulateMeasurements(
                     model, *model.parameters(),
                     testing::FourierTrajectory(model, 20.0, 100.0, 5, 11),
                     SimulationOptions{}, MeasurementNoise{})
                     .log;
  JointFactors Empty() const {
    return JointFactors(base, ActiveColumns(model, base));
  }
  // The factors of the source's blocks, folded in two lanes.
  JointFactors Fold(BlockSource* source,
                    std::vector<Eigen::Index>* firsts = nullptr,
                    std::vector<Eigen::Index>* progress = nullptr) const {
    JointFactors f = Empty();
    FoldInTwoLanes(
        source, model, base,
        [&](const FoldBlock&, Eigen::Index first) {
          if (firsts) firsts->push_back(first);
        },
        [&](Eigen::Index done) {
          if (progress) progress->push_back(done);
        },
        &f);
    return f;
  }
};

TEST(TwoLaneFold, EqualsOneLaneOfRowsToRoundOff) {
  const Fixture x;
  SimulatedBlocks blocks(x.log, 100);
  const JointFactors two = x.Fold(&blocks);
  // One lane, every sample's rows built first and added in one go.
  JointFactors one = x.Empty();
  SampleRegressor regressor(x.model, x.base);
  const Eigen::Index N = x.log.num_samples(), n = x.model.num_joints();
  RowBlock A(N * n, x.base.rank);
  Eigen::VectorXd b(N * n);
  for (Eigen::Index s = 0; s < N; ++s) {
    regressor.WriteBaseRows(x.log, s, s, &A, &b);
  }
  one.Add(A, b);
  one.Finish();
  ASSERT_EQ(two.samples(), N);
  const Eigen::VectorXd beta =
      Eigen::VectorXd::LinSpaced(x.base.rank, -1.0, 1.0);
  // Every factor gives the same residuals for any beta (the factors
  // themselves may differ in the signs of their rows).
  EXPECT_TRUE(testing::MatricesNear(
      two.ResidualSquares(beta), one.ResidualSquares(beta), 1e-12));
  EXPECT_TRUE(
      testing::MatricesNear(two.tau_squared(), one.tau_squared(), 1e-13));
}

TEST(TwoLaneFold, SameResultEveryRun) {
  const Fixture x;
  const Eigen::VectorXd beta =
      Eigen::VectorXd::LinSpaced(x.base.rank, -2.0, 3.0);
  SimulatedBlocks first_run(x.log, 37);
  const Eigen::VectorXd first = x.Fold(&first_run).ResidualSquares(beta);
  for (int run = 0; run < 20; ++run) {
    SimulatedBlocks again(x.log, 37);
    ASSERT_EQ(x.Fold(&again).ResidualSquares(beta), first) << "run " << run;
  }
}

TEST(TwoLaneFold, SeesBlocksInOrderAndReportsProgress) {
  const Fixture x;
  SimulatedBlocks blocks(x.log, 300);
  std::vector<Eigen::Index> firsts, progress;
  const JointFactors f = x.Fold(&blocks, &firsts, &progress);
  std::vector<Eigen::Index> expected;
  for (Eigen::Index s = 0; s < x.log.num_samples(); s += 300) {
    expected.push_back(s);
  }
  EXPECT_EQ(firsts, expected);
  ASSERT_FALSE(progress.empty());
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
  EXPECT_EQ(progress.back(), x.log.num_samples());
}

TEST(TwoLaneFold, ReportsTheFirstErrorInLogOrder) {
  const Fixture x;
  // A sample that overflows in block 3 (a lane's error) comes before a bad
  // cell in block 6 (the reading's): the overflow is reported.
  SimulatedBlocks overflow_first(x.log, 100);
  overflow_first.overflow_at = {3 * 100 + 17};
  overflow_first.fail_at = 6;
  EXPECT_THAT([&] { x.Fold(&overflow_first); },
              ::testing::ThrowsMessage<InputError>(
                  ::testing::HasSubstr("regressor is finite")));
  // The other way round: the bad cell in block 2 is reported.
  SimulatedBlocks cell_first(x.log, 100);
  cell_first.overflow_at = {5 * 100 + 3};
  cell_first.fail_at = 2;
  EXPECT_THAT([&] { x.Fold(&cell_first); },
              ::testing::ThrowsMessage<InputError>(
                  ::testing::HasSubstr("block 2: expected a number")));
  // Errors in both lanes: the earlier block's is reported, whichever lane
  // it is in and whichever lane gets to its error first.
  for (const auto& [blocks, first] :
       std::vector<std::pair<std::vector<Eigen::Index>, int>>{
           {{4 * 100 + 99, 7 * 100}, 4},
           {{5 * 100 + 60, 8 * 100 + 1}, 5},
           {{9 * 100 + 2, 1 * 100 + 90}, 1}}) {
    SimulatedBlocks both(x.log, 100);
    both.overflow_at = blocks;
    EXPECT_THAT([&] { x.Fold(&both); },
                ::testing::ThrowsMessage<InputError>(::testing::HasSubstr(
                    "t = " + std::to_string(1000 + first) + " s")));
  }
  // Lane 1 meets its error first, at the start of a short block 1, while
  // lane 0 is still at the end of a long block 0: block 0's is reported.
  SimulatedBlocks long_first(x.log, 100);
  long_first.sizes = {1900, 10};
  long_first.overflow_at = {1899, 1901};
  EXPECT_THAT([&] { x.Fold(&long_first); },
              ::testing::ThrowsMessage<InputError>(
                  ::testing::HasSubstr("t = 1000 s")));
}

}  // namespace
}  // namespace internal
}  // namespace ident
