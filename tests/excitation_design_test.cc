#include "excitation/excitation_design.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "excitation/trajectory_quality.h"
#include "ident/base_parameters.h"
#include "tests/test_support.h"

namespace ident {
namespace {

class CriterionGradient : public ::testing::TestWithParam<ExcitationCriterion> {
};

// The analytic gradient against central differences of the whole cost
// (projected directions, since the cost only sees projected coefficients).
TEST_P(CriterionGradient, MatchesFiniteDifferences) {
  const RobotModel model = testing::LoadDataset("uarm2");
  ExcitationOptions options;
  options.criterion = GetParam();
  options.grid = 40;
  FourierTrajectory tr = RandomFeasibleTrajectory(model, 4, 2 * M_PI / 5, 3);
  // Push outside the limits a little so that the penalty is active too.
  tr.a *= 1.2;
  tr.b *= 1.2;
  Eigen::VectorXd g;
  ExcitationCost(model, options, tr, &g);
  const int n = tr.num_joints(), L = tr.num_harmonics();
  constexpr double h = 1e-6;
  for (int k = 0; k < 2 * n * L; k += 3) {
    FourierTrajectory plus = tr, minus = tr;
    double* p = k < n * L ? plus.a.data() + k : plus.b.data() + k - n * L;
    double* m = k < n * L ? minus.a.data() + k : minus.b.data() + k - n * L;
    *p += h;
    *m -= h;
    const double fd = (ExcitationCost(model, options, plus, nullptr) -
                       ExcitationCost(model, options, minus, nullptr)) /
                      (2 * h);
    // The gradient is projected; so is the finite difference of f(P x).
    EXPECT_NEAR(g(k), fd, 1e-4 * std::max(1.0, std::abs(fd))) << "k = " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Criteria,
    CriterionGradient,
    ::testing::Values(ExcitationCriterion::kConditionNumber,
                      ExcitationCriterion::kLogDet));

TEST(ExcitationDesign, ImprovesOnItsRandomStartInsideTheLimits) {
  const RobotModel model = testing::LoadDataset("puma560");
  const BaseParameters base = ComputeBaseParameters(model);
  ExcitationOptions options;
  options.restarts = 1;
  options.max_iterations = 60;
  const ExcitationResult result = DesignExcitation(model, options);
  const FourierTrajectory start = RandomFeasibleTrajectory(
      model, options.harmonics, 2 * M_PI / options.period, options.seed);
  const double optimised =
      EvaluateTrajectory(model, base, result.trajectory.Sample(100))
          .condition_number;
  const double random =
      EvaluateTrajectory(model, base, start.Sample(100)).condition_number;
  EXPECT_LT(optimised, 0.8 * random) << optimised << " vs " << random;
  // Limits hold on a grid 10x denser than a 100 Hz export.
  EXPECT_TRUE(CheckLimits(model, result.trajectory, 10000).Holds());
  // Same options, same trajectory.
  const ExcitationResult again = DesignExcitation(model, options);
  EXPECT_EQ(again.trajectory.a, result.trajectory.a);
}

}  // namespace
}  // namespace ident
