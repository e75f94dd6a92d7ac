#include "excitation/excitation_design.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "excitation/trajectory_quality.h"
#include "ident/estimation/base_parameters.h"
#include "ident/model/rotations.h"
#include "tests/test_support.h"

namespace ident {
namespace {

struct GradientCase {
  ExcitationCriterion criterion;
  double sharpness;
  bool fixed_start;
};

void PrintTo(const GradientCase& c, std::ostream* os) {
  *os << (c.criterion == ExcitationCriterion::kLogDet ? "log det" : "cond")
      << ", sharpness " << c.sharpness
      << (c.fixed_start ? ", fixed start" : ", free start");
}

// The analytic gradient of ExcitationCost against central differences of
// the whole cost, every `stride`-th coefficient, to 1e-4 relative plus the
// differences' round-off (cost * eps / h).
void ExpectGradientMatchesDifferences(const RobotModel& model,
                                      const ExcitationOptions& options,
                                      const FourierTrajectory& tr,
                                      double sharpness,
                                      int stride) {
  Eigen::VectorXd g;
  const double cost = ExcitationCost(model, options, tr, sharpness, &g);
  const int n = tr.num_joints(), L = tr.num_harmonics();
  ASSERT_EQ(g.size(), 2 * n * L + (options.start.size() != 0 ? 0 : n));
  constexpr double h = 1e-6;
  const double round_off = 1e-9 * std::abs(cost);
  for (int k = 0; k < g.size(); k += stride) {
    FourierTrajectory plus = tr, minus = tr;
    auto entry = [&](FourierTrajectory& t) -> double& {
      if (k < n * L) return t.a.data()[k];
      if (k < 2 * n * L) return t.b.data()[k - n * L];
      return t.q0(k - 2 * n * L);
    };
    entry(plus) += h;
    entry(minus) -= h;
    const double fd =
        (ExcitationCost(model, options, plus, sharpness, nullptr) -
         ExcitationCost(model, options, minus, sharpness, nullptr)) /
        (2 * h);
    EXPECT_NEAR(g(k), fd, 1e-4 * std::max(1.0, std::abs(fd)) + round_off)
        << "k = " << k << ", cost " << cost;
  }
}

class CriterionGradient : public ::testing::TestWithParam<GradientCase> {};

// The analytic gradient against central differences of the whole cost
// (the cost only sees projected coefficients, so both are projected).
TEST_P(CriterionGradient, MatchesFiniteDifferences) {
  const RobotModel model = testing::LoadDataset("uarm2");
  ExcitationOptions options;
  options.criterion = GetParam().criterion;
  options.grid = 40;
  if (GetParam().fixed_start) options.start = Eigen::Vector3d(0.3, -0.5, 1.0);
  FourierTrajectory tr =
      RandomFeasibleTrajectory(model, 4, 2 * M_PI / 5, 3, options.start);
  // Push outside the limits a little so that the penalty is active too.
  tr.a *= 1.2;
  tr.b *= 1.2;
  ExpectGradientMatchesDifferences(model, options, tr, GetParam().sharpness, 2);
}

// The workspace and torque penalties' gradients against central
// differences of the whole cost, on the PUMA 560 placed on a tilted
// pedestal, with a floor, a box and torque limits that the trajectory
// breaks (every other coefficient, as for the criterion alone).
TEST(PenaltyGradient, WorkspaceAndTorquePenaltiesMatchFiniteDifferences) {
  RobotDescription d = testing::LoadDataset("puma560").description();
  d.base.translation() << 0.1, -0.2, 0.5;
  d.base.linear() = RotationFromRpy(Eigen::Vector3d(0.2, -0.1, 0.3));
  const RobotModel model(d);
  ExcitationOptions options;
  options.grid = 40;
  FourierTrajectory tr = RandomFeasibleTrajectory(model, 4, 2 * M_PI / 5, 3);
  options.workspace.first_link = 2;
  // Floor and box cut through the region the points sweep.
  Eigen::AlignedBox3d swept;
  Eigen::VectorXd q(6), qd(6), qdd(6);
  for (int k = 0; k <= 40; ++k) {
    tr.Evaluate(tr.period() * k / 40, q, qd, qdd);
    for (const Eigen::Vector3d& point :
         ConstrainedPoints(model, options.workspace, q)) {
      swept.extend(point);
    }
  }
  const Eigen::Vector3d size = swept.sizes();
  options.workspace.floor = swept.min().z() + 0.3 * size.z();
  options.workspace.box = Eigen::AlignedBox3d(swept.min() + 0.1 * size,
                                              swept.max() - 0.1 * size);
  options.torque_margin = 8.0;
  // Every term is active somewhere on the grid.
  ASSERT_LT(CheckWorkspace(model, options.workspace, tr, 40).floor, 0);
  ASSERT_LT(CheckWorkspace(model, options.workspace, tr, 40).box, 0);
  ASSERT_LT(TorqueMargin(model, options, tr, 40), 0);
  ExcitationOptions without = options;
  without.workspace = WorkspaceLimits{};
  without.torque_limits = false;
  const double p = 16.0;
  EXPECT_GT(ExcitationCost(model, options, tr, p, nullptr),
            ExcitationCost(model, without, tr, p, nullptr) + 1.0);
  ExpectGradientMatchesDifferences(model, options, tr, p, 2);
}

constexpr double kExact = std::numeric_limits<double>::infinity();

INSTANTIATE_TEST_SUITE_P(
    Criteria,
    CriterionGradient,
    ::testing::Values(
        GradientCase{ExcitationCriterion::kConditionNumber, kExact, false},
        GradientCase{ExcitationCriterion::kConditionNumber, 8.0, false},
        GradientCase{ExcitationCriterion::kConditionNumber, 64.0, true},
        GradientCase{ExcitationCriterion::kLogDet, kExact, false},
        GradientCase{ExcitationCriterion::kLogDet, kExact, true}),
    [](const ::testing::TestParamInfo<GradientCase>& info) {
      const GradientCase& c = info.param;
      std::string name =
          c.criterion == ExcitationCriterion::kLogDet ? "LogDet" : "Cond";
      if (c.criterion == ExcitationCriterion::kConditionNumber) {
        name += std::isfinite(c.sharpness)
                    ? "Soft" + std::to_string(int(c.sharpness))
                    : "Exact";
      }
      return name + (c.fixed_start ? "FixedStart" : "FreeStart");
    });

// The surrogate bounds the exact log condition number from above, within
// log(rank) / p.
TEST(SoftConditionNumber, BoundsTheExactOneWithinItsGap) {
  const RobotModel model = testing::LoadDataset("puma560");
  const FourierTrajectory tr =
      RandomFeasibleTrajectory(model, 5, 2 * M_PI / 10, 2);
  ExcitationOptions options;
  options.penalty = 0.0;
  const double exact = ExcitationCost(model, options, tr, kExact, nullptr);
  const int rank = ComputeBaseParameters(model).rank;
  for (const double p : {2.0, 8.0, 64.0}) {
    const double soft = ExcitationCost(model, options, tr, p, nullptr);
    EXPECT_GE(soft, exact);
    EXPECT_LE(soft, exact + std::log(double(rank)) / p);
  }
}

double ConditionNumber(const RobotModel& model,
                       const BaseParameters& base,
                       const FourierTrajectory& trajectory) {
  return EvaluateTrajectory(model, base, trajectory.Sample(100))
      .condition_number;
}

// The claim: at least 3x below the median of 100 random feasible
// trajectories with the same harmonics and period, inside every limit on a
// grid 10x denser than the 100 Hz export, with the default options (5
// harmonics, period 5 s; at 10 s the ratio is about 2-3x, see the README).
class ThreeTimesBetterThanRandom
    : public ::testing::TestWithParam<std::string> {};

TEST_P(ThreeTimesBetterThanRandom, OnTheShippedModel) {
  const RobotModel model = testing::LoadDataset(GetParam());
  const BaseParameters base = ComputeBaseParameters(model);
  const ExcitationOptions options;
  std::vector<double> random;
  for (std::uint32_t seed = 1; seed <= 100; ++seed) {
    random.push_back(ConditionNumber(
        model,
        base,
        RandomFeasibleTrajectory(
            model, options.harmonics, 2 * M_PI / options.period, seed)));
  }
  std::sort(random.begin(), random.end());
  const double median = 0.5 * (random[49] + random[50]);
  const ExcitationResult result = DesignExcitation(model, options);
  const double optimised = ConditionNumber(model, base, result.trajectory);
  EXPECT_LE(3.0 * optimised, median) << optimised << " vs " << median;
  EXPECT_TRUE(CheckLimits(model, result.trajectory, 5000).Holds());
}

INSTANTIATE_TEST_SUITE_P(Models,
                         ThreeTimesBetterThanRandom,
                         ::testing::Values("puma560", "panda"));

TEST(ExcitationDesign, TheSameSeedGivesTheSameTrajectoryAnotherSeedAnother) {
  const RobotModel model = testing::LoadDataset("uarm2");
  ExcitationOptions options;
  options.restarts = 1;
  options.max_iterations = 30;
  const ExcitationResult first = DesignExcitation(model, options);
  const ExcitationResult again = DesignExcitation(model, options);
  EXPECT_EQ(again.trajectory.a, first.trajectory.a);
  EXPECT_EQ(again.trajectory.b, first.trajectory.b);
  EXPECT_EQ(again.trajectory.q0, first.trajectory.q0);
  options.seed = 2;
  const ExcitationResult other = DesignExcitation(model, options);
  EXPECT_NE(other.trajectory.a, first.trajectory.a);
  EXPECT_TRUE(CheckLimits(model, other.trajectory, 10000).Holds());
}

// Restarts on two threads give the serial design to the bit (each restart
// is computed the same wherever it runs; the best is chosen in restart
// order), with progress from every restart.
TEST(ExcitationDesign, ParallelRestartsGiveTheSerialDesign) {
  const RobotModel model = testing::LoadDataset("uarm2");
  ExcitationOptions options;
  options.restarts = 5;
  options.max_iterations = 30;
  options.threads = 1;
  std::set<int> serial_restarts, parallel_restarts;
  const ExcitationResult serial = DesignExcitation(
      model, options,
      [&](int restart, int, double) { serial_restarts.insert(restart); });
  options.threads = 2;
  const ExcitationResult parallel = DesignExcitation(
      model, options,
      [&](int restart, int, double) { parallel_restarts.insert(restart); });
  EXPECT_EQ(parallel.trajectory.a, serial.trajectory.a);
  EXPECT_EQ(parallel.trajectory.b, serial.trajectory.b);
  EXPECT_EQ(parallel.trajectory.q0, serial.trajectory.q0);
  EXPECT_EQ(parallel.criterion, serial.criterion);
  EXPECT_EQ(parallel.iterations, serial.iterations);
  EXPECT_EQ(serial_restarts, (std::set<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(parallel_restarts, serial_restarts);
}

TEST(ExcitationDesign, AFixedStartIsWhereTheTrajectoryRestsAtBothEnds) {
  const RobotModel model = testing::LoadDataset("puma560");
  ExcitationOptions options;
  options.restarts = 1;
  options.max_iterations = 30;
  options.start.resize(6);
  options.start << 0.5, 1.0, -1.0, 0.0, 0.3, 0.0;
  const ExcitationResult result = DesignExcitation(model, options);
  Eigen::VectorXd q(6), qd(6), qdd(6);
  for (const double t : {0.0, result.trajectory.period()}) {
    result.trajectory.Evaluate(t, q, qd, qdd);
    EXPECT_TRUE(testing::MatricesNear(q, options.start, 1e-12)) << t;
    EXPECT_TRUE(testing::MatricesNear(qd, Eigen::VectorXd::Zero(6), 1e-12));
    EXPECT_TRUE(testing::MatricesNear(qdd, Eigen::VectorXd::Zero(6), 1e-12));
  }
  EXPECT_TRUE(CheckLimits(model, result.trajectory, 10000).Holds());
}

// The Panda's unconstrained design takes its wrist below 0.3 m; with a
// floor there for every frame past joint 2 it does not, on a dense grid,
// at the price in condition number that the test reports.
TEST(ExcitationDesign, AFloorTheUnconstrainedDesignBreaksHoldsWhenConstrained) {
  const RobotModel model = testing::LoadDataset("panda");
  ExcitationOptions options;
  options.restarts = 1;
  options.max_iterations = 60;
  options.grid = 100;
  options.period = 10.0;
  WorkspaceLimits floor;
  floor.floor = 0.3;
  floor.first_link = 3;
  const ExcitationResult free = DesignExcitation(model, options);
  EXPECT_LT(CheckWorkspace(model, floor, free.trajectory, 10000).floor, -0.05);
  options.workspace = floor;
  const ExcitationResult kept = DesignExcitation(model, options);
  EXPECT_GE(CheckWorkspace(model, floor, kept.trajectory, 10000).floor, 0.0);
  EXPECT_TRUE(CheckLimits(model, kept.trajectory, 10000).Holds());
  EXPECT_GE(TorqueMargin(model, options, kept.trajectory, 10000), 0.0);
  const BaseParameters base = ComputeBaseParameters(model);
  const double cond_free =
      EvaluateTrajectory(model, base, free.trajectory.Sample(100))
          .condition_number;
  const double cond_kept =
      EvaluateTrajectory(model, base, kept.trajectory.Sample(100))
          .condition_number;
  ::testing::Test::RecordProperty("cond_unconstrained", std::to_string(cond_free));
  ::testing::Test::RecordProperty("cond_with_floor", std::to_string(cond_kept));
  std::printf("condition number: %.3f unconstrained, %.3f with the floor (x%.3f)\n",
              cond_free, cond_kept, cond_kept / cond_free);
  // What the floor costs stays moderate.
  EXPECT_LT(cond_kept, 2.0 * cond_free);
}

// A floor no design can keep (0.7 m, for the Panda's frames past joint 3):
// the error says which limit the closest restart still breaks, and by how
// much, not only that none ended inside.
TEST(ExcitationDesign, AnInfeasibleDesignNamesWhatItStillBreaks) {
  const RobotModel model = testing::LoadDataset("panda");
  ExcitationOptions options;
  options.restarts = 2;
  options.max_iterations = 15;
  options.workspace.floor = 0.7;
  options.workspace.first_link = 4;
  try {
    DesignExcitation(model, options);
    FAIL() << "an impossible floor was met";
  } catch (const InputError& e) {
    using ::testing::HasSubstr;
    EXPECT_THAT(e.what(), HasSubstr("no restart ended inside the limits; the "
                                    "closest (restart "));
    EXPECT_THAT(e.what(), HasSubstr("still breaks the floor (at link '"));
    EXPECT_THAT(e.what(), ::testing::Not(HasSubstr("velocity")));
  }
}

TEST(ExcitationDesign, AStartOutsideThePositionLimitsIsAnError) {
  const RobotModel model = testing::LoadDataset("puma560");
  ExcitationOptions options;
  options.start = Eigen::VectorXd::Zero(6);
  options.start(1) = -2.0;  // j2 is limited to [-0.7854, 3.927]
  EXPECT_THAT([&] { DesignExcitation(model, options); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr(
                  "start: joint 'j2' expected inside its position limits")));
  options.start = Eigen::VectorXd::Zero(3);
  EXPECT_THAT([&] { DesignExcitation(model, options); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr(
                  "--start: expected 6 joint values, got 3")));
}

}  // namespace
}  // namespace ident
