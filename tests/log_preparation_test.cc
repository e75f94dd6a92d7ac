#include "ident/logs/log_preparation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ident/dynamics/regressor.h"
#include "ident/logs/measurement_simulation.h"
#include "tests/test_support.h"

namespace ident {
namespace {

// Open-loop log of a Fourier trajectory at 1 kHz for 3 s.
SimulatedLog OpenLoopLog(const RobotModel& model, bool positions_only) {
  SimulationOptions options;
  options.positions_only = positions_only;
  return SimulateMeasurements(
      model,
      *model.parameters(),
      testing::FourierTrajectory(model, 3.0, 1000.0, 5, 21),
      options,
      {});
}

Eigen::MatrixXd Stack(const Eigen::MatrixXd& per_sample) {
  Eigen::MatrixXd s(per_sample.size(), 1);
  for (Eigen::Index k = 0; k < per_sample.rows(); ++k) {
    s.middleRows(k * per_sample.cols(), per_sample.cols()) =
        per_sample.row(k).transpose();
  }
  return s;
}

// |W pi - tau| / |tau| over the kept rows, W and tau filtered in parallel.
double KeptRelativeError(const RobotModel& model,
                         const PreparedLog& p,
                         size_t* kept_rows) {
  const int n = model.num_joints();
  const Eigen::MatrixXd W =
      ObservationMatrix(model, p.log.q, p.log.qd, p.log.qdd);
  const Eigen::MatrixXd tau = Stack(p.log.tau);
  // Sample s's rows of a stack, written as the filter asks for them.
  const auto rows_of = [n](const Eigen::MatrixXd& stack) {
    return [&stack, n](Eigen::Index s, Eigen::Ref<Eigen::MatrixXd> rows,
                       int) { rows = stack.middleRows(s * n, n); };
  };
  const Eigen::MatrixXd W_kept =
      ParallelFilteredRows(p, n, W.cols(), rows_of(W));
  const Eigen::MatrixXd tau_kept = ParallelFilteredRows(p, n, 1, rows_of(tau));
  *kept_rows = static_cast<size_t>(W_kept.rows());
  const Eigen::VectorXd pi = model.ToVector(*model.parameters());
  return (W_kept * pi - tau_kept).norm() / tau_kept.norm();
}

TEST(LogPreparation, ParallelFilteringKeepsTauEqualToWTimesPi) {
  const RobotModel model = testing::LoadDataset("puma560");
  const SimulatedLog sim = OpenLoopLog(model, false);
  PreparationOptions options;
  options.decimation = 10;
  options.margin = 50;
  const PreparedLog p = PrepareLog(sim.log, options);
  ASSERT_TRUE(p.parallel_filter.has_value());
  size_t rows = 0;
  EXPECT_LT(KeptRelativeError(model, p, &rows), 1e-12);
  EXPECT_EQ(rows, 6 * p.kept.size());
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
    size_t rows = 0;
    // The derivatives of filtered positions are close, not exact.
    EXPECT_LT(KeptRelativeError(model, p, &rows), 1e-3);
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

TEST(LogPreparation, NonUniformTimeIsAnErrorWhereAFilterNeedsAGrid) {
  const RobotModel model = testing::LoadDataset("planar2");
  SimulatedLog sim = OpenLoopLog(model, false);
  sim.log.t(100) += 4e-4;
  // A filter needs a uniform step.
  PreparationOptions filtered;
  filtered.cutoff_hz = 5.0;
  EXPECT_THAT([&] { PrepareLog(sim.log, filtered); },
              ::testing::ThrowsMessage<InputError>(
                  ::testing::HasSubstr("expected a uniform time step")));
  // Without one the samples are kept as logged.
  EXPECT_EQ(PrepareLog(sim.log, {}).kept.size(),
            static_cast<size_t>(sim.log.num_samples()));
}

}  // namespace
}  // namespace ident
