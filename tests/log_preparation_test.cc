#include "ident/log_preparation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ident/measurement_simulation.h"
#include "ident/regressor.h"
#include "tests/test_support.h"

namespace ident {
namespace {

// Open-loop log of a multi-sine motion at 1 kHz.
SimulatedLog OpenLoopLog(const RobotModel& model, bool positions_only) {
  const int n = model.num_joints();
  const Eigen::Index N = 3001;
  JointLog t;
  t.t.resize(N);
  t.q.resize(N, n);
  t.qd.resize(N, n);
  t.qdd.resize(N, n);
  t.has_velocity = t.has_acceleration = true;
  for (Eigen::Index k = 0; k < N; ++k) {
    t.t(k) = 1e-3 * k;
    for (int i = 0; i < n; ++i) {
      const double w = 2 * M_PI * (0.4 + 0.15 * i);
      t.q(k, i) = 0.6 * std::sin(w * t.t(k) + i);
      t.qd(k, i) = 0.6 * w * std::cos(w * t.t(k) + i);
      t.qdd(k, i) = -0.6 * w * w * std::sin(w * t.t(k) + i);
    }
  }
  SimulationOptions options;
  options.positions_only = positions_only;
  return SimulateMeasurements(model, *model.parameters(), t, options, {});
}

Eigen::MatrixXd Stack(const Eigen::MatrixXd& per_sample) {
  Eigen::MatrixXd s(per_sample.size(), 1);
  for (Eigen::Index k = 0; k < per_sample.rows(); ++k) {
    s.middleRows(k * per_sample.cols(), per_sample.cols()) =
        per_sample.row(k).transpose();
  }
  return s;
}

TEST(LogPreparation, ParallelFilteringKeepsTauEqualToWTimesPi) {
  const RobotModel model = testing::LoadDataset("puma560");
  const SimulatedLog sim = OpenLoopLog(model, false);
  PreparationOptions options;
  options.decimation = 10;
  options.margin = 50;
  const PreparedLog p = PrepareLog(sim.log, options);
  ASSERT_TRUE(p.decimation_filter.has_value());
  const Eigen::MatrixXd W =
      ObservationMatrix(model, p.log.q, p.log.qd, p.log.qdd);
  const Eigen::MatrixXd W_kept = ParallelFilterAndSelect(p, 6, W);
  const Eigen::MatrixXd tau_kept =
      ParallelFilterAndSelect(p, 6, Stack(p.log.tau));
  EXPECT_EQ(W_kept.rows(), 6 * static_cast<Eigen::Index>(p.kept.size()));
  const Eigen::VectorXd pi = model.ToVector(*model.parameters());
  const double error = (W_kept * pi - tau_kept).norm() / tau_kept.norm();
  EXPECT_LT(error, 1e-12);
}

TEST(LogPreparation, RatesDerivedFromFilteredPositionsPredictTheTorques) {
  const RobotModel model = testing::LoadDataset("uarm2");
  const SimulatedLog sim = OpenLoopLog(model, true);
  for (const DerivativeMethod method : {DerivativeMethod::kCentralDifference,
                                        DerivativeMethod::kSavitzkyGolay}) {
    PreparationOptions options;
    options.cutoff_hz = 20;
    options.method = method;
    options.margin = 100;
    options.decimation = 5;
    // Near a velocity reversal the derived sign(qd) may flip a sample early
    // or late, a Coulomb-sized torque error: leave those samples out.
    options.min_speed = 0.05;
    const PreparedLog p = PrepareLog(sim.log, options);
    const Eigen::MatrixXd W =
        ObservationMatrix(model, p.log.q, p.log.qd, p.log.qdd);
    const Eigen::MatrixXd W_kept = ParallelFilterAndSelect(p, 3, W);
    const Eigen::MatrixXd tau_kept =
        ParallelFilterAndSelect(p, 3, Stack(p.log.tau));
    const Eigen::VectorXd pi = model.ToVector(*model.parameters());
    // The derivatives of filtered positions are close, not exact.
    EXPECT_LT((W_kept * pi - tau_kept).norm() / tau_kept.norm(), 1e-3);
  }
}

TEST(LogPreparation, DropsSlowSamplesAndTheMargins) {
  const RobotModel model = testing::LoadDataset("planar2");
  const SimulatedLog sim = OpenLoopLog(model, false);
  PreparationOptions options;
  options.min_speed = 0.5;
  options.margin = 200;
  const PreparedLog p = PrepareLog(sim.log, options);
  ASSERT_FALSE(p.kept.empty());
  EXPECT_GE(p.kept.front(), 200);
  EXPECT_LT(p.kept.back(), sim.log.num_samples() - 200);
  for (const Eigen::Index k : p.kept) {
    ASSERT_GE(p.log.qd.row(k).cwiseAbs().minCoeff(), 0.5);
  }
  EXPECT_LT(p.kept.size(), static_cast<size_t>(sim.log.num_samples() - 400));
}

TEST(LogPreparation, NonUniformTimeIsAnError) {
  const RobotModel model = testing::LoadDataset("planar2");
  SimulatedLog sim = OpenLoopLog(model, false);
  sim.log.t(100) += 4e-4;
  EXPECT_THAT([&] { PrepareLog(sim.log, {}); },
              ::testing::ThrowsMessage<InputError>(
                  ::testing::HasSubstr("expected a uniform time step")));
}

}  // namespace
}  // namespace ident
