#include "ident/support/sincos.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace ident {
namespace {

// Distance from the correctly rounded value in units of the last place of
// glibc's result (glibc's sin and cos are within 1 ulp themselves).
double UlpError(double value, double reference) {
  const double magnitude = std::abs(reference);
  const double ulp =
      std::nextafter(magnitude, std::numeric_limits<double>::infinity()) -
      magnitude;
  return std::abs(value - reference) / ulp;
}

TEST(SinCos, AgreesWithTheMathLibraryToTwoUlpOverTheReducedRange) {
  std::mt19937_64 rng(3);
  for (const double range : {1.0, 10.0, 1000.0, kSinCosReducedRange}) {
    std::uniform_real_distribution<double> x_of(-range, range);
    double worst = 0.0;
    for (int trial = 0; trial < 200000; ++trial) {
      const double x = x_of(rng);
      double s, c;
      SinCos(x, &s, &c);
      worst = std::max(
          {worst, UlpError(s, std::sin(x)), UlpError(c, std::cos(x))});
    }
    EXPECT_LE(worst, range <= 10.0 ? 1.0 : 2.0) << "|x| <= " << range;
  }
}

TEST(SinCos, KeepsRelativeAccuracyNextToMultiplesOfHalfPi) {
  // There sin or cos is tiny and the argument reduction must not cancel.
  double worst = 0.0;
  for (int k = -2000; k <= 2000; ++k) {
    double x = k * (M_PI / 2);
    for (int step = 0; step < 4; ++step) {
      double s, c;
      SinCos(x, &s, &c);
      worst = std::max(
          {worst, UlpError(s, std::sin(x)), UlpError(c, std::cos(x))});
      x = std::nextafter(x, std::numeric_limits<double>::infinity());
    }
  }
  EXPECT_LE(worst, 1.0);
}

TEST(SinCos, QuadrantsAndSignsAreRight) {
  const double quarter = M_PI / 2;
  struct Case {
    double x, s, c;
  };
  for (const Case& k : std::vector<Case>{{0.0, 0.0, 1.0},
                                         {quarter, 1.0, 0.0},
                                         {2 * quarter, 0.0, -1.0},
                                         {3 * quarter, -1.0, 0.0},
                                         {-quarter, -1.0, 0.0},
                                         {-2 * quarter, 0.0, -1.0}}) {
    double s, c;
    SinCos(k.x, &s, &c);
    EXPECT_NEAR(s, k.s, 1e-15) << k.x;
    EXPECT_NEAR(c, k.c, 1e-15) << k.x;
  }
}

TEST(SinCos, FallsBackToTheMathLibraryOutsideTheRange) {
  for (const double x : {1e6, -3e7, 1e300, std::numeric_limits<double>::max()}) {
    double s, c;
    SinCos(x, &s, &c);
    EXPECT_EQ(s, std::sin(x)) << x;
    EXPECT_EQ(c, std::cos(x)) << x;
  }
  double s, c;
  SinCos(std::numeric_limits<double>::quiet_NaN(), &s, &c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
  SinCos(std::numeric_limits<double>::infinity(), &s, &c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
}

TEST(SinCos, TheBatchEqualsOneAtATimeToTheBit) {
  // The chain's vectorised batch and the scalar form must agree exactly, so
  // that every caller of RobotModel::JointTransform sees the same placement.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> x_of(-20.0, 20.0);
  for (const bool with_outlier : {false, true}) {
    std::vector<double> x(13), s(13), c(13);
    for (double& v : x) v = x_of(rng);
    if (with_outlier) x[5] = 3e6;
    SinCos(x.data(), 13, s.data(), c.data());
    for (int i = 0; i < 13; ++i) {
      double si, ci;
      SinCos(x[i], &si, &ci);
      EXPECT_EQ(s[i], si) << i;
      EXPECT_EQ(c[i], ci) << i;
    }
  }
}

}  // namespace
}  // namespace ident
