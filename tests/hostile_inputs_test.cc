// Valid but hostile inputs: a huge constant torque offset, parameters that
// span twelve orders of magnitude. Each must give the right answer (never a
// NaN); a joint that never moves is in identification_test.cc, an hour at
// 10 kHz in benchmarks/hour_log_10khz.sh.
#include <gtest/gtest.h>

#include <cmath>

#include "ident/estimation/identification.h"
#include "ident/logs/measurement_simulation.h"
#include "tests/test_support.h"

namespace ident {
namespace {

SimulatedLog NoiseFreeLog(const RobotModel& model) {
  const JointLog trajectory =
      testing::FourierTrajectory(model, 20.0, 100.0, 5, 11);
  return SimulateMeasurements(model, *model.parameters(), trajectory, {}, {});
}

// A torque sensor biased by 1e6 N m on every joint: the offset columns take
// it, the other base parameters do not move.
TEST(HostileInputs, AHugeConstantTorqueOffsetGoesIntoTheOffsets) {
  const RobotModel model = testing::WithDrive(
      testing::LoadDataset("puma560"), DriveModel{true, true, true, true});
  SimulatedLog sim = NoiseFreeLog(model);
  constexpr double kBias = 1e6;
  sim.log.tau.array() += kBias;
  const IdentificationResult r = Identify(model, sim.log, {});
  ASSERT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
  ASSERT_TRUE(r.beta.allFinite() && r.beta_std.allFinite());
  DynamicParameters truth = *model.parameters();
  truth.drive.row(3).array() += kBias;  // fo of every joint
  const Eigen::VectorXd expected = r.base.K * model.ToVector(truth);
  for (int k = 0; k < r.base.rank; ++k) {
    // Round-off of a 1e6 bias: about 1e-16 * 1e6 in torque.
    EXPECT_NEAR(
        r.beta(k), expected(k), 1e-6 * std::max(1.0, std::abs(expected(k))))
        << r.base.combinations[k];
  }
  EXPECT_LT(r.relative_error, 1e-12);
}

// Link masses and inertias from 1e-6 (a sensor on the wrist) to 1e6: every
// base parameter comes back to within round-off of its own size.
TEST(HostileInputs, ParametersSpanningTwelveOrdersOfMagnitude) {
  RobotDescription d = testing::LoadDataset("uarm2").description();
  DynamicParameters& p = *d.parameters;
  p.links.col(0) *= 1e4;
  p.links.col(2) *= 1e-4;
  p.drive.col(0) *= 1e4;
  p.drive.col(2) *= 1e-4;
  const RobotModel model(d);
  const Eigen::VectorXd standard = model.ToVector(p);
  const double largest = standard.cwiseAbs().maxCoeff();
  const double smallest = (standard.array() != 0)
                              .select(standard.cwiseAbs().array(), largest)
                              .minCoeff();
  ASSERT_GE(largest / smallest, 1e12);
  const SimulatedLog sim = NoiseFreeLog(model);
  const IdentificationResult r = Identify(model, sim.log, {});
  ASSERT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
  ASSERT_TRUE(r.beta.allFinite() && r.beta_std.allFinite());
  const Eigen::VectorXd truth = r.base.K * standard;
  // Relative to each parameter's own size, above a floor of round-off in
  // the largest (a true zero, such as my3 here, comes back at ~1e-14).
  const double floor = 1e-15 * truth.cwiseAbs().maxCoeff();
  for (int k = 0; k < r.base.rank; ++k) {
    EXPECT_NEAR(r.beta(k), truth(k), 1e-6 * std::abs(truth(k)) + floor)
        << r.base.combinations[k] << " = " << truth(k);
  }
}

}  // namespace
}  // namespace ident
