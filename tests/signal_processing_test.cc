#include "ident/logs/signal_processing.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "ident/support/error.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using testing::MatricesNear;

constexpr double kRate = 1000.0;  // Hz
constexpr double kCutoff = 20.0;  // Hz

Eigen::VectorXd Sine(double frequency_hz, double seconds, double phase = 0.3) {
  const int n = static_cast<int>(seconds * kRate);
  Eigen::VectorXd x(n);
  for (int k = 0; k < n; ++k) {
    x(k) = std::sin(2 * M_PI * frequency_hz * k / kRate + phase);
  }
  return x;
}

// Amplitude of a unit sine after filtering, from the middle half (no ends).
double Gain(const LowPassFilter& f, double frequency_hz) {
  const Eigen::VectorXd x = Sine(frequency_hz, 10.0);
  const Eigen::VectorXd y = ZeroPhaseFilter(f, x);
  const Eigen::Index n = x.size();
  const auto mid = y.segment(n / 4, n / 2);
  return std::sqrt(2.0 * mid.squaredNorm() / mid.size());
}

class Butterworth : public ::testing::TestWithParam<int> {};

TEST_P(Butterworth, ZeroPhaseGainIsOneOverRootTwoAtTheCutoff) {
  const LowPassFilter f = ButterworthLowPass(GetParam(), kCutoff, kRate);
  EXPECT_NEAR(Gain(f, kCutoff), 1.0 / std::sqrt(2.0), 1e-3);
  if (GetParam() >= 2) {  // a first-order filter rolls off too gently
    EXPECT_NEAR(Gain(f, 0.1 * kCutoff), 1.0, 1e-3);
    EXPECT_LT(Gain(f, 5 * kCutoff), 0.01);
  }
}

TEST_P(Butterworth, ASineComesBackUndelayed) {
  const LowPassFilter f = ButterworthLowPass(GetParam(), kCutoff, kRate);
  const Eigen::VectorXd x = Sine(kCutoff / 4, 4.0);
  const Eigen::VectorXd y = ZeroPhaseFilter(f, x);
  const double gain = Gain(f, kCutoff / 4);
  // A delay of one sample would give errors of 2 pi f / rate = 0.03.
  const Eigen::Index n = x.size();
  EXPECT_LT((y - gain * x).segment(n / 10, 8 * n / 10).cwiseAbs().maxCoeff(),
            1e-3);
}

TEST_P(Butterworth, ConstantsAndRampsPassUnchangedToTheEnds) {
  const LowPassFilter f = ButterworthLowPass(GetParam(), kCutoff, kRate);
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(500, 3.5);
  EXPECT_TRUE(MatricesNear(ZeroPhaseFilter(f, c), c, 1e-12));
  const Eigen::VectorXd ramp = Eigen::VectorXd::LinSpaced(500, -1.0, 2.0);
  EXPECT_TRUE(MatricesNear(ZeroPhaseFilter(f, ramp), ramp, 1e-9));
}

INSTANTIATE_TEST_SUITE_P(Orders, Butterworth, ::testing::Values(1, 2, 3, 4, 6));

TEST(Butterworth, RejectsACutoffAboveNyquist) {
  EXPECT_THROW(ButterworthLowPass(4, 600.0, kRate), InputError);
  EXPECT_THROW(ButterworthLowPass(0, 10.0, kRate), InputError);
}

TEST(Differentiation, CentralDifferencesOfASine) {
  const double dt = 1e-3, w = 2 * M_PI * 2.0;
  Eigen::VectorXd x(2000), dx(2000);
  for (int k = 0; k < 2000; ++k) {
    x(k) = std::sin(w * k * dt);
    dx(k) = w * std::cos(w * k * dt);
  }
  // Error of second-order differences: (w dt)^2 / 6 * w inside, ~2x at ends.
  const double tolerance = std::pow(w * dt, 2) * w;
  EXPECT_LT((CentralDifference(x, dt) - dx).cwiseAbs().maxCoeff(), tolerance);
}

TEST(Differentiation, SavitzkyGolayIsExactOnPolynomialsOfItsDegree) {
  const double dt = 0.01;
  Eigen::VectorXd x(200), dx(200), ddx(200);
  for (int k = 0; k < 200; ++k) {
    const double t = k * dt;
    x(k) = 1 + 2 * t - 3 * t * t + 0.5 * t * t * t;
    dx(k) = 2 - 6 * t + 1.5 * t * t;
    ddx(k) = -6 + 3 * t;
  }
  EXPECT_TRUE(MatricesNear(SavitzkyGolay(x, dt, 11, 3, 0), x, 1e-10));
  EXPECT_TRUE(MatricesNear(SavitzkyGolay(x, dt, 11, 3, 1), dx, 1e-8));
  EXPECT_TRUE(MatricesNear(SavitzkyGolay(x, dt, 11, 3, 2), ddx, 1e-6));
  EXPECT_THROW(SavitzkyGolay(x, dt, 10, 3, 1), InputError);
}

// The odd reflection at the ends is exact to first order only: a
// parabola's filtered curvature is wrong near the ends, and within 1e-3 of
// the truth from ZeroPhaseTransient on (what identification drops).
TEST(EdgeTransient, EndsTheCurvatureErrorOfTheReflection) {
  const Eigen::Index n = 20000;
  Eigen::VectorXd x(n);
  for (Eigen::Index k = 0; k < n; ++k) x(k) = std::pow(k / kRate, 2);
  for (const double cutoff : {1.0, 5.0, 20.0}) {
    for (const int order : {2, 4, 8}) {
      const LowPassFilter f = ButterworthLowPass(order, cutoff, kRate);
      const Eigen::Index transient = ZeroPhaseTransient(f, n);
      ASSERT_GT(transient, 2);
      ASSERT_LT(transient, n / 4);
      const Eigen::VectorXd y = ZeroPhaseFilter(f, x);
      auto curvature_error = [&](Eigen::Index k) {
        return std::abs((y(k + 1) - 2 * y(k) + y(k - 1)) * kRate * kRate -
                        2.0) / 2.0;
      };
      EXPECT_GT(curvature_error(1), 0.5) << cutoff << " Hz, order " << order;
      for (Eigen::Index k = transient; k < n / 2; ++k) {
        ASSERT_LT(curvature_error(k), 1e-3)
            << cutoff << " Hz, order " << order << ", sample " << k;
      }
    }
  }
}

TEST(EdgeTransient, ScalesWithTheCutoffPeriodAndStopsAtTheLimit) {
  const Eigen::Index at5 =
      ZeroPhaseTransient(ButterworthLowPass(4, 5.0, kRate), 100000);
  const Eigen::Index at20 =
      ZeroPhaseTransient(ButterworthLowPass(4, 20.0, kRate), 100000);
  EXPECT_NEAR(static_cast<double>(at5) / at20, 4.0, 0.1);
  // A filter far longer than the limit: limit + 1, without its impulse
  // response (a 1e-9 Hz cut-off would need 1e12 samples).
  EXPECT_EQ(ZeroPhaseTransient(ButterworthLowPass(4, 1e-9, kRate), 1000),
            1001);
  EXPECT_EQ(ZeroPhaseTransient(ButterworthLowPass(4, 5.0, kRate), 100), 101);
}

TEST(Decimation, KeepsEveryNthRow) {
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(10, 0, 9);
  const Eigen::MatrixXd y = KeepEvery(x, 3);
  ASSERT_EQ(y.rows(), 4);
  EXPECT_EQ(y(3, 0), 9.0);
}

}  // namespace
}  // namespace ident
