// The lecture's closed forms for the planar 2-link arm and the UArm II,
// with the physics right where the slides carry sign typos.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ident/dynamics/dynamics.h"
#include "ident/dynamics/kinematics.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using testing::MatricesNear;

constexpr double kTolerance = 1e-12;
constexpr double kA1 = 1.0, kA2 = 0.8;  // planar2 link lengths
constexpr double kM1 = 2.0, kM2 = 1.5;  // masses
constexpr double kL1 = 0.5, kL2 = 0.4;  // joint to centre of mass
constexpr double kI1 = 2.0 / 12, kI2 = 1.5 * 0.64 / 12;  // Izz about c.o.m.
constexpr double kG = 9.81;

class Planar2ClosedForm : public ::testing::Test {
 protected:
  void SetUp() override {
    model_.emplace(testing::LoadDataset("planar2"));
    params_ = *model_->parameters();
    params_.drive.setZero();  // the lecture's arm has no drive terms
  }
  std::optional<RobotModel> model_;
  DynamicParameters params_;
  std::mt19937 rng_{30};
  std::uniform_real_distribution<double> angle_{-M_PI, M_PI};
  std::normal_distribution<double> rate_;
};

TEST_F(Planar2ClosedForm, ForwardKinematics) {
  for (int trial = 0; trial < 100; ++trial) {
    const double q1 = angle_(rng_), q2 = angle_(rng_);
    const double c1 = std::cos(q1), s1 = std::sin(q1);
    const double c12 = std::cos(q1 + q2), s12 = std::sin(q1 + q2);
    Eigen::Matrix4d T;
    // clang-format off
    T << c12, -s12, 0, kA1 * c1 + kA2 * c12,
         s12,  c12, 0, kA1 * s1 + kA2 * s12,
           0,    0, 1, 0,
           0,    0, 0, 1;
    // clang-format on
    const Eigen::Isometry3d fk =
        ForwardKinematics(*model_, Eigen::Vector2d(q1, q2)).end_effector;
    ASSERT_TRUE(MatricesNear(fk.matrix(), T, kTolerance));
    // phi = q1 + q2: the rotation about z0 of the end effector.
    const EulerAngles rpy = RpyFromRotation(fk.linear());
    ASSERT_NEAR(
        std::remainder(rpy.angles(2) - (q1 + q2), 2 * M_PI), 0.0, kTolerance);
  }
}

TEST_F(Planar2ClosedForm, JacobiansAndDeterminant) {
  for (int trial = 0; trial < 100; ++trial) {
    const double q1 = angle_(rng_), q2 = angle_(rng_);
    const double c1 = std::cos(q1), s1 = std::sin(q1);
    const double c12 = std::cos(q1 + q2), s12 = std::sin(q1 + q2);
    // J_A for (dx, dy, phi).
    Eigen::Matrix<double, 3, 2> J_A;
    // clang-format off
    J_A << -kA1 * s1 - kA2 * s12, -kA2 * s12,
            kA1 * c1 + kA2 * c12,  kA2 * c12,
            1,                      1;
    // clang-format on
    const Eigen::Vector2d q(q1, q2);
    const Eigen::MatrixXd J = GeometricJacobian(*model_, q);
    // The geometric J of a planar arm: in-plane velocity rows, and the
    // rotation rate about z0 as its last row; the others vanish.
    ASSERT_TRUE(MatricesNear(J.row(0), J_A.row(0), kTolerance));
    ASSERT_TRUE(MatricesNear(J.row(1), J_A.row(1), kTolerance));
    ASSERT_TRUE(MatricesNear(J.row(5), J_A.row(2), kTolerance));
    ASSERT_TRUE(MatricesNear(
        J.middleRows(2, 3), Eigen::MatrixXd::Zero(3, 2), kTolerance));
    const ForwardKinematicsResult fk = ForwardKinematics(*model_, q);
    const TaskJacobian task = TaskSpaceJacobian(*model_, fk, J);
    ASSERT_EQ(task.J.rows(), 2);
    ASSERT_NEAR(task.J.determinant(), kA1 * kA2 * std::sin(q2), kTolerance);
  }
}

TEST_F(Planar2ClosedForm, InertiaMatrix) {
  for (int trial = 0; trial < 100; ++trial) {
    const double q2 = angle_(rng_);
    const double c2 = std::cos(q2);
    const double M11 = kM1 * kL1 * kL1 + kI1 +
                       kM2 * (kA1 * kA1 + kL2 * kL2 + 2 * kA1 * kL2 * c2) + kI2;
    const double M12 = kM2 * (kL2 * kL2 + kA1 * kL2 * c2) + kI2;
    const double M22 = kM2 * kL2 * kL2 + kI2;
    Eigen::Matrix2d M;
    M << M11, M12, M12, M22;
    ASSERT_TRUE(MatricesNear(
        MassMatrix(*model_, params_, Eigen::Vector2d(angle_(rng_), q2)),
        M,
        kTolerance));
  }
}

TEST_F(Planar2ClosedForm, CoriolisCentrifugalAndGravity) {
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector2d q(angle_(rng_), angle_(rng_));
    const Eigen::Vector2d qd(rate_(rng_), rate_(rng_));
    const double s2 = std::sin(q(1));
    const double h = kM2 * kA1 * kL2 * s2;
    // V(q, qd) = C qd: the slides' sign typos corrected (energy-consistent).
    const Eigen::Vector2d V(-h * (2 * qd(0) * qd(1) + qd(1) * qd(1)),
                            h * qd(0) * qd(0));
    // A C of the Christoffel form: C = [-h qd2, -h (qd1 + qd2); h qd1, 0].
    Eigen::Matrix2d C;
    C << -h * qd(1), -h * (qd(0) + qd(1)), h * qd(0), 0;
    const double c1 = std::cos(q(0)), c12 = std::cos(q(0) + q(1));
    const Eigen::Vector2d G(
        (kM1 * kL1 + kM2 * kA1) * kG * c1 + kM2 * kL2 * kG * c12,
        kM2 * kL2 * kG * c12);
    const Eigen::MatrixXd C_model = CoriolisMatrix(*model_, params_, q, qd);
    ASSERT_TRUE(MatricesNear(C_model, C, kTolerance));
    ASSERT_TRUE(MatricesNear(C_model * qd, V, kTolerance));
    ASSERT_TRUE(MatricesNear(GravityTorque(*model_, params_, q), G, 1e-11));
    // tau = M qdd + V + G.
    const Eigen::Vector2d qdd(rate_(rng_), rate_(rng_));
    ASSERT_TRUE(MatricesNear(InverseDynamics(*model_, params_, q, qd, qdd),
                             MassMatrix(*model_, params_, q) * qdd + V + G,
                             1e-11));
  }
}

TEST(UArm2Exercise, JacobianDeterminantAndNoGravityTorque) {
  const RobotModel model = testing::LoadDataset("uarm2");
  constexpr double a = 0.20;
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> angle(-2.6, 2.6);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d q(angle(rng), angle(rng), angle(rng));
    const double s1 = std::sin(q(0)), c1 = std::cos(q(0));
    const double s12 = std::sin(q(0) + q(1)), c12 = std::cos(q(0) + q(1));
    const double s123 = std::sin(q.sum()), c123 = std::cos(q.sum());
    Eigen::Matrix3d J;
    // clang-format off
    J << -a * (s1 + s12 + s123), -a * (s12 + s123), -a * s123,
          a * (c1 + c12 + c123),  a * (c12 + c123),  a * c123,
          1,                      1,                 1;
    // clang-format on
    const ForwardKinematicsResult fk = ForwardKinematics(model, q);
    const TaskJacobian task =
        TaskSpaceJacobian(model, fk, GeometricJacobian(model, q));
    ASSERT_TRUE(MatricesNear(task.J, J, kTolerance));
    ASSERT_NEAR(task.J.determinant(), a * a * std::sin(q(1)), kTolerance);
    ASSERT_TRUE(MatricesNear(GravityTorque(model, *model.parameters(), q),
                             Eigen::Vector3d::Zero(),
                             kTolerance));
    ASSERT_NEAR(
        fk.end_effector.translation().x(), a * (c1 + c12 + c123), kTolerance);
  }
}

}  // namespace
}  // namespace ident
