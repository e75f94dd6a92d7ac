#include "ident/dynamics/kinematics.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "ident/dynamics/dynamics.h"
#include "ident/model/dh.h"
#include "ident/model/model_file.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using testing::MatricesNear;

constexpr double kTolerance = 1e-12;
constexpr double kStep = 1e-6;
// Central differences: truncation ~h^2 * |q'''| plus round-off ~eps / h.
constexpr double kFiniteDifferenceTolerance = 1e-8;

Eigen::Vector3d AngularVelocityFromRotations(const Eigen::Matrix3d& R_plus,
                                             const Eigen::Matrix3d& R_minus,
                                             const Eigen::Matrix3d& R,
                                             double step) {
  const Eigen::Matrix3d W = (R_plus - R_minus) / (2 * step) * R.transpose();
  return Eigen::Vector3d(W(2, 1), W(0, 2), W(1, 0));
}

class ShippedModelKinematics : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedModelKinematics, ChainEqualsTheTextbookDhProduct) {
  const RobotModel model = testing::LoadDataset(GetParam());
  ASSERT_TRUE(model.dh().has_value());
  std::mt19937 rng(1);
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    const ForwardKinematicsResult fk = ForwardKinematics(model, q);
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    for (int i = 0; i < model.num_joints(); ++i) {
      const Joint& j = model.joint(i);
      const Eigen::Matrix4d H = DhTransform(*model.dh(), j.type, *j.dh, q(i));
      ASSERT_TRUE(MatricesNear(fk.joint_transforms[i].matrix(), H, kTolerance));
      T = T * H;
    }
    ASSERT_TRUE(MatricesNear(fk.end_effector.matrix(), T, 1e-11));
  }
}

TEST_P(ShippedModelKinematics, GeometricJacobianMatchesFiniteDifferences) {
  const RobotModel model = testing::LoadDataset(GetParam());
  std::mt19937 rng(2);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    const Eigen::MatrixXd J = GeometricJacobian(model, q);
    const Eigen::Isometry3d T = ForwardKinematics(model, q).end_effector;
    for (int i = 0; i < model.num_joints(); ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp(i) += kStep;
      qm(i) -= kStep;
      const Eigen::Isometry3d Tp = ForwardKinematics(model, qp).end_effector;
      const Eigen::Isometry3d Tm = ForwardKinematics(model, qm).end_effector;
      Eigen::Matrix<double, 6, 1> column;
      column << (Tp.translation() - Tm.translation()) / (2 * kStep),
          AngularVelocityFromRotations(
              Tp.linear(), Tm.linear(), T.linear(), kStep);
      ASSERT_TRUE(MatricesNear(J.col(i), column, kFiniteDifferenceTolerance))
          << "joint " << i + 1;
    }
  }
}

TEST_P(ShippedModelKinematics, AnalyticJacobianIsTheRateOfPositionAndAngles) {
  const RobotModel model = testing::LoadDataset(GetParam());
  std::mt19937 rng(3);
  for (const EulerConvention convention :
       {EulerConvention::kZyz, EulerConvention::kRpy}) {
    for (int trial = 0; trial < 30; ++trial) {
      Eigen::VectorXd q, qd, qdd;
      testing::RandomState(model, &rng, &q, &qd, &qdd);
      const AnalyticJacobianResult a = AnalyticJacobian(model, q, convention);
      if (!a.valid) continue;  // at a representation singularity
      // J = T_A(phi) J_A.
      ASSERT_TRUE(
          MatricesNear(a.T_A * a.J_A, GeometricJacobian(model, q), 1e-10));
      // J_A qd = d/dt [p; phi] along q + t qd (unwrapped angle difference).
      auto pose = [&](const Eigen::VectorXd& x) {
        const Eigen::Isometry3d T = ForwardKinematics(model, x).end_effector;
        const EulerAngles e = convention == EulerConvention::kZyz
                                  ? ZyzFromRotation(T.linear())
                                  : RpyFromRotation(T.linear());
        Eigen::Matrix<double, 6, 1> out;
        out << T.translation(), e.angles;
        return out;
      };
      Eigen::Matrix<double, 6, 1> rate =
          (pose(q + kStep * qd) - pose(q - kStep * qd)) / (2 * kStep);
      for (int k = 3; k < 6; ++k) {
        rate(k) = std::remainder(rate(k) * 2 * kStep, 2 * M_PI) / (2 * kStep);
      }
      // Close to a singularity the angles change fast: skip those.
      if (a.T_A.bottomRightCorner<3, 3>().determinant() < 1e-2) continue;
      ASSERT_TRUE(MatricesNear(a.J_A * qd, rate, 1e-6));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllModels,
                         ShippedModelKinematics,
                         ::testing::ValuesIn(testing::ShippedModels()));

TEST(Kinematics, PrismaticColumnIsTheAxisAlone) {
  const RobotModel model = testing::LoadDataset("stanford");
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(6, 0.5);
  const ForwardKinematicsResult fk = ForwardKinematics(model, q);
  const Eigen::MatrixXd J = GeometricJacobian(model, q);
  EXPECT_TRUE(MatricesNear(J.col(2).head<3>(), fk.axes[2], kTolerance));
  EXPECT_TRUE(
      MatricesNear(J.col(2).tail<3>(), Eigen::Vector3d::Zero(), kTolerance));
}

// One arm (RRR with a shoulder offset) written three ways. Standard DH:
// (a, alpha, d) = (0, pi/2, 0.3), (0.4, 0, 0), (0.3, 0, 0). Modified DH puts
// frame i on axis i, so the last 0.3 m becomes a tool transform; the URDF has
// the same frames as the modified table plus a fixed end-effector link.
class ThreeConventions : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string standard = testing::UniqueTempPath("arm_standard.yaml");
    std::ofstream(standard) << R"(name: arm
dh: standard
gravity: [0, 0, -9.81]
joints:
  - {type: revolute, a: 0,   alpha: pi/2, d: 0.3, theta: 0}
  - {type: revolute, a: 0.4, alpha: 0,    d: 0,   theta: 0}
  - {type: revolute, a: 0.3, alpha: 0,    d: 0,   theta: 0}
)";
    const std::string urdf = testing::UniqueTempPath("arm.urdf");
    std::ofstream(urdf) << R"(<robot name="arm">
  <link name="base"/>
  <link name="l1"/> <link name="l2"/> <link name="l3"/>
  <link name="ee"><inertial><origin xyz="0.01 0 0.02"/><mass value="0.5"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="j3" type="continuous"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="tool" type="fixed"><parent link="l3"/><child link="ee"/>
    <origin xyz="0.3 0 0"/></joint>
</robot>
)";
    standard_.emplace(LoadRobotModel(standard));
    urdf_.emplace(LoadRobotModel(urdf));

    RobotDescription m;
    m.name = "arm";
    m.dh = DhConvention::kModified;
    m.joints = {JointFromDh(DhConvention::kModified,
                            JointType::kRevolute,
                            {0, 0, 0.3, 0},
                            "j1"),
                JointFromDh(DhConvention::kModified,
                            JointType::kRevolute,
                            {0, M_PI / 2, 0, 0},
                            "j2"),
                JointFromDh(DhConvention::kModified,
                            JointType::kRevolute,
                            {0.4, 0, 0, 0},
                            "j3")};
    m.tool.translation() << 0.3, 0, 0;
    modified_.emplace(m);
  }
  std::optional<RobotModel> standard_, modified_, urdf_;
};

TEST_F(ThreeConventions, GiveTheSameEndEffectorPoses) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(*standard_, &rng, &q, &qd, &qdd);
    const Eigen::Matrix4d T =
        ForwardKinematics(*standard_, q).end_effector.matrix();
    ASSERT_TRUE(MatricesNear(
        ForwardKinematics(*modified_, q).end_effector.matrix(), T, kTolerance));
    ASSERT_TRUE(MatricesNear(
        ForwardKinematics(*urdf_, q).end_effector.matrix(), T, kTolerance));
    ASSERT_TRUE(MatricesNear(GeometricJacobian(*urdf_, q),
                             GeometricJacobian(*standard_, q),
                             kTolerance));
  }
}

TEST_F(ThreeConventions, GiveTheSameJointTorques) {
  // The same bodies (random, defined in the standard DH frames) expressed in
  // each model's link frames; the URDF's fixed end-effector link is merged
  // into link 3, so the DH models carry it too.
  std::mt19937 rng(6);
  DynamicParameters p_std = testing::RandomParameters(*standard_, &rng);
  p_std.drive.setZero();
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(3);
  const ForwardKinematicsResult fk_std = ForwardKinematics(*standard_, q0);
  const ForwardKinematicsResult fk_mod = ForwardKinematics(*modified_, q0);
  const ForwardKinematicsResult fk_urdf = ForwardKinematics(*urdf_, q0);
  // The end-effector body, from the URDF's merged link 3, in std frame 3.
  const Eigen::Matrix<double, 10, 1> ee_in_urdf3 =
      urdf_->parameters()->links.col(2);
  const Eigen::Isometry3d X_std3_urdf3 =
      fk_std.link_poses[2].inverse() * fk_urdf.link_poses[2];
  p_std.links.col(2) +=
      LinkParametersInFrame(ee_in_urdf3, X_std3_urdf3.inverse());
  DynamicParameters p_mod = p_std, p_urdf = p_std;
  for (int i = 0; i < 3; ++i) {
    p_mod.links.col(i) = LinkParametersInFrame(
        p_std.links.col(i),
        fk_std.link_poses[i].inverse() * fk_mod.link_poses[i]);
    p_urdf.links.col(i) = LinkParametersInFrame(
        p_std.links.col(i),
        fk_std.link_poses[i].inverse() * fk_urdf.link_poses[i]);
  }
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(*standard_, &rng, &q, &qd, &qdd);
    const Eigen::VectorXd tau = InverseDynamics(*standard_, p_std, q, qd, qdd);
    ASSERT_TRUE(MatricesNear(
        InverseDynamics(*modified_, p_mod, q, qd, qdd), tau, 1e-11));
    ASSERT_TRUE(
        MatricesNear(InverseDynamics(*urdf_, p_urdf, q, qd, qdd), tau, 1e-11));
  }
}

TEST(Kinematics, LinkParametersInFrameRoundTrips) {
  std::mt19937 rng(8);
  const RobotModel model = testing::LoadDataset("uarm2");
  const DynamicParameters p = testing::RandomParameters(model, &rng);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = RotationFromRpy(Eigen::Vector3d(0.3, -0.7, 2.0));
  X.translation() << 0.1, -0.4, 0.25;
  const Eigen::Matrix<double, 10, 1> there =
      LinkParametersInFrame(p.links.col(0), X);
  EXPECT_TRUE(MatricesNear(
      LinkParametersInFrame(there, X.inverse()), p.links.col(0), kTolerance));
  EXPECT_TRUE(IsPhysicallyValid(there));
}

TEST(Kinematics, WrongSizedStateIsAnInputError) {
  const RobotModel model = testing::LoadDataset("uarm2");
  EXPECT_THROW(ForwardKinematics(model, Eigen::VectorXd::Zero(2)), InputError);
}

}  // namespace
}  // namespace ident
