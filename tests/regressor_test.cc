#include "ident/dynamics/regressor.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "ident/dynamics/dynamics.h"
#include "ident/model/model_file.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using testing::MatricesNear;

// Y pi and RNEA sum the same products in different orders: agreement to a
// few hundred roundings of the largest torque.
constexpr double kRelativeTolerance = 1e-12;

// A URDF with tilted axes, a prismatic joint and fixed links in the chain.
const char* kTiltedUrdf = R"(<robot name="tilted">
  <link name="base"/>
  <link name="a"/> <link name="b"/> <link name="c"/> <link name="d"/>
  <link name="flange"><inertial><origin xyz="0 0.02 0.03"/><mass value="0.3"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.2" rpy="0.1 0.2 0.3"/><axis xyz="0.3 0.4 0.866"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="0.1 0 0.3" rpy="-0.4 0 0"/><axis xyz="1 1 0"/>
    <limit lower="-0.2" upper="0.2" effort="1" velocity="1"/></joint>
  <joint name="fixed_mid" type="fixed"><parent link="b"/><child link="c"/>
    <origin xyz="0.05 0.05 0" rpy="0 0.5 0"/></joint>
  <joint name="j3" type="continuous"><parent link="c"/><child link="d"/>
    <origin xyz="0 0.3 0"/><axis xyz="0 1 0"/></joint>
  <joint name="tool" type="fixed"><parent link="d"/><child link="flange"/>
    <origin xyz="0 0 0.1"/></joint>
</robot>
)";

std::vector<RobotModel> ModelsUnderTest() {
  std::vector<RobotModel> models;
  const DriveModel all{true, true, true, true};
  for (const std::string& name : testing::ShippedModels()) {
    models.push_back(testing::WithDrive(testing::LoadDataset(name), all));
  }
  const std::string urdf = testing::UniqueTempPath("tilted.urdf");
  std::ofstream(urdf) << kTiltedUrdf;
  models.push_back(testing::WithDrive(LoadRobotModel(urdf), all));
  return models;
}

TEST(Regressor, TimesParametersEqualsInverseDynamicsAtRandomStates) {
  std::mt19937 rng(50);
  for (const RobotModel& model : ModelsUnderTest()) {
    RegressorWorkspace ws(model);
    Eigen::MatrixXd Y(model.num_joints(), model.num_parameters());
    double worst = 0.0;
    for (int trial = 0; trial < 1000; ++trial) {
      const DynamicParameters p = testing::RandomParameters(model, &rng);
      Eigen::VectorXd q, qd, qdd;
      testing::RandomState(model, &rng, &q, &qd, &qdd);
      ComputeRegressor(model, q, qd, qdd, &ws, Y);
      const Eigen::VectorXd tau = InverseDynamics(model, p, q, qd, qdd);
      const double error = (Y * model.ToVector(p) - tau).norm() / tau.norm();
      worst = std::max(worst, error);
      ASSERT_LE(error, kRelativeTolerance)
          << model.name() << " trial " << trial;
    }
    RecordProperty(model.name() + "_worst_relative_error",
                   std::to_string(worst));
  }
}

TEST(Regressor, EachColumnIsTheChangeOfInverseDynamicsWithItsParameter) {
  std::mt19937 rng(51);
  for (const RobotModel& model : ModelsUnderTest()) {
    const DynamicParameters p = testing::RandomParameters(model, &rng);
    const Eigen::VectorXd pi = model.ToVector(p);
    for (int trial = 0; trial < 10; ++trial) {
      Eigen::VectorXd q, qd, qdd;
      testing::RandomState(model, &rng, &q, &qd, &qdd);
      const Eigen::MatrixXd Y = Regressor(model, q, qd, qdd);
      for (int j = 0; j < model.num_parameters(); ++j) {
        // tau is linear in pi, so a central difference with a unit step is
        // exact up to rounding.
        const Eigen::VectorXd e = Eigen::VectorXd::Unit(pi.size(), j);
        const Eigen::VectorXd change =
            (InverseDynamics(model, model.FromVector(pi + e), q, qd, qdd) -
             InverseDynamics(model, model.FromVector(pi - e), q, qd, qdd)) /
            2.0;
        ASSERT_TRUE(MatricesNear(Y.col(j), change, 1e-10))
            << model.name() << " column " << model.ParameterNames()[j];
      }
    }
  }
}

TEST(Regressor, IsBlockUpperTriangular) {
  std::mt19937 rng(52);
  const RobotModel model = testing::LoadDataset("panda");
  Eigen::VectorXd q, qd, qdd;
  testing::RandomState(model, &rng, &q, &qd, &qdd);
  const Eigen::MatrixXd Y = Regressor(model, q, qd, qdd);
  for (int j = 0; j < 7; ++j) {
    for (int i = 0; i < j; ++i) {
      EXPECT_TRUE((Y.block(j, 10 * i, 1, 10).array() == 0.0).all());
    }
  }
}

TEST(Regressor, ObservationMatrixStacksTheStates) {
  std::mt19937 rng(53);
  const RobotModel model = testing::LoadDataset("tx40");
  Eigen::MatrixXd Q(5, 6), Qd(5, 6), Qdd(5, 6);
  for (int s = 0; s < 5; ++s) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    Q.row(s) = q.transpose();
    Qd.row(s) = qd.transpose();
    Qdd.row(s) = qdd.transpose();
  }
  const Eigen::MatrixXd W = ObservationMatrix(model, Q, Qd, Qdd);
  ASSERT_EQ(W.rows(), 30);
  for (int s = 0; s < 5; ++s) {
    EXPECT_TRUE(MatricesNear(W.middleRows(6 * s, 6),
                             Regressor(model,
                                       Q.row(s).transpose(),
                                       Qd.row(s).transpose(),
                                       Qdd.row(s).transpose()),
                             0.0));
  }
}

TEST(Regressor, CoupledMotorActsOnTheSumOfJointRates) {
  // TX40: motor 6 turns with qd5 + qd6; its columns are the same on joints 5
  // and 6 and zero elsewhere.
  const RobotModel model = testing::LoadDataset("tx40");
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6), qd = q, qdd = q;
  qd << 0.1, 0.2, 0.3, 0.4, 0.5, -0.2;
  qdd << 1, 2, 3, 4, 5, 6;
  const Eigen::MatrixXd Y = Regressor(model, q, qd, qdd);
  const std::vector<std::string> names = model.ParameterNames();
  const int ia6 = static_cast<int>(
      std::find(names.begin(), names.end(), "Ia6") - names.begin());
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(6);
  expected(4) = expected(5) = qdd(4) + qdd(5);
  EXPECT_TRUE(MatricesNear(Y.col(ia6), expected, 1e-15));
  expected(4) = expected(5) = qd(4) + qd(5);
  EXPECT_TRUE(MatricesNear(Y.col(ia6 + 1), expected, 1e-15));  // fv6
  expected(4) = expected(5) = 1.0;
  EXPECT_TRUE(MatricesNear(Y.col(ia6 + 2), expected, 1e-15));  // fc6: sign(0.3)
}

TEST(Regressor, CheckedFormRejectsBadStates) {
  const RobotModel model = testing::LoadDataset("uarm2");
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(3);
  Eigen::VectorXd bad = z;
  bad(1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Regressor(model, z, bad, z), InputError);
  EXPECT_THROW(Regressor(model, Eigen::VectorXd::Zero(2), z, z), InputError);
}

}  // namespace
}  // namespace ident
