#include "ident/logs/log_checks.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "ident/estimation/identification.h"
#include "ident/logs/measurement_simulation.h"
#include "ident/support/error.h"
#include "reports/identification_report.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

SimulatedLog NoisyLog(const RobotModel& model,
                      double tau_sigma,
                      std::uint32_t seed,
                      double seconds = 10.0) {
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::VectorXd::Constant(model.num_joints(), tau_sigma);
  SimulationOptions options;
  options.seed = seed;
  return SimulateMeasurements(
      model,
      *model.parameters(),
      testing::FourierTrajectory(model, seconds, 100.0, 5, 11),
      options,
      noise);
}

std::string Refusal(const RobotModel& model,
                    const std::vector<const JointLog*>& logs,
                    const std::vector<std::string>& names) {
  try {
    CheckLogs(model, logs, names);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A log in degrees goes far past the joint limits: refused, naming the
// joint, the time and the cause; positions within half a range beyond
// the limits (an arm parked a little past a soft limit) are kept.
TEST(LogChecks, PositionsInDegreesAreRefused) {
  const RobotModel model = testing::LoadDataset("puma560");
  JointLog log = NoisyLog(model, 0.5, 1).log;
  EXPECT_EQ(Refusal(model, {&log}, {"log.csv"}), "");
  JointLog degrees = log;
  degrees.q *= 180.0 / M_PI;
  degrees.qd *= 180.0 / M_PI;
  degrees.qdd *= 180.0 / M_PI;
  const std::string message = Refusal(model, {&degrees}, {"log.csv"});
  EXPECT_THAT(message, HasSubstr("log.csv: joint '"));
  EXPECT_THAT(message, HasSubstr("by at most half their range"));
  EXPECT_THAT(message, HasSubstr("--degrees"));
  // Just inside half a range past the upper limit of joint 1.
  const JointLimits& l = model.joint(0).limits;
  JointLog beyond = log;
  beyond.q(10, 0) = l.q_max + 0.49 * (l.q_max - l.q_min);
  EXPECT_EQ(Refusal(model, {&beyond}, {"log.csv"}), "");
  beyond.q(10, 0) = l.q_max + 0.51 * (l.q_max - l.q_min);
  EXPECT_THAT(Refusal(model, {&beyond}, {"log.csv"}), HasSubstr("t = 0.1 s"));
}

// Velocities in other units than the positions: refused with the factor;
// not where the rates are derived (the logged ones are unused).
TEST(LogChecks, VelocitiesInOtherUnitsAreRefused) {
  const RobotModel model = testing::LoadDataset("panda");
  JointLog log = NoisyLog(model, 0.2, 2).log;
  for (const double factor : {180.0 / M_PI, M_PI / 180.0, 1000.0, 1e-3}) {
    JointLog other = log;
    other.qd *= factor;
    EXPECT_THAT(Refusal(model, {&other}, {"run.csv"}),
                HasSubstr("expected velocities equal to the positions' rate"))
        << factor;
    LogChecks checks(model, "run.csv");
    checks.Add(other);
    EXPECT_NO_THROW(checks.Finish(false));
  }
  // The velocities as logged, noisy: accepted.
  MeasurementNoise noise;
  noise.position_sigma = Eigen::VectorXd::Constant(7, 1e-4);
  SimulationOptions options;
  const JointLog noisy =
      SimulateMeasurements(model,
                           *model.parameters(),
                           testing::FourierTrajectory(model, 10, 1000, 5, 3),
                           options,
                           noise)
          .log;
  EXPECT_EQ(Refusal(model, {&noisy}, {"run.csv"}), "");
}

// The same samples twice (the same file, a copy, or the same samples on
// another clock) would halve the variance: refused, naming both.
TEST(LogChecks, TheSameSamplesTwiceAreRefused) {
  const RobotModel model = testing::LoadDataset("uarm2");
  const JointLog a = NoisyLog(model, 0.002, 1).log;
  const JointLog b = NoisyLog(model, 0.002, 2).log;
  EXPECT_EQ(Refusal(model, {&a, &b}, {"a.csv", "b.csv"}), "");
  JointLog shifted = a;
  shifted.t.array() += 100.0;
  EXPECT_THAT(Refusal(model, {&a, &b, &shifted}, {"a.csv", "b.csv", "c.csv"}),
              HasSubstr("c.csv: expected a log other than a.csv"));
  IdentificationOptions options;
  EXPECT_THAT([&] { Identify(model, {a, a}, options); },
              ThrowsMessage<InputError>(
                  HasSubstr("log 2: expected a log other than log 1")));
}

// Streamed block by block or whole, a log gives the same fingerprint and
// noise; both paths refuse a repeat and report the log's own noise.
TEST(LogChecks, BlocksDoNotChangeWhatIsChecked) {
  const RobotModel model = testing::LoadDataset("puma560");
  const JointLog log = NoisyLog(model, 0.5, 3).log;
  LogChecks whole(model, "whole");
  whole.Add(log);
  LogChecks blocks(model, "blocks");
  for (Eigen::Index first = 0; first < log.num_samples(); first += 37) {
    const Eigen::Index count = std::min<Eigen::Index>(37, log.num_samples() - first);
    JointLog part;
    part.t = log.t.segment(first, count);
    part.q = log.q.middleRows(first, count);
    part.qd = log.qd.middleRows(first, count);
    part.qdd = log.qdd.middleRows(first, count);
    part.tau = log.tau.middleRows(first, count);
    part.has_velocity = part.has_acceleration = part.has_torque = true;
    blocks.Add(part);
  }
  EXPECT_EQ(whole.fingerprint(), blocks.fingerprint());
  EXPECT_TRUE(testing::MatricesNear(whole.TorqueNoise(), blocks.TorqueNoise(), 1e-12));

  const std::string path = testing::UniqueTempPath("checked.csv");
  WriteLogCsv(path, log);
  IdentificationOptions options;
  EXPECT_THAT([&] {
    IdentifyStreaming(model, std::vector<std::string>{path, path},
                      LogFormat{}, options);
  }, ThrowsMessage<InputError>(HasSubstr("expected a log other than")));
  const IdentificationResult streamed =
      IdentifyStreaming(model, path, LogFormat{}, options);
  const IdentificationResult in_memory = Identify(model, log, options);
  EXPECT_TRUE(testing::MatricesNear(streamed.log_torque_noise,
                                    in_memory.log_torque_noise, 1e-9));
  std::filesystem::remove(path);
}

// The noise the torques show of themselves is the simulated one, also on
// an arm whose Coulomb friction steps at every reversal, and through a
// torque low-pass (scaled by what the filter leaves of white noise).
TEST(LogChecks, TorqueNoiseIsTheNoiseOfTheLog) {
  for (const std::string name : {"puma560", "panda", "uarm2"}) {
    const RobotModel model = testing::LoadDataset(name);
    const double sigma = name == "uarm2" ? 0.002 : 0.5;
    const JointLog log = NoisyLog(model, sigma, 4, 40.0).log;
    LogChecks checks(model, name);
    checks.Add(log);
    for (Eigen::Index j = 0; j < checks.TorqueNoise().size(); ++j) {
      EXPECT_NEAR(checks.TorqueNoise()(j), sigma, 0.1 * sigma)
          << name << ", joint " << j + 1;
    }
    IdentificationOptions options;
    options.preparation.torque_cutoff_hz = 5.0;
    const IdentificationResult r = Identify(model, log, options);
    for (Eigen::Index j = 0; j < r.residual_rms.size(); ++j) {
      EXPECT_NEAR(r.residual_rms(j) / r.log_torque_noise(j), 1.0, 0.2)
          << name << ", joint " << j + 1;
    }
  }
}

// Identified with the structure it was simulated with, the residuals are
// the log's own noise; with gravity tilted by 20 degrees in the model (a
// structure the base parameters cannot absorb), they are far above it and
// the summary says that the model does not explain the log.
TEST(LogChecks, TheSummarySaysWhenTheModelDoesNotExplainTheLog) {
  const RobotModel truth = testing::LoadDataset("panda");
  const JointLog log = NoisyLog(truth, 0.05, 5).log;
  const double tilt = 20.0 * M_PI / 180.0;
  const RobotModel tilted = testing::WithGravity(
      truth, 9.81 * Eigen::Vector3d(std::sin(tilt), 0, -std::cos(tilt)));
  for (const RobotModel* model : {&truth, &tilted}) {
    const IdentificationResult r = Identify(*model, log, {});
    ASSERT_EQ(r.termination_type, TerminationType::kConverged);
    const double worst =
        r.residual_rms.cwiseQuotient(r.log_torque_noise).maxCoeff();
    const std::string summary =
        IdentificationSummary(IdentificationReport(*model, {"log.csv"}, r, {}));
    if (model == &truth) {
      EXPECT_LT(worst, 1.2);
      EXPECT_THAT(summary, ::testing::Not(HasSubstr("model error")));
    } else {
      EXPECT_GT(worst, 3.0);
      EXPECT_THAT(summary, HasSubstr("the model does not explain the log"));
    }
  }
}

}  // namespace
}  // namespace ident
