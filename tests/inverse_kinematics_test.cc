#include "ident/dynamics/inverse_kinematics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "ident/dynamics/kinematics.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using testing::MatricesNear;

constexpr double kTolerance = 1e-10;

TEST(TwoLinkIk, BothElbowsReachTheTarget) {
  const RobotModel model = testing::LoadDataset("planar2");
  std::mt19937 rng(40);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::Vector2d q(angle(rng), angle(rng));
    const Eigen::Vector3d p =
        ForwardKinematics(model, q).end_effector.translation();
    const TwoLinkIkResult ik = TwoLinkInverseKinematics(1.0, 0.8, p.x(), p.y());
    ASSERT_TRUE(ik.reachable);
    for (const Eigen::Vector2d& solution : {ik.elbow_up, ik.elbow_down}) {
      const Eigen::Vector3d reached =
          ForwardKinematics(model, solution).end_effector.translation();
      ASSERT_TRUE(MatricesNear(reached, p, kTolerance));
    }
    EXPECT_LE(ik.elbow_up(1), 0.0);
    EXPECT_GE(ik.elbow_down(1), 0.0);
    // One of the two is the configuration we started from.
    const double d_up =
        std::abs(std::remainder(ik.elbow_up(1) - q(1), 2 * M_PI));
    const double d_down =
        std::abs(std::remainder(ik.elbow_down(1) - q(1), 2 * M_PI));
    ASSERT_LT(std::min(d_up, d_down), 1e-6);
  }
}

TEST(TwoLinkIk, OutsideTheWorkspaceIsReported) {
  // |a1 - a2| = 0.2 <= r <= a1 + a2 = 1.8.
  EXPECT_FALSE(TwoLinkInverseKinematics(1.0, 0.8, 1.9, 0.0).reachable);
  EXPECT_FALSE(TwoLinkInverseKinematics(1.0, 0.8, 0.1, 0.0).reachable);
  const TwoLinkIkResult far = TwoLinkInverseKinematics(1.0, 0.8, 0.0, 2.5);
  EXPECT_FALSE(far.reachable);
  EXPECT_GT(far.c2, 1.0);
  EXPECT_TRUE(TwoLinkInverseKinematics(1.0, 0.8, 1.8, 0.0).reachable);
}

class NumericIk : public ::testing::TestWithParam<IkMethod> {};

TEST_P(NumericIk, ReachesRandomPosesOfThePanda) {
  const RobotModel model = testing::LoadDataset("panda");
  std::mt19937 rng(41);
  std::normal_distribution<double> small(0.0, 0.2);
  IkOptions options;
  options.method = GetParam();
  int converged = 0;
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    const Eigen::Isometry3d target = ForwardKinematics(model, q).end_effector;
    Eigen::VectorXd q0 = q;
    for (int i = 0; i < 7; ++i) q0(i) += small(rng);
    const IkResult ik = SolveInverseKinematics(model, target, q0, options);
    if (!ik.converged) continue;
    ++converged;
    const Eigen::Isometry3d reached =
        ForwardKinematics(model, ik.q).end_effector;
    ASSERT_TRUE(MatricesNear(reached.matrix(), target.matrix(), 1e-9));
  }
  EXPECT_GE(converged, 48);
}

TEST_P(NumericIk, ReachesRandomPointsOfThePlanarArm) {
  const RobotModel model = testing::LoadDataset("uarm2");
  std::mt19937 rng(42);
  std::normal_distribution<double> small(0.0, 0.2);
  IkOptions options;
  options.method = GetParam();
  options.task = IkTask::kPlanarPose;
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    const Eigen::Isometry3d target = ForwardKinematics(model, q).end_effector;
    Eigen::VectorXd q0 = q;
    for (int i = 0; i < 3; ++i) q0(i) += small(rng);
    const IkResult ik = SolveInverseKinematics(model, target, q0, options);
    if (std::abs(std::sin(q(1))) < 0.05) continue;  // near a singularity
    ASSERT_TRUE(ik.converged) << ik.message;
    ASSERT_TRUE(
        MatricesNear(ForwardKinematics(model, ik.q).end_effector.matrix(),
                     target.matrix(),
                     1e-9));
  }
}

INSTANTIATE_TEST_SUITE_P(Methods,
                         NumericIk,
                         ::testing::Values(IkMethod::kDampedLeastSquares,
                                           IkMethod::kJacobianInverse));

TEST(NumericIk, UnreachableTargetReportsNonConvergence) {
  const RobotModel model = testing::LoadDataset("planar2");
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() << 3.0, 0.0, 0.0;  // beyond a1 + a2 = 1.8
  IkOptions options;
  options.task = IkTask::kPosition;
  options.max_iterations = 200;
  const IkResult ik =
      SolveInverseKinematics(model, target, Eigen::Vector2d(0.1, 0.2), options);
  EXPECT_FALSE(ik.converged);
  EXPECT_NEAR(ik.error, 1.2, 1e-3);  // the closest point is 1.8 m away
  // Stretched out, the arm is singular (det J = a1 a2 s2 = 0).
  EXPECT_TRUE(ik.singular);
  EXPECT_THAT(ik.message, ::testing::HasSubstr("not converged"));
}

}  // namespace
}  // namespace ident
