#include "ident/estimation/payload.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include "ident/dynamics/dynamics.h"
#include "ident/dynamics/regressor.h"
#include "ident/logs/measurement_simulation.h"
#include "ident/model/model_file.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using ::testing::HasSubstr;

// A body of mass m with its centre of mass at c (flange frame) and the
// inertia of a solid box of sides (a, b, d) about it, turned by `rpy`.
Vector10d Payload(double m,
                  const Eigen::Vector3d& c,
                  const Eigen::Vector3d& sides,
                  const Eigen::Vector3d& rpy) {
  const Eigen::Vector3d s2 = sides.cwiseProduct(sides);
  const Eigen::Matrix3d box =
      m / 12.0 *
      Eigen::Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y())
          .asDiagonal();
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  return LinkParametersFromCom(m, c, R * box * R.transpose());
}

// The robot's parameters with the payload added to its last link.
DynamicParameters Loaded(const RobotModel& model, const Vector10d& payload) {
  DynamicParameters p = *model.parameters();
  p.links.col(model.num_joints() - 1) += PayloadToCarrier(model) * payload;
  return p;
}

// The model with every parameter scaled (a wrong model of the robot).
RobotModel Scaled(const RobotModel& model, double factor) {
  RobotDescription d = model.description();
  d.parameters->links *= factor;
  d.parameters->drive *= factor;
  return RobotModel(d);
}

JointLog Simulate(const RobotModel& model,
                  const DynamicParameters& truth,
                  double tau_sigma,
                  std::uint32_t seed,
                  std::uint32_t trajectory_seed = 11) {
  const JointLog trajectory =
      testing::FourierTrajectory(model, 20.0, 100.0, 5, trajectory_seed);
  SimulationOptions options;
  options.seed = seed;
  MeasurementNoise noise;
  if (tau_sigma > 0) {
    noise.torque_sigma = Eigen::VectorXd::Constant(model.num_joints(), tau_sigma);
  }
  return SimulateMeasurements(model, truth, trajectory, options, noise).log;
}

std::vector<Vector10d> Payloads() {
  return {Payload(0.5, {0.01, -0.02, 0.04}, {0.05, 0.08, 0.06}, {0, 0, 0.3}),
          Payload(1.5, {0.03, 0.02, 0.08}, {0.1, 0.06, 0.12}, {0.2, 0, 0}),
          Payload(3.0, {-0.02, 0.05, 0.1}, {0.15, 0.1, 0.1}, {0, 0.4, 0.1}),
          Payload(5.0, {0.04, 0.0, 0.12}, {0.2, 0.12, 0.15}, {0.1, 0.2, 0.3})};
}

TEST(PayloadToCarrier, GivesTheTorqueTheLoadAddsByNewtonEuler) {
  // With a tool frame that is not the identity, so that the map is not.
  RobotDescription d = testing::LoadDataset("panda").description();
  d.tool = Eigen::Translation3d(0.01, -0.02, 0.107) *
           Eigen::AngleAxisd(-M_PI / 4, Eigen::Vector3d::UnitZ());
  const RobotModel model(d);
  const Matrix10d T = PayloadToCarrier(model);
  const Vector10d payload = Payloads()[2];
  const DynamicParameters loaded = Loaded(model, payload);
  std::mt19937 rng(3);
  Eigen::VectorXd q, qd, qdd;
  for (int trial = 0; trial < 50; ++trial) {
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    const Eigen::VectorXd added =
        InverseDynamics(model, loaded, q, qd, qdd) -
        InverseDynamics(model, *model.parameters(), q, qd, qdd);
    const Eigen::MatrixXd Y = Regressor(model, q, qd, qdd);
    const int n = model.num_joints();
    EXPECT_TRUE(testing::MatricesNear(
        Y.middleCols(10 * (n - 1), 10) * T * payload, added, 1e-11));
  }
}

// An independent reference for the payload map: the load written into a
// URDF as a fixed link after a tool joint that is not the identity (turned
// and shifted), lumped by the URDF reader's own code. The torques the
// loaded URDF gives exceed the unloaded one's by the regressor's last link
// times PayloadToCarrier times the payload (built here from its mass,
// centre of mass and box inertia in the flange frame), and identify's
// payload fit returns that payload from the loaded URDF's log.
TEST(PayloadToCarrier, AgreesWithALoadLumpedByTheUrdfReader) {
  const std::string arm = R"(<robot name="arm">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0 0 0.1"/><mass value="3"/>
    <inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.15 0 0" rpy="0.1 0 0"/><mass value="2"/>
    <inertia ixx="0.005" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l3"><inertial><origin xyz="0.1 0.01 0"/><mass value="1"/>
    <inertia ixx="0.002" iyy="0.006" izz="0.006" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="flange"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="100" velocity="2"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.2" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/></joint>
  <joint name="tool" type="fixed"><parent link="l3"/><child link="flange"/>
    <origin xyz="0.21 -0.02 0.015" rpy="0.3 -0.2 -0.785"/></joint>
)";
  // The load: 1.2 kg, its centre of mass and principal axes placed in the
  // flange frame by the joint below, box inertia about them.
  const double m = 1.2;
  const Eigen::Vector3d c(0.02, -0.03, 0.07), rpy(0.4, 0.1, -0.6);
  const Eigen::Vector3d inertia(0.004, 0.003, 0.002);
  std::ostringstream load;
  load << "  <link name=\"load\"><inertial><mass value=\"" << m
       << "\"/><inertia ixx=\"" << inertia.x() << "\" iyy=\"" << inertia.y()
       << "\" izz=\"" << inertia.z()
       << "\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n"
       << "  <joint name=\"mount\" type=\"fixed\"><parent link=\"flange\"/>"
       << "<child link=\"load\"/><origin xyz=\"" << c.x() << " " << c.y() << " "
       << c.z() << "\" rpy=\"" << rpy.x() << " " << rpy.y() << " " << rpy.z()
       << "\"/></joint>\n";
  const std::string unloaded_path = testing::UniqueTempPath("arm.urdf");
  const std::string loaded_path = testing::UniqueTempPath("arm_loaded.urdf");
  std::ofstream(unloaded_path) << arm << "</robot>\n";
  std::ofstream(loaded_path) << arm << load.str() << "</robot>\n";
  ModelLoadOptions at_flange;
  at_flange.tip_link = "flange";
  const RobotModel unloaded = LoadRobotModel(unloaded_path, at_flange);
  const RobotModel loaded = LoadRobotModel(loaded_path, at_flange);
  // URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll), written out.
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const Vector10d payload = LinkParametersFromCom(
      m, c, R * inertia.asDiagonal() * R.transpose());
  const Matrix10d T = PayloadToCarrier(unloaded);
  ASSERT_FALSE(T.isIdentity(1e-6));  // the tool frame is not the identity
  std::mt19937 rng(5);
  Eigen::VectorXd q, qd, qdd;
  const int n = unloaded.num_joints();
  for (int trial = 0; trial < 50; ++trial) {
    testing::RandomState(unloaded, &rng, &q, &qd, &qdd);
    const Eigen::VectorXd added =
        InverseDynamics(loaded, *loaded.parameters(), q, qd, qdd) -
        InverseDynamics(unloaded, *unloaded.parameters(), q, qd, qdd);
    const Eigen::MatrixXd Y = Regressor(unloaded, q, qd, qdd);
    ASSERT_TRUE(testing::MatricesNear(
        Y.middleCols(10 * (n - 1), 10) * T * payload, added, 1e-11))
        << "trial " << trial;
  }
  // And the payload fit finds it in the loaded URDF's log.
  const JointLog log = Simulate(loaded, *loaded.parameters(), 0.0, 1);
  const PayloadResult r = IdentifyPayload(unloaded, log, nullptr, {});
  EXPECT_TRUE(testing::MatricesNear(r.parameters, payload, 1e-8));
}

class NoiseFreePayload : public ::testing::TestWithParam<std::string> {};

TEST_P(NoiseFreePayload, ComesBackExactly) {
  const RobotModel model = testing::LoadDataset(GetParam());
  for (const Vector10d& truth : Payloads()) {
    const JointLog log = Simulate(model, Loaded(model, truth), 0.0, 1);
    const PayloadResult r = IdentifyPayload(model, log, nullptr, {});
    EXPECT_EQ(r.rank, 10);
    EXPECT_TRUE(testing::MatricesNear(r.parameters, truth, 1e-8));
  }
}

INSTANTIATE_TEST_SUITE_P(Models,
                         NoiseFreePayload,
                         ::testing::Values("panda", "puma560"));

// Monte Carlo over noise seeds for each payload: every parameter within 3
// sigma, and the predicted sigma within 20 % of the spread over 40 seeds,
// for each of the 10 parameters (the sampling error of a spread from 40
// seeds is about 11 %) and within 10 % pooled over them.
class NoisyPayload : public ::testing::TestWithParam<std::string> {};

TEST_P(NoisyPayload, IsWithinItsSigmaAndSigmaMatchesTheSpread) {
  const RobotModel model = testing::LoadDataset(GetParam());
  constexpr int kSeeds = 40;
  for (const Vector10d& truth : Payloads()) {
    const DynamicParameters loaded = Loaded(model, truth);
    Vector10d squared_error = Vector10d::Zero(), variance = Vector10d::Zero();
    int outside = 0;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      const JointLog log = Simulate(model, loaded, 0.3, seed);
      const PayloadResult r = IdentifyPayload(model, log, nullptr, {});
      ASSERT_EQ(r.rank, 10);
      const Vector10d error = r.parameters - truth;
      const Vector10d sigma = r.covariance.diagonal().cwiseSqrt();
      for (int k = 0; k < 10; ++k) outside += std::abs(error(k)) > 3 * sigma(k);
      squared_error += error.cwiseProduct(error);
      variance += sigma.cwiseProduct(sigma);
    }
    // 3 sigma is left by 0.27 % of normal errors: at most 3 of 400 here.
    EXPECT_LE(outside, 3) << "mass " << truth(0);
    const Vector10d ratio = (squared_error.array() / variance.array()).sqrt();
    EXPECT_NEAR(std::sqrt(squared_error.sum() / variance.sum()), 1.0, 0.1)
        << "mass " << truth(0) << ", spread / sigma: " << ratio.transpose();
    for (int k = 0; k < 10; ++k) {
      EXPECT_NEAR(ratio(k), 1.0, 0.2)
          << LinkParameterNames()[k] << ", mass " << truth(0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models,
                         NoisyPayload,
                         ::testing::Values("panda", "puma560"));

// With a robot model 10 % off, one log is biased by the model's error;
// subtracting an unloaded log of the same trajectory cancels it.
TEST(TwoLogPayload, CancelsARobotModelErrorThatBiasesOneLog) {
  for (const std::string name : {"panda", "puma560"}) {
    const RobotModel truth_model = testing::LoadDataset(name);
    const RobotModel wrong = Scaled(truth_model, 1.1);
    for (const Vector10d& truth : Payloads()) {
      double worst_two = 0.0, worst_one = 0.0;
      int outside_two = 0;
      for (int seed = 1; seed <= 5; ++seed) {
        const JointLog loaded =
            Simulate(truth_model, Loaded(truth_model, truth), 0.3, seed);
        const JointLog unloaded = Simulate(
            truth_model, *truth_model.parameters(), 0.3, 100 + seed);
        const PayloadResult two = IdentifyPayload(wrong, loaded, &unloaded, {});
        const PayloadResult one = IdentifyPayload(wrong, loaded, nullptr, {});
        EXPECT_TRUE(two.two_logs);
        EXPECT_EQ(two.samples, loaded.num_samples());
        EXPECT_LT(two.position_mismatch_rms, 1e-12);
        for (int k = 0; k < 10; ++k) {
          const double z_two = (two.parameters(k) - truth(k)) /
                               std::sqrt(two.covariance(k, k));
          const double z_one = (one.parameters(k) - truth(k)) /
                               std::sqrt(one.covariance(k, k));
          worst_two = std::max(worst_two, std::abs(z_two));
          outside_two += std::abs(z_two) > 3.0;
          worst_one = std::max(worst_one, std::abs(z_one));
        }
      }
      // 50 z-scores: at most one beyond 3 (0.27 % each), none beyond 4.
      EXPECT_LE(outside_two, 1) << name << ", mass " << truth(0);
      EXPECT_LT(worst_two, 4.0) << name << ", mass " << truth(0);
      // The one-log estimate is off by many of its sigmas.
      EXPECT_GT(worst_one, 10.0) << name << ", mass " << truth(0);
    }
  }
}

TEST(ConsistentPayload, IsAValidBodyNextToTheTruth) {
  const RobotModel model = testing::LoadDataset("panda");
  for (const Vector10d& truth : Payloads()) {
    const JointLog log = Simulate(model, Loaded(model, truth), 0.3, 5);
    PayloadOptions options;
    options.physically_consistent = true;
    const PayloadResult r = IdentifyPayload(model, log, nullptr, options);
    ASSERT_TRUE(r.consistent);
    EXPECT_TRUE(r.consistent->converged) << r.consistent->message;
    EXPECT_TRUE(IsPhysicallyValid(r.consistent->parameters));
    EXPECT_NEAR(r.consistent->parameters(0), truth(0),
                3 * std::sqrt(r.covariance(0, 0)) + 1e-3 * truth(0));
  }
}

TEST(PayloadProperties, PropagateToMassCentreAndInertiaAboutIt) {
  const Vector10d truth = Payloads()[1];
  const PayloadProperties p =
      DescribePayload(truth, Matrix10d::Identity() * 1e-8, {});
  EXPECT_DOUBLE_EQ(p.mass, 1.5);
  EXPECT_TRUE(testing::MatricesNear(
      p.com, Eigen::Vector3d(0.03, 0.02, 0.08), 1e-12));
  // Back from (m, c, I_com) to the 10 parameters.
  Eigen::Matrix3d I;
  I << p.inertia(0), p.inertia(1), p.inertia(3), p.inertia(1), p.inertia(2),
      p.inertia(4), p.inertia(3), p.inertia(4), p.inertia(5);
  EXPECT_TRUE(
      testing::MatricesNear(LinkParametersFromCom(p.mass, p.com, I), truth,
                            1e-12));
  EXPECT_FALSE(p.mass_determined);  // none flagged as determined here
  EXPECT_NEAR(p.mass_std, 1e-4, 1e-10);
}

// Only the first joint turning (the Panda's wrist held still still
// determines all 10: its first four joints move the payload enough, and
// all seven torques see it).
TEST(PayloadRejects, ALogThatMovesThePayloadTooLittle) {
  const RobotModel model = testing::LoadDataset("panda");
  JointLog still = Simulate(model, Loaded(model, Payloads()[1]), 0.3, 1);
  for (int j = 1; j < 7; ++j) {
    still.q.col(j).setConstant(j == 3 ? -1.0 : 0.5);
    still.qd.col(j).setZero();
    still.qdd.col(j).setZero();
  }
  const DynamicParameters loaded = Loaded(model, Payloads()[1]);
  for (Eigen::Index s = 0; s < still.num_samples(); ++s) {
    still.tau.row(s) = InverseDynamics(model,
                                       loaded,
                                       still.q.row(s).transpose(),
                                       still.qd.row(s).transpose(),
                                       still.qdd.row(s).transpose())
                           .transpose();
  }
  EXPECT_THAT([&] { IdentifyPayload(model, still, nullptr, {}); },
              ::testing::ThrowsMessage<InputError>(
                  HasSubstr("it leaves mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, "
                            "Izz undetermined")));
}

TEST(PayloadRejects, AModelWithoutParametersInOneLogMode) {
  const RobotModel model = testing::LoadDataset("panda");
  const JointLog log = Simulate(model, Loaded(model, Payloads()[0]), 0.3, 1);
  RobotDescription d = model.description();
  d.parameters.reset();
  EXPECT_THAT(
      [&] { IdentifyPayload(RobotModel(d), log, nullptr, {}); },
      ::testing::ThrowsMessage<InputError>(HasSubstr("without parameters")));
}

TEST(PayloadRejects, AnUnloadedLogOfAnotherTrajectory) {
  const RobotModel model = testing::LoadDataset("panda");
  const JointLog loaded = Simulate(model, Loaded(model, Payloads()[0]), 0.3, 1);
  const JointLog other = Simulate(model, *model.parameters(), 0.3, 2, 12);
  EXPECT_THAT(
      [&] { IdentifyPayload(model, loaded, &other, {}); },
      ::testing::ThrowsMessage<InputError>(HasSubstr("same trajectory")));
}

// Logs of "currents": torques divided by gains off by up to 30 %.
class DriveGains : public ::testing::TestWithParam<std::string> {};

TEST_P(DriveGains, ComeBackWithinOnePercentWithTheBaseParameters) {
  const RobotModel model = testing::LoadDataset(GetParam());
  const int n = model.num_joints();
  Eigen::VectorXd gains(n);
  for (int j = 0; j < n; ++j) gains(j) = 0.7 + 0.6 * j / (n - 1.0);
  const Vector10d payload = Payloads()[3];
  auto as_currents = [&](JointLog log) {
    for (int j = 0; j < n; ++j) log.tau.col(j) /= gains(j);
    return log;
  };
  int outside = 0, base_count = 0;
  for (int seed = 1; seed <= 5; ++seed) {
    const JointLog loaded =
        as_currents(Simulate(model, Loaded(model, payload), 0.3, seed));
    const JointLog unloaded = as_currents(
        Simulate(model, *model.parameters(), 0.3, 50 + seed, 13));
    DriveGainOptions options;
    options.known_mass = payload(0);
    const DriveGainResult r =
        IdentifyDriveGains(model, loaded, unloaded, options);
    for (int j = 0; j < n; ++j) {
      EXPECT_NEAR(r.gains(j), gains(j), 0.01 * gains(j)) << "joint " << j + 1;
    }
    const Eigen::VectorXd beta =
        r.base.K * model.ToVector(*model.parameters());
    for (int k = 0; k < r.base.rank; ++k) {
      outside += std::abs(r.beta(k) - beta(k)) > 3 * r.beta_std(k);
      ++base_count;
    }
  }
  // 0.27 % of normal errors leave 3 sigma; allow 1 % of the count.
  EXPECT_LE(outside, std::max(1, base_count / 100));
}

INSTANTIATE_TEST_SUITE_P(Models,
                         DriveGains,
                         ::testing::Values("panda", "puma560"));

TEST(DriveGainsReject, AZeroMass) {
  const RobotModel model = testing::LoadDataset("puma560");
  const JointLog log = Simulate(model, *model.parameters(), 0.3, 1);
  DriveGainOptions options;
  options.known_mass = 0.0;
  EXPECT_THAT(
      [&] { IdentifyDriveGains(model, log, log, options); },
      ::testing::ThrowsMessage<InputError>(HasSubstr("positive mass")));
}

TEST(DriveGainsReject, LogsThatLeaveAGainUndetermined) {
  const RobotModel model = testing::LoadDataset("puma560");
  const Vector10d payload = Payloads()[2];
  // The last joint held still in both logs, torques recomputed.
  auto still = [&](JointLog log, const DynamicParameters& p) {
    log.q.col(5).setZero();
    log.qd.col(5).setZero();
    log.qdd.col(5).setZero();
    for (Eigen::Index s = 0; s < log.num_samples(); ++s) {
      log.tau.row(s) = InverseDynamics(model,
                                       p,
                                       log.q.row(s).transpose(),
                                       log.qd.row(s).transpose(),
                                       log.qdd.row(s).transpose())
                           .transpose();
    }
    return log;
  };
  const JointLog loaded = still(
      Simulate(model, Loaded(model, payload), 0.0, 1), Loaded(model, payload));
  const JointLog unloaded = still(Simulate(model, *model.parameters(), 0.0, 2),
                                  *model.parameters());
  DriveGainOptions options;
  options.known_mass = payload(0);
  EXPECT_THAT([&] { IdentifyDriveGains(model, loaded, unloaded, options); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("undetermined")));
}

}  // namespace
}  // namespace ident
