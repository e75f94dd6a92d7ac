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

// By default each end loses what the filters reach: the position filter's
// transient, the derivative's, the torque filter's, added up; a margin
// given overrides it, and the transients are still reported.
TEST(LogPreparation, DropsTheFiltersTransientsAtEachEnd) {
  const RobotModel model = testing::LoadDataset("planar2");
  const SimulatedLog sim = OpenLoopLog(model, true);
  const Eigen::Index N = sim.log.num_samples();
  PreparationOptions options;
  options.cutoff_hz = 5.0;
  options.torque_cutoff_hz = 10.0;
  const PreparedLog p = PrepareLog(sim.log, options);
  const Eigen::Index position =
      ZeroPhaseTransient(ButterworthLowPass(4, 5.0, 1000.0), N);
  const Eigen::Index torque =
      ZeroPhaseTransient(ButterworthLowPass(4, 10.0, 1000.0), N);
  EXPECT_EQ(p.transients.position_filter, position);
  EXPECT_EQ(p.transients.derivative, 2);  // positions only: derived
  EXPECT_EQ(p.transients.parallel_filter, torque);
  EXPECT_TRUE(p.margin_from_filters);
  EXPECT_EQ(p.margin, position + 2 + torque);
  EXPECT_EQ(p.kept.front(), p.margin);
  EXPECT_EQ(p.kept.back(), N - 1 - p.margin);

  options.margin = 10;
  const PreparedLog given = PrepareLog(sim.log, options);
  EXPECT_FALSE(given.margin_from_filters);
  EXPECT_EQ(given.kept.front(), 10);
  EXPECT_EQ(given.transients.total(), p.margin);
  // Savitzky-Golay's shifted windows reach half a window.
  PreparationOptions savitzky_golay;
  savitzky_golay.method = DerivativeMethod::kSavitzkyGolay;
  savitzky_golay.savitzky_golay_window = 31;
  EXPECT_EQ(PrepareLog(sim.log, savitzky_golay).margin, 15);
  // Nothing filtered or derived: nothing dropped.
  EXPECT_EQ(PrepareLog(OpenLoopLog(model, false).log, {}).margin, 0);
}

// A cut-off whose transient takes more than a quarter of the log at each
// end is refused, naming the lowest cut-off that fits; that one is
// accepted. Nothing as long as the filter's own response is built, and a
// cut-off so low that its poles round onto the unit circle is no exception.
TEST(LogPreparation, RefusesAFilterLongerThanTheLog) {
  const RobotModel model = testing::LoadDataset("planar2");
  const SimulatedLog sim = OpenLoopLog(model, false);
  for (const double cutoff : {0.1, 1e-9, 1e-300}) {
    PreparationOptions options;
    options.torque_cutoff_hz = cutoff;
    std::string message;
    try {
      PrepareLog(sim.log, options);
    } catch (const InputError& e) {
      message = e.what();
    }
    const std::string named = "the lowest --torque-cutoff the log allows is ";
    ASSERT_NE(message.find(named), std::string::npos) << message;
    const double lowest = std::stod(message.substr(message.find(named) +
                                                   named.size()));
    options.torque_cutoff_hz = lowest;
    EXPECT_NO_THROW(PrepareLog(sim.log, options)) << lowest;
    options.torque_cutoff_hz = 0.98 * lowest;
    EXPECT_THROW(PrepareLog(sim.log, options), InputError) << lowest;
  }
  // A margin does not make such a filter valid.
  PreparationOptions options;
  options.cutoff_hz = 0.1;
  options.margin = 0;
  EXPECT_THROW(PrepareLog(sim.log, options), InputError);
}

// Segments a filter's transients do not fit in are dropped like too short
// ones; the log is refused only when none fits.
TEST(LogPreparation, DropsSegmentsTheTransientsDoNotFit) {
  const RobotModel model = testing::LoadDataset("planar2");
  JointLog log = OpenLoopLog(model, false).log;
  // A gap after 600 samples: segments of 600 and 2401.
  log.t.tail(log.num_samples() - 600).array() += 0.5;
  PreparationOptions options;
  options.torque_cutoff_hz = 5.0;  // about 480 samples at 1 kHz
  const Eigen::Index transient =
      ZeroPhaseTransient(ButterworthLowPass(4, 5.0, 1000.0), 10000);
  ASSERT_GT(4 * transient, 600);
  ASSERT_LE(4 * transient, 2401);
  const PreparedSegments p = PrepareSegments(log, options);
  EXPECT_EQ(p.segments.size(), 1u);
  EXPECT_EQ(p.dropped_segments, 1);
  EXPECT_EQ(p.dropped_samples, 600);
  EXPECT_EQ(p.margin, transient);
  options.torque_cutoff_hz = 2.0;
  EXPECT_THAT([&] { PrepareSegments(log, options); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr(
                  "a quarter of the longest segment, 2401 samples")));
}

}  // namespace
}  // namespace ident
