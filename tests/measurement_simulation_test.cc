#include "ident/logs/measurement_simulation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "ident/dynamics/dynamics.h"
#include "ident/logs/signal_processing.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using testing::MatricesNear;

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(MeasurementSimulation, OpenLoopTorquesAreInverseDynamicsExactly) {
  const RobotModel model = testing::LoadDataset("puma560");
  const JointLog trajectory =
      testing::FourierTrajectory(model, 2.0, 100.0, 5, 21);
  const SimulatedLog sim = SimulateMeasurements(
      model, *model.parameters(), trajectory, SimulationOptions{}, {});
  const std::string path = testing::UniqueTempPath("open_loop.csv");
  WriteLogCsv(path, sim.log);
  const JointLog back = ReadJointLog(path, model);
  ASSERT_EQ(back.num_samples(), trajectory.num_samples());
  for (Eigen::Index k = 0; k < back.num_samples(); ++k) {
    const Eigen::VectorXd tau = InverseDynamics(model,
                                                *model.parameters(),
                                                back.q.row(k).transpose(),
                                                back.qd.row(k).transpose(),
                                                back.qdd.row(k).transpose());
    // 17 significant digits round-trip doubles exactly.
    ASSERT_TRUE(MatricesNear(back.tau.row(k).transpose(), tau, 0.0)) << k;
  }
}

TEST(MeasurementSimulation,
     ClosedLoopLogDifferentiatesBackToTheSimulatorsRates) {
  const RobotModel model = testing::LoadDataset("uarm2");
  const double rate = 1000.0;
  const JointLog trajectory =
      testing::FourierTrajectory(model, 4.0, rate, 5, 21);
  SimulationOptions options;
  options.closed_loop = true;
  options.positions_only = true;
  // Without Coulomb friction: its sign flip at each velocity reversal steps
  // qdd by fc/M (25 rad/s^2 here), which no smooth differentiator follows.
  DynamicParameters truth = *model.parameters();
  truth.drive.row(2).setZero();
  const SimulatedLog sim =
      SimulateMeasurements(model, truth, trajectory, options, {});
  const std::string path = testing::UniqueTempPath("closed_loop.csv");
  WriteLogCsv(path, sim.log);
  const JointLog back = ReadJointLog(path, model);
  ASSERT_FALSE(back.has_velocity);
  // Filter at 20 Hz, differentiate twice, compare away from the ends.
  const LowPassFilter f = ButterworthLowPass(4, 20.0, rate);
  const Eigen::MatrixXd q = ZeroPhaseFilter(f, back.q);
  const Eigen::MatrixXd qd = CentralDifference(q, 1.0 / rate);
  const Eigen::MatrixXd qdd = CentralDifference(qd, 1.0 / rate);
  const Eigen::Index margin = 100, rows = back.num_samples() - 2 * margin;
  const double qd_scale = sim.truth.qd.cwiseAbs().maxCoeff();
  const double qdd_scale = sim.truth.qdd.cwiseAbs().maxCoeff();
  // Stated tolerances: 1e-4 of the largest rate, 1e-2 of the largest
  // acceleration (the held torque makes qdd step at every sample).
  EXPECT_LT((qd - sim.truth.qd).middleRows(margin, rows).cwiseAbs().maxCoeff(),
            1e-4 * qd_scale);
  EXPECT_LT(
      (qdd - sim.truth.qdd).middleRows(margin, rows).cwiseAbs().maxCoeff(),
      1e-2 * qdd_scale);
  // The controller tracks: errors small against the motion.
  EXPECT_LT((sim.truth.q - trajectory.q).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(MeasurementSimulation, ModelMismatchShowsAsTrackingError) {
  const RobotModel model = testing::LoadDataset("panda");
  const JointLog trajectory =
      testing::FourierTrajectory(model, 2.0, 500.0, 5, 21);
  SimulationOptions options;
  options.closed_loop = true;
  DynamicParameters nominal = *model.parameters();
  nominal.links *= 0.7;
  options.nominal = nominal;
  const SimulatedLog mismatched =
      SimulateMeasurements(model, *model.parameters(), trajectory, options, {});
  options.nominal.reset();
  const SimulatedLog matched =
      SimulateMeasurements(model, *model.parameters(), trajectory, options, {});
  const double e_mismatch =
      (mismatched.truth.q - trajectory.q).cwiseAbs().maxCoeff();
  const double e_match = (matched.truth.q - trajectory.q).cwiseAbs().maxCoeff();
  EXPECT_GT(e_mismatch, 10 * e_match);
  EXPECT_LT(e_mismatch, 0.1);
}

TEST(MeasurementSimulation, NoiseHasTheRequestedStatistics) {
  const RobotModel model = testing::LoadDataset("planar2");
  const JointLog trajectory =
      testing::FourierTrajectory(model, 20.0, 1000.0, 5, 21);
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::Vector2d(0.5, 0.05);
  noise.position_sigma = Eigen::Vector2d(1e-3, 1e-3);
  noise.encoder_step = Eigen::Vector2d::Constant(2 * M_PI / 4096);
  const SimulatedLog sim = SimulateMeasurements(
      model, *model.parameters(), trajectory, SimulationOptions{}, noise);
  const Eigen::MatrixXd e = sim.log.tau - sim.truth.tau;
  const double N = static_cast<double>(e.rows());
  for (int i = 0; i < 2; ++i) {
    const double sd = std::sqrt(e.col(i).squaredNorm() / N);
    EXPECT_NEAR(sd / noise.torque_sigma(i), 1.0, 0.03) << "joint " << i + 1;
    EXPECT_NEAR(e.col(i).mean(), 0.0, 4 * noise.torque_sigma(i) / std::sqrt(N));
  }
  // Quantised positions are whole counts.
  const Eigen::ArrayXXd counts = sim.log.q.array() / noise.encoder_step(0);
  EXPECT_LT((counts - counts.round()).abs().maxCoeff(), 1e-6);
}

TEST(MeasurementSimulation, OutliersAreCountedAndSized) {
  const RobotModel model = testing::LoadDataset("planar2");
  const JointLog trajectory =
      testing::FourierTrajectory(model, 10.0, 1000.0, 5, 21);
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::Vector2d(0.1, 0.1);
  noise.outlier_fraction = 0.05;
  noise.outlier_size = 20;
  const SimulatedLog sim = SimulateMeasurements(
      model, *model.parameters(), trajectory, SimulationOptions{}, noise);
  const double N = static_cast<double>(trajectory.num_samples());
  EXPECT_NEAR(sim.num_outliers / N, 0.05, 0.01);
  const Eigen::ArrayXd e = (sim.log.tau - sim.truth.tau).col(0).array().abs();
  EXPECT_NEAR((e > 1.0).count(), sim.num_outliers, 2);  // 10 sigma apart
}

TEST(MeasurementSimulation, SameSeedSameBytesAndLoggingBelowTheSimulationRate) {
  const RobotModel model = testing::LoadDataset("uarm2");
  const JointLog trajectory =
      testing::FourierTrajectory(model, 1.0, 1000.0, 5, 21);
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::Vector3d::Constant(0.01);
  SimulationOptions options;
  options.log_every = 4;
  std::vector<std::string> files;
  for (const std::uint32_t seed : {7u, 7u, 8u}) {
    options.seed = seed;
    const SimulatedLog sim = SimulateMeasurements(
        model, *model.parameters(), trajectory, options, noise);
    EXPECT_EQ(sim.log.num_samples(), 251);  // 1001 rows, every 4th
    files.push_back(testing::UniqueTempPath(
        "seed" + std::to_string(files.size()) + ".csv"));
    WriteLogCsv(files.back(), sim.log);
  }
  EXPECT_EQ(Slurp(files[0]), Slurp(files[1]));
  EXPECT_NE(Slurp(files[0]), Slurp(files[2]));
}

TEST(MeasurementSimulation, TrajectoryWithoutRatesIsAnError) {
  const RobotModel model = testing::LoadDataset("planar2");
  JointLog positions = testing::FourierTrajectory(model, 1.0, 100.0, 5, 21);
  positions.has_velocity = positions.has_acceleration = false;
  EXPECT_THAT(
      [&] {
        SimulateMeasurements(model, *model.parameters(), positions, {}, {});
      },
      ::testing::ThrowsMessage<InputError>(
          ::testing::HasSubstr("trajectory: expected columns qd1..qd2")));
}

}  // namespace
}  // namespace ident
