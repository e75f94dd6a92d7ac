#include "ident/estimation/base_parameters.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "ident/dynamics/regressor.h"
#include "ident/model/model_file.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using testing::MatricesNear;

struct CountCase {
  const char* name;
  const char* dataset;
  Eigen::Vector3d gravity;
  DriveModel drive;
  int expected_rank;
};

const Eigen::Vector3d kDown(0, 0, -9.81);
const Eigen::Vector3d kInPlane(0, -9.81, 0);
const DriveModel kNone{};
const DriveModel kIa{true, false, false, false};
const DriveModel kAll{true, true, true, true};
const DriveModel kFriction{false, true, true, true};

class BaseParameterCount : public ::testing::TestWithParam<CountCase> {};

// Published counts: planar 2R, UArm II, PUMA 560 (Gautier & Khalil),
// Stanford arm, Panda (Gaz et al. 2019).
TEST_P(BaseParameterCount, MatchesThePublishedNumber) {
  const CountCase& c = GetParam();
  const RobotModel model = testing::WithDrive(
      testing::WithGravity(testing::LoadDataset(c.dataset), c.gravity),
      c.drive);
  const BaseParameters base = ComputeBaseParameters(model);
  EXPECT_EQ(base.rank, c.expected_rank);
  EXPECT_EQ(base.rank_pivoted_qr, c.expected_rank);
  EXPECT_EQ(base.rank_spqr, c.expected_rank);
  EXPECT_TRUE(base.spqr_same_span);
  // The tolerance (1e-8) sits in a clear gap of the singular values.
  EXPECT_GT(base.smallest_kept_singular_value, 1e-6);
  EXPECT_LT(base.largest_dropped_singular_value, 1e-11);
  RecordProperty("smallest_kept",
                 std::to_string(base.smallest_kept_singular_value));
  RecordProperty("largest_dropped",
                 std::to_string(base.largest_dropped_singular_value));
}

INSTANTIATE_TEST_SUITE_P(
    Published,
    BaseParameterCount,
    ::testing::Values(
        CountCase{"planar2_in_plane", "planar2", kInPlane, kNone, 6},
        CountCase{"planar2_in_plane_ia", "planar2", kInPlane, kIa, 7},
        CountCase{"planar2_in_plane_all", "planar2", kInPlane, kAll, 13},
        CountCase{"planar2_along_axes", "planar2", kDown, kNone, 4},
        CountCase{"planar2_along_axes_ia", "planar2", kDown, kIa, 5},
        CountCase{"planar2_along_axes_all", "planar2", kDown, kAll, 11},
        CountCase{"uarm2_along_axes", "uarm2", kDown, kNone, 7},
        CountCase{"uarm2_in_plane", "uarm2", kInPlane, kNone, 9},
        CountCase{"puma560", "puma560", kDown, kNone, 36},
        CountCase{"puma560_ia", "puma560", kDown, kIa, 40},
        CountCase{"puma560_all", "puma560", kDown, kAll, 58},
        CountCase{"stanford", "stanford", kDown, kNone, 33},
        CountCase{"stanford_ia", "stanford", kDown, kIa, 37},
        CountCase{"stanford_all", "stanford", kDown, kAll, 55},
        CountCase{"panda", "panda", kDown, kNone, 43},
        CountCase{"panda_ia", "panda", kDown, kIa, 48},
        CountCase{"panda_all", "panda", kDown, kAll, 69},
        CountCase{"panda_friction", "panda", kDown, kFriction, 64}),
    [](const ::testing::TestParamInfo<CountCase>& info) {
      return std::string(info.param.name);
    });

class ShippedBase : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedBase, BaseRegressorReproducesTorquesAtFreshStates) {
  const RobotModel model = testing::LoadDataset(GetParam());
  const BaseParameters base = ComputeBaseParameters(model);
  std::mt19937 rng(60);
  for (int trial = 0; trial < 200; ++trial) {
    const DynamicParameters p = testing::RandomParameters(model, &rng);
    const Eigen::VectorXd pi = model.ToVector(p);
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    const Eigen::MatrixXd Y = Regressor(model, q, qd, qdd);
    const Eigen::VectorXd tau = Y * pi;
    ASSERT_TRUE(MatricesNear(BaseRegressor(base, Y) * (base.K * pi), tau, 1e-9))
        << "trial " << trial;
  }
}

TEST_P(ShippedBase, AnotherSeedGivesTheSameBase) {
  const RobotModel model = testing::LoadDataset(GetParam());
  BaseParametersOptions options;
  const BaseParameters a = ComputeBaseParameters(model, options);
  options.seed = 1234;
  const BaseParameters b = ComputeBaseParameters(model, options);
  EXPECT_EQ(a.independent, b.independent);
  EXPECT_TRUE(MatricesNear(a.K, b.K, 1e-8));
}

INSTANTIATE_TEST_SUITE_P(AllModels,
                         ShippedBase,
                         ::testing::ValuesIn(testing::ShippedModels()));

TEST(BaseParameters, CombinationsAreTheClassicalRegroupings) {
  // UArm II (standard DH, a = 0.2, gravity along the axes): link frame i sits
  // at the distal end of link i, so the masses regroup with a and a^2.
  const RobotModel model =
      testing::WithDrive(testing::LoadDataset("uarm2"), kIa);
  const BaseParameters base = ComputeBaseParameters(model);
  ASSERT_EQ(base.rank, 9);
  EXPECT_THAT(base.combinations,
              ::testing::ElementsAre(
                  "Izz1 + 0.04*m1 + 0.4*mx1 + 0.04*m2 + 0.04*m3 + Ia1",
                  "mx2 + 0.2*m2 + 0.2*m3",
                  "my2",
                  "Izz2 - 0.04*m2 - 0.04*m3",
                  "mx3 + 0.2*m3",
                  "my3",
                  "Izz3 - 0.04*m3",
                  "Ia2",
                  "Ia3"));
  const auto& names = base.standard_names;
  auto status = [&](const std::string& name) {
    return base.identifiability[std::find(names.begin(), names.end(), name) -
                                names.begin()];
  };
  EXPECT_EQ(status("Ia2"), Identifiability::kAlone);
  EXPECT_EQ(status("m3"), Identifiability::kInCombination);
  EXPECT_EQ(status("Ixx2"), Identifiability::kUnidentifiable);
  EXPECT_EQ(status("my1"), Identifiability::kUnidentifiable);
}

TEST(BaseParameters, RankDeficientObservationsAreCounted) {
  // States where joint 2 never moves and sits at 0: the base shrinks.
  const RobotModel model = testing::LoadDataset("planar2");
  Eigen::MatrixXd Q, Qd, Qdd;
  RandomStates(model, 100, 3, &Q, &Qd, &Qdd);
  Q.col(1).setZero();
  Qd.col(1).setZero();
  Qdd.col(1).setZero();
  const BaseParameters full = ComputeBaseParameters(model);
  const BaseParameters poor = BaseParametersFromObservations(
      ObservationMatrix(model, Q, Qd, Qdd), model.ParameterNames(), 1e-8);
  EXPECT_LT(poor.rank, full.rank);
  EXPECT_EQ(poor.rank_spqr, poor.rank);
}

}  // namespace
}  // namespace ident

namespace ident {
namespace {

// A long chain (the fast path's row count, 2 per column): the base
// regressor still reproduces the torques, and the cross-checks agree.
TEST(BaseParameters, LongChainStaysExact) {
  const int n = 40;
  std::string yaml =
      "name: chain\ndh: standard\ngravity: [0, 0, -9.81]\njoints:\n";
  const char* alpha[] = {"pi/2", "-pi/2", "0"};
  for (int i = 0; i < n; ++i) {
    yaml += "  - {name: j" + std::to_string(i + 1) +
            ", type: revolute, a: " + std::to_string(0.05 + 0.01 * (i % 5)) +
            ", alpha: " + alpha[i % 3] +
            ", d: " + std::to_string(0.02 * (i % 4)) +
            ", theta: 0, limits: {q: [-2.5, 2.5], qd: 2, qdd: 10, tau: 9}}\n";
  }
  yaml += "drive: [rotor_inertia, viscous, coulomb]\n";
  const std::string path = testing::UniqueTempPath("chain40.yaml");
  std::ofstream(path) << yaml;
  const RobotModel model = LoadRobotModel(path);
  const BaseParameters base = ComputeBaseParameters(model);
  EXPECT_EQ(base.rank_pivoted_qr, base.rank);
  EXPECT_EQ(base.rank_spqr, base.rank);
  EXPECT_TRUE(base.spqr_same_span);
  EXPECT_LT(base.largest_dropped_singular_value, 1e-12);
  EXPECT_GT(base.smallest_kept_singular_value, 1e-6);
  std::mt19937 rng(61);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd pi =
        model.ToVector(testing::RandomParameters(model, &rng));
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    const Eigen::MatrixXd Y = Regressor(model, q, qd, qdd);
    const Eigen::VectorXd tau = Y * pi;
    ASSERT_TRUE(testing::MatricesNear(
        BaseRegressor(base, Y) * (base.K * pi), tau, 1e-9 * tau.norm()))
        << "trial " << trial;
  }
}

}  // namespace
}  // namespace ident
