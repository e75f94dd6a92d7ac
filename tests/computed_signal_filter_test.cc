#include "ident/logs/internal/computed_signal_filter.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ident {
namespace {

// Signals stored whole, computed on demand from the store.
struct Stored {
  Eigen::MatrixXd x;  // length x width
  ComputeSamples compute() const {
    return [this](Eigen::Index first, Eigen::Index count, double* out,
                  Eigen::Index stride, int) {
      for (Eigen::Index k = 0; k < count; ++k) {
        for (Eigen::Index c = 0; c < x.cols(); ++c) {
          out[k * stride + c] = x(first + k, c);
        }
      }
    };
  }
};

Stored RandomSignals(Eigen::Index length, Eigen::Index width, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Stored s{Eigen::MatrixXd(length, width)};
  for (Eigen::Index c = 0; c < width; ++c) {
    double level = normal(rng);
    for (Eigen::Index k = 0; k < length; ++k) {
      level += 0.1 * normal(rng);  // a random walk: low and high frequencies
      s.x(k, c) = level + normal(rng);
    }
  }
  return s;
}

TEST(ComputedSignalFilter, GivesZeroPhaseFilterToTheBit) {
  // Rows of 13 and of 45 signals (under and over a few cache lines).
  for (const Eigen::Index width : {13, 45}) {
    for (const int order : {1, 4, 5}) {
      const LowPassFilter f = ButterworthLowPass(order, 20.0, 1000.0);
      for (const Eigen::Index length : {1, 2, 3, 17, 500, 3001}) {
        const Stored s = RandomSignals(length, width, 7 + length);
        const Eigen::MatrixXd expected = ZeroPhaseFilter(f, s.x);
        std::vector<Eigen::Index> kept;
        for (Eigen::Index k = length % 3; k < length; k += 3) {
          kept.push_back(k);
        }
        for (const Eigen::Index chunk : {1, 7, 1024}) {
          if (chunk == 1 && length > 500) continue;  // 5 handovers a chunk
          const RowMajorMatrix got = ZeroPhaseFilterComputed(
              f, length, width, s.compute(), kept, chunk);
          ASSERT_EQ(got.rows(), static_cast<Eigen::Index>(kept.size()));
          for (size_t i = 0; i < kept.size(); ++i) {
            for (Eigen::Index c = 0; c < width; ++c) {
              // Exactly: the same operations on the same values.
              ASSERT_EQ(got(i, c), expected(kept[i], c))
                  << "width " << width << ", order " << order << ", length "
                  << length << ", chunk " << chunk << ", sample " << kept[i]
                  << ", signal " << c;
            }
          }
        }
      }
    }
  }
}

TEST(ComputedSignalFilter, OneSignalAndNone) {
  const LowPassFilter f = ButterworthLowPass(4, 50.0, 1000.0);
  const Stored s = RandomSignals(200, 1, 3);
  const Eigen::MatrixXd expected = ZeroPhaseFilter(f, s.x);
  const RowMajorMatrix got =
      ZeroPhaseFilterComputed(f, 200, 1, s.compute(), {0, 199}, 64);
  EXPECT_EQ(got(0, 0), expected(0, 0));
  EXPECT_EQ(got(1, 0), expected(199, 0));
  EXPECT_EQ(
      ZeroPhaseFilterComputed(f, 200, 0, s.compute(), {0, 1}, 64).rows(), 2);
}

TEST(ComputedSignalFilter, ComputesEachSampleAtMostTwiceAndRethrows) {
  const LowPassFilter f = ButterworthLowPass(4, 20.0, 1000.0);
  const Eigen::Index length = 4000;
  std::vector<int> times(length, 0);
  const ComputeSamples count = [&](Eigen::Index first, Eigen::Index n,
                                   double* out, Eigen::Index stride, int) {
    for (Eigen::Index k = first; k < first + n; ++k) {
      ++times[k];
      out[(k - first) * stride] = static_cast<double>(k);
    }
  };
  ZeroPhaseFilterComputed(f, length, 1, count, {10, 20}, 256);
  // Twice, and once more for the samples the ends' padding reflects.
  const Eigen::Index pad = ZeroPhasePadding(f, length);
  for (Eigen::Index k = 0; k < length; ++k) {
    const bool reflected = k <= pad || k >= length - 1 - pad;
    ASSERT_EQ(times[k], reflected ? 3 : 2) << "sample " << k;
  }
  // An error in the samples computed on either thread reaches the caller
  // (one chunk of 4000: samples [0, 2000) on one thread, the rest on the
  // other); the earlier samples' error when both fail.
  const auto failing_at = [](std::vector<Eigen::Index> bad) {
    return ComputeSamples([bad](Eigen::Index first, Eigen::Index n, double*,
                                Eigen::Index, int) {
      for (const Eigen::Index k : bad) {
        if (first <= k && k < first + n) {
          throw std::runtime_error(std::to_string(k));
        }
      }
    });
  };
  for (const auto& [bad, reported] :
       std::vector<std::pair<std::vector<Eigen::Index>, std::string>>{
           {{3000}, "3000"}, {{1500}, "1500"}, {{2500, 1500}, "1500"}}) {
    EXPECT_THAT(
        [&] {
          ZeroPhaseFilterComputed(f, length, 1, failing_at(bad), {0}, 4000);
        },
        ::testing::ThrowsMessage<std::runtime_error>(
            ::testing::StrEq(reported)));
  }
}

}  // namespace
}  // namespace ident
