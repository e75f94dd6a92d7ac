#include "ident/logs/log_format.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "ident/estimation/identification.h"
#include "ident/logs/log_reader.h"
#include "ident/logs/measurement_simulation.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = testing::UniqueTempPath(name);
  std::ofstream(path) << text;
  return path;
}

// A noisy PUMA 560 log (6 joints, like a UR arm) with exact rates.
SimulatedLog NoisyLog(const RobotModel& model) {
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::VectorXd::Constant(model.num_joints(), 0.5);
  return SimulateMeasurements(
      model,
      *model.parameters(),
      testing::FourierTrajectory(model, 20.0, 100.0, 5, 11),
      {},
      noise);
}

// Largest |beta - truth| / std over the base parameters.
double WorstZ(const RobotModel& model, const IdentificationResult& r) {
  const Eigen::VectorXd truth = r.base.K * model.ToVector(*model.parameters());
  return ((r.beta - truth).array() / r.beta_std.array()).abs().maxCoeff();
}

std::string Row(std::initializer_list<Eigen::RowVectorXd> parts) {
  std::ostringstream out;
  out.precision(17);
  bool first = true;
  for (const Eigen::RowVectorXd& p : parts) {
    for (Eigen::Index i = 0; i < p.size(); ++i) {
      out << (first ? "" : ",") << p(i);
      first = false;
    }
  }
  return out.str() + "\n";
}

class LogFormats : public ::testing::Test {
 protected:
  RobotModel model_ = testing::LoadDataset("puma560");
  SimulatedLog sim_ = NoisyLog(model_);
  IdentificationResult reference_ = Identify(model_, sim_.log, {});
};

TEST_F(LogFormats, UrRtdeHeaderlessCurrentsWithTorqueConstants) {
  // 31 columns: t, q, qd, actual currents, target currents, target torques.
  const int n = 6;
  Eigen::RowVectorXd k(n);
  k << 0.11, 0.12, 0.09, 0.13, 0.07, 0.08;  // N m/A, motor side
  const Eigen::MatrixXd Nq = model_.motor_from_joint();
  std::string text;
  const JointLog& log = sim_.log;
  for (Eigen::Index s = 0; s < log.num_samples(); ++s) {
    // tau_joint = Nq^T tau_motor, tau_motor = k i.
    const Eigen::RowVectorXd tau_motor =
        log.tau.row(s) * Nq.inverse();
    const Eigen::RowVectorXd current = tau_motor.array() / k.array();
    text += Row({Eigen::RowVectorXd::Constant(1, 1000.0 + log.t(s)),
                 log.q.row(s),
                 log.qd.row(s),
                 current,
                 1.01 * current,
                 sim_.truth.tau.row(s)});
  }
  const std::string path = Write("ur.csv", text);
  LogFormat format = LoadLogFormat("ur-rtde", n);
  format.torque_constants.assign(k.data(), k.data() + n);
  const JointLog read = ReadJointLog(path, model_, format);
  ASSERT_FALSE(read.has_acceleration);  // UR logs no qdd: derived
  IdentificationOptions options;
  options.preparation.derive_rates = true;
  const IdentificationResult r = Identify(model_, read, options);
  ASSERT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
  // The currents came back as the logged torques: same estimate as the
  // default-format log prepared alike, and the truth within 3 sigma
  // (the derived rates only add a small error).
  EXPECT_TRUE(testing::MatricesNear(
      read.tau, sim_.log.tau, 1e-12 * sim_.log.tau.cwiseAbs().maxCoeff()));
  EXPECT_LT(WorstZ(model_, r), 3.5);
  // Without torque constants a log of currents is refused.
  EXPECT_THAT([&] { ReadJointLog(path, model_, LoadLogFormat("ur-rtde", n)); },
              ThrowsMessage<InputError>(HasSubstr(
                  "the log gives currents: expected torque constants")));
}

TEST_F(LogFormats, RosJointStatesInAnotherJointOrder) {
  // rostopic echo -p: %time in ns, names per row, joints in another order.
  const std::vector<int> order = {2, 0, 1, 5, 3, 4};  // model joint of col i
  std::string text = "%time,field.header.seq,field.header.stamp,"
                     "field.header.frame_id";
  for (const char* kind : {"name", "position", "velocity", "effort"}) {
    for (int i = 0; i < 6; ++i) text += ",field." + std::string(kind) + std::to_string(i);
  }
  text += "\n";
  const JointLog& log = sim_.log;
  for (Eigen::Index s = 0; s < log.num_samples(); ++s) {
    const long long ns = 1700000000000000000LL + 10000000LL * s;
    text += std::to_string(ns) + "," + std::to_string(s) + "," +
            std::to_string(ns) + ",";
    for (int i = 0; i < 6; ++i) text += ",j" + std::to_string(order[i] + 1);
    std::ostringstream v;
    v.precision(17);
    for (const Eigen::MatrixXd* m : {&log.q, &log.qd, &log.tau}) {
      for (int i = 0; i < 6; ++i) v << "," << (*m)(s, order[i]);
    }
    text += v.str() + "\n";
  }
  const std::string path = Write("joint_states.csv", text);
  const JointLog read =
      ReadJointLog(path, model_, LoadLogFormat("ros-joint-states", 6));
  // Nanosecond stamps since 2023 kept exactly: 10 ms steps from 0.
  EXPECT_NEAR(read.t(1), 0.01, 1e-15);
  EXPECT_TRUE(read.q == log.q);
  EXPECT_TRUE(read.tau == log.tau);
  IdentificationOptions options;
  options.preparation.derive_rates = true;
  const IdentificationResult r = Identify(model_, read, options);
  ASSERT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
  EXPECT_LT(WorstZ(model_, r), 3.5);
  // A joint name the model does not have is named.
  std::string bad = text;
  bad.replace(bad.find(",j3,"), 4, ",elbow,");
  EXPECT_THAT(
      [&] {
        ReadJointLog(Write("bad_names.csv", bad),
                     model_,
                     LoadLogFormat("ros-joint-states", 6));
      },
      ThrowsMessage<InputError>(HasSubstr(
          "column 'field.name0': expected a joint of model 'puma560'")));
}

TEST_F(LogFormats, AFormatFileWithIndicesScalesAndDegrees) {
  // Headerless: tau in mN m first, then t, then q in degrees.
  std::string text;
  const JointLog& log = sim_.log;
  for (Eigen::Index s = 0; s < log.num_samples(); ++s) {
    text += Row({1000.0 * log.tau.row(s),
                 Eigen::RowVectorXd::Constant(1, log.t(s)),
                 (180.0 / M_PI) * log.q.row(s),
                 (180.0 / M_PI) * log.qd.row(s),
                 (180.0 / M_PI) * log.qdd.row(s)});
  }
  const std::string path = Write("custom.csv", text);
  const std::string format_path = Write("format.yaml",
                                        "time: [6]\n"
                                        "position: [7, 8, 9, 10, 11, 12]\n"
                                        "velocity: [13, 14, 15, 16, 17, 18]\n"
                                        "acceleration: null\n"
                                        "torque: [0, 1, 2, 3, 4, 5]\n"
                                        "scale: {torque: 0.001}\n"
                                        "degrees: true\n"
                                        "ignore_unknown_columns: true\n");
  // Without names for the columns the file cannot be read.
  EXPECT_THAT([&] { ReadJointLog(path, model_, LoadLogFormat(format_path, 6)); },
              ThrowsMessage<InputError>(HasSubstr(
                  "a file without a header needs a log format that names "
                  "its columns")));
  std::string names = "columns: [";
  for (int c = 0; c < 25; ++c) names += (c ? ", c" : "c") + std::to_string(c);
  names += "]\n";
  std::ofstream(format_path, std::ios::app) << names;
  const JointLog read =
      ReadJointLog(path, model_, LoadLogFormat(format_path, 6));
  EXPECT_FALSE(read.has_acceleration);
  EXPECT_TRUE(testing::MatricesNear(read.q, log.q, 1e-12));
  EXPECT_TRUE(testing::MatricesNear(read.qd, log.qd, 1e-12));
  EXPECT_TRUE(testing::MatricesNear(read.tau, log.tau, 1e-9));
}

TEST_F(LogFormats, FrankaPresetFindsItsSpelling) {
  const RobotModel panda = testing::LoadDataset("panda");
  std::string text = "time";
  for (const char* kind : {"q_", "dq_", "tau_J_"}) {
    for (int i = 1; i <= 7; ++i) text += "," + std::string(kind) + std::to_string(i);
  }
  text += ",O_T_EE0\n0,1,2,3,4,5,6,7,1,2,3,4,5,6,7,1,2,3,4,5,6,7,9\n"
          "0.001,1,2,3,4,5,6,7,1,2,3,4,5,6,7,1,2,3,4,5,6,7,9\n";
  const JointLog read =
      ReadJointLog(Write("franka.csv", text), panda, LoadLogFormat("franka", 7));
  EXPECT_TRUE(read.has_velocity && read.has_torque && !read.has_acceleration);
  EXPECT_EQ(read.q(0, 6), 7);
}

TEST(LogFormat, BadFormatsAreNamed) {
  EXPECT_THAT([] { LoadLogFormat("kuka", 6); },
              ThrowsMessage<InputError>(HasSubstr(
                  "expected a preset (ur-rtde, ros-joint-states, franka) or "
                  "a YAML file, got 'kuka'")));
  const std::string twice = Write("twice.yaml", "time: t\ntime: s\n");
  EXPECT_THAT([&] { LoadLogFormat(twice, 6); },
              ThrowsMessage<InputError>(
                  HasSubstr(":2: time: expected each key once in a map")));
  const std::string unknown = Write("unknown.yaml", "tme: t\n");
  EXPECT_THAT([&] { LoadLogFormat(unknown, 6); },
              ThrowsMessage<InputError>(HasSubstr("got unknown field 'tme'")));
}

// A format file's own torque columns win over its preset's currents, and
// naming both is refused (one was taken silently before).
TEST(LogFormat, TheFilesTorqueColumnsWinOverThePresetsCurrents) {
  const LogFormat torques = LoadLogFormat(
      Write("torques.yaml", "preset: ur-rtde\ntorque: target_moment_{i0}\n"),
      6);
  EXPECT_TRUE(torques.current_pattern.empty());
  EXPECT_EQ(torques.torque_pattern, "target_moment_{i0}");
  EXPECT_FALSE(LoadLogFormat("ur-rtde", 6).current_pattern.empty());
  EXPECT_THAT(
      [&] {
        LoadLogFormat(Write("both.yaml", "torque: tau{i}\ncurrent: i{i}\n"),
                      6);
      },
      ThrowsMessage<InputError>(
          HasSubstr("current: expected torque or current columns, got both")));
}

}  // namespace
}  // namespace ident
