// The clock of a streamed log, seen block by block, against the clock
// ResampleUniformly reads from the whole log (a second reading of the same
// times): the same median, largest step and gaps, whatever the blocks.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "ident/logs/log_resampling.h"
#include "ident/logs/streaming_clock.h"

namespace ident {
namespace {

// A 1 kHz clock with jitter and runs of missed cycles.
Eigen::VectorXd JitteredClockWithGaps(Eigen::Index samples, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> jitter(0.0, 2e-5);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Eigen::VectorXd t(samples);
  double cycle = 0;
  for (Eigen::Index k = 0; k < samples; ++k) {
    cycle += uniform(random) < 1e-3 ? 20 + 30 * uniform(random) : 1;
    t(k) = 1e-3 * std::floor(cycle) + std::abs(jitter(random));
  }
  return t;
}

ClockSummary WholeLogClock(const Eigen::VectorXd& t) {
  JointLog log = JointLog::Trajectory(t.size(), 1);
  log.t = t;
  return ResampleUniformly(log, ResamplingOptions{}).clock;
}

ClockSummary InBlocks(const Eigen::VectorXd& t, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_int_distribution<Eigen::Index> size(1, 5000);
  StreamingClock clock;
  for (Eigen::Index k = 0; k < t.size();) {
    const Eigen::Index rows = std::min(size(random), t.size() - k);
    clock.Add(t.segment(k, rows));
    k += rows;
  }
  EXPECT_EQ(clock.first(), t(0));
  EXPECT_EQ(clock.last(), t(t.size() - 1));
  return clock.Summary(ResamplingOptions{}.max_gap_steps);
}

TEST(StreamingClock, AShortLogsClockIsTheWholeLogsExactly) {
  const Eigen::VectorXd t = JitteredClockWithGaps(50000, 1);
  const ClockSummary whole = WholeLogClock(t);
  const ClockSummary streamed = InBlocks(t, 2);
  EXPECT_GT(whole.gaps, 20);
  EXPECT_EQ(streamed.gaps, whole.gaps);
  EXPECT_EQ(streamed.median_step, whole.median_step);
  EXPECT_EQ(streamed.largest_step, whole.largest_step);
  EXPECT_FALSE(streamed.resampled);
  // Its profile: at most 2 x kClockProfileBins runs, in time order, their
  // largest the largest step.
  ASSERT_LE(streamed.profile_t.size(), 2u * kClockProfileBins);
  ASSERT_GE(streamed.profile_t.size(), static_cast<size_t>(kClockProfileBins));
  EXPECT_TRUE(std::is_sorted(streamed.profile_t.begin(), streamed.profile_t.end()));
  EXPECT_EQ(*std::max_element(streamed.profile_step.begin(),
                              streamed.profile_step.end()),
            whole.largest_step);
}

// Past 2^16 steps the median is of a strided subset: within a part in a
// thousand of the exact one; the gaps are still all counted.
TEST(StreamingClock, ALongLogsMedianIsOfASubsetAndItsGapsAreAllCounted) {
  const Eigen::VectorXd t = JitteredClockWithGaps(400000, 3);
  const ClockSummary whole = WholeLogClock(t);
  const ClockSummary streamed = InBlocks(t, 4);
  EXPECT_NEAR(streamed.median_step, whole.median_step, 1e-3 * whole.median_step);
  EXPECT_EQ(streamed.gaps, whole.gaps);
  EXPECT_EQ(streamed.largest_step, whole.largest_step);
  EXPECT_EQ(InBlocks(t, 5).profile_step, streamed.profile_step);
}

}  // namespace
}  // namespace ident
