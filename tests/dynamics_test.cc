#include "ident/dynamics/dynamics.h"

#include <gtest/gtest.h>

#include <random>

#include "ident/dynamics/dynamic_bounds.h"
#include "ident/dynamics/simulation.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using testing::MatricesNear;

constexpr double kTolerance = 1e-10;  // sums of ~100 O(1..10) products
constexpr double kStep = 1e-6;
// Central differences of M(q) (entries up to ~10): h^2 truncation plus
// eps * 10 / h round-off, about 1e-9.
constexpr double kFiniteDifferenceTolerance = 1e-7;

class ShippedModelDynamics : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    // All four drive kinds, so that every term of the equation is present.
    const RobotModel loaded = testing::LoadDataset(GetParam());
    model_.emplace(testing::WithDrive(loaded, {true, true, true, true}));
  }
  std::optional<RobotModel> model_;
};

TEST_P(ShippedModelDynamics, MassMatrixIsSymmetricPositiveDefinite) {
  std::mt19937 rng(10);
  for (int trial = 0; trial < 200; ++trial) {
    const DynamicParameters p = testing::RandomParameters(*model_, &rng);
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(*model_, &rng, &q, &qd, &qdd);
    const Eigen::MatrixXd M = MassMatrix(*model_, p, q);
    ASSERT_TRUE(MatricesNear(M, M.transpose(), 1e-14));
    ASSERT_EQ(M.llt().info(), Eigen::Success);
  }
}

TEST_P(ShippedModelDynamics, CompositeRigidBodyEqualsNewtonEulerColumns) {
  std::mt19937 rng(11);
  const int n = model_->num_joints();
  for (int trial = 0; trial < 100; ++trial) {
    const DynamicParameters p = testing::RandomParameters(*model_, &rng);
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(*model_, &rng, &q, &qd, &qdd);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    const Eigen::VectorXd bias = InverseDynamics(*model_, p, q, zero, zero);
    Eigen::MatrixXd M_rnea(n, n);
    for (int j = 0; j < n; ++j) {
      M_rnea.col(j) =
          InverseDynamics(*model_, p, q, zero, Eigen::VectorXd::Unit(n, j)) -
          bias;
    }
    ASSERT_TRUE(MatricesNear(MassMatrix(*model_, p, q), M_rnea, kTolerance));
  }
}

TEST_P(ShippedModelDynamics, MassMatrixDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 20; ++trial) {
    const DynamicParameters p = testing::RandomParameters(*model_, &rng);
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(*model_, &rng, &q, &qd, &qdd);
    const std::vector<Eigen::MatrixXd> dM =
        MassMatrixDerivatives(*model_, p, q);
    for (int k = 0; k < model_->num_joints(); ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp(k) += kStep;
      qm(k) -= kStep;
      const Eigen::MatrixXd fd =
          (MassMatrix(*model_, p, qp) - MassMatrix(*model_, p, qm)) /
          (2 * kStep);
      ASSERT_TRUE(MatricesNear(dM[k], fd, kFiniteDifferenceTolerance))
          << "dM/dq" << k + 1;
    }
  }
}

TEST_P(ShippedModelDynamics, MdotMinusTwoCIsSkewSymmetric) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 50; ++trial) {
    const DynamicParameters p = testing::RandomParameters(*model_, &rng);
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(*model_, &rng, &q, &qd, &qdd);
    // Mdot along the motion, by central differences (independent of the
    // analytic dM/dq used inside C).
    const Eigen::MatrixXd M_dot = (MassMatrix(*model_, p, q + kStep * qd) -
                                   MassMatrix(*model_, p, q - kStep * qd)) /
                                  (2 * kStep);
    const Eigen::MatrixXd N = M_dot - 2 * CoriolisMatrix(*model_, p, q, qd);
    ASSERT_TRUE(MatricesNear(N + N.transpose(),
                             Eigen::MatrixXd::Zero(N.rows(), N.cols()),
                             kFiniteDifferenceTolerance));
  }
}

TEST_P(ShippedModelDynamics, EquationTermsAddUpToNewtonEuler) {
  std::mt19937 rng(14);
  for (int trial = 0; trial < 100; ++trial) {
    const DynamicParameters p = testing::RandomParameters(*model_, &rng);
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(*model_, &rng, &q, &qd, &qdd);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model_->num_joints());
    // C qd + G + F = RNEA(q, qd, 0).
    const Eigen::VectorXd lhs = CoriolisMatrix(*model_, p, q, qd) * qd +
                                GravityTorque(*model_, p, q) +
                                FrictionTorque(*model_, p, qd);
    ASSERT_TRUE(MatricesNear(
        lhs, InverseDynamics(*model_, p, q, qd, zero), kTolerance));
    // And with M qdd, the whole equation.
    ASSERT_TRUE(MatricesNear(lhs + MassMatrix(*model_, p, q) * qdd,
                             InverseDynamics(*model_, p, q, qd, qdd),
                             kTolerance));
  }
}

TEST_P(ShippedModelDynamics, ForwardDynamicsInvertsInverseDynamics) {
  std::mt19937 rng(15);
  for (int trial = 0; trial < 100; ++trial) {
    const DynamicParameters p = testing::RandomParameters(*model_, &rng);
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(*model_, &rng, &q, &qd, &qdd);
    const Eigen::VectorXd tau = InverseDynamics(*model_, p, q, qd, qdd);
    ASSERT_TRUE(
        MatricesNear(ForwardDynamics(*model_, p, q, qd, tau), qdd, 1e-8));
  }
}

TEST_P(ShippedModelDynamics, GravityTorqueIsTheGradientOfPotentialEnergy) {
  std::mt19937 rng(16);
  const DynamicParameters p = testing::RandomParameters(*model_, &rng);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(*model_, &rng, &q, &qd, &qdd);
    Eigen::VectorXd gradient(model_->num_joints());
    for (int k = 0; k < model_->num_joints(); ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp(k) += kStep;
      qm(k) -= kStep;
      gradient(k) =
          (PotentialEnergy(*model_, p, qp) - PotentialEnergy(*model_, p, qm)) /
          (2 * kStep);
    }
    ASSERT_TRUE(MatricesNear(GravityTorque(*model_, p, q), gradient, 1e-6));
  }
}

// Without friction or torque the energy T + U is conserved: RK4 at step h
// drifts by O(h^4) per unit time.
TEST_P(ShippedModelDynamics, Rk4SimulationConservesEnergy) {
  std::mt19937 rng(17);
  DynamicParameters p = testing::RandomParameters(*model_, &rng);
  p.drive.bottomRows<3>().setZero();  // keep rotor inertia, drop friction
  Eigen::VectorXd q, qd, qdd;
  testing::RandomState(*model_, &rng, &q, &qd, &qdd);
  const int n = model_->num_joints();
  const TorqueLaw no_torque =
      [n](double, const Eigen::VectorXd&, const Eigen::VectorXd&) {
        return Eigen::VectorXd::Zero(n);
      };
  const SimulationResult sim =
      SimulateRk4(*model_, p, q, qd, no_torque, 1e-3, 2000);
  auto energy = [&](int k) {
    const Eigen::VectorXd qk = sim.q.row(k).transpose();
    const Eigen::VectorXd qdk = sim.qd.row(k).transpose();
    return KineticEnergy(*model_, p, qk, qdk) + PotentialEnergy(*model_, p, qk);
  };
  const double E0 = energy(0);
  const double scale =
      std::max(1.0, std::abs(E0)) + KineticEnergy(*model_, p, q, qd);
  double worst = 0.0;
  for (int k = 0; k < sim.t.size(); k += 50) {
    worst = std::max(worst, std::abs(energy(k) - E0));
  }
  EXPECT_LT(worst / scale, 1e-6) << "E0 = " << E0;
}

// With a torque and viscous friction the energy changes by the work done:
// E(T) - E(0) = integral of qd . (tau - fv qd) dt (Simpson's rule on the
// recorded samples).
TEST_P(ShippedModelDynamics, Rk4SimulationKeepsThePowerBalance) {
  std::mt19937 rng(20);
  DynamicParameters p = testing::RandomParameters(*model_, &rng);
  p.drive.row(2).setZero();  // no Coulomb (discontinuous) friction
  p.drive.row(3).setZero();  // no offset
  Eigen::VectorXd q, qd, qdd;
  testing::RandomState(*model_, &rng, &q, &qd, &qdd);
  const int n = model_->num_joints();
  const TorqueLaw torque =
      [n](double t, const Eigen::VectorXd&, const Eigen::VectorXd&) {
        Eigen::VectorXd tau(n);
        for (int i = 0; i < n; ++i) tau(i) = 0.5 * std::sin(2 * t + i);
        return tau;
      };
  const int steps = 1000;  // even, for Simpson's rule
  const SimulationResult sim =
      SimulateRk4(*model_, p, q, qd, torque, 1e-3, steps);
  Eigen::VectorXd power(steps + 1);
  for (int k = 0; k <= steps; ++k) {
    const Eigen::VectorXd qdk = sim.qd.row(k).transpose();
    const Eigen::VectorXd friction = FrictionTorque(*model_, p, qdk);
    power(k) = qdk.dot(sim.tau.row(k).transpose() - friction);
  }
  double work = power(0) + power(steps);
  for (int k = 1; k < steps; ++k) work += (k % 2 ? 4 : 2) * power(k);
  work *= 1e-3 / 3;
  auto energy = [&](int k) {
    const Eigen::VectorXd qk = sim.q.row(k).transpose();
    const Eigen::VectorXd qdk = sim.qd.row(k).transpose();
    return KineticEnergy(*model_, p, qk, qdk) + PotentialEnergy(*model_, p, qk);
  };
  const double delta = energy(steps) - energy(0);
  EXPECT_NEAR(delta, work, 1e-6 * std::max(1.0, std::abs(energy(0))))
      << "work " << work;
}

TEST_P(ShippedModelDynamics, BoundsHoldAtFreshSamples) {
  const RobotModel& model = *model_;
  std::mt19937 rng(18);
  const DynamicParameters p = testing::RandomParameters(model, &rng);
  const DynamicBounds b = EstimateDynamicBounds(model, p, 2000, 19);
  EXPECT_GT(b.mu1, 0.0);
  EXPECT_GE(b.mu2, b.mu1);
  // Sample extremes over 2000 draws: fresh draws exceed them only rarely
  // and by little.
  int exceeded = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.num_joints());
    const double v =
        RigidBodyInverseDynamics(model, p, q, qd, zero, Eigen::Vector3d::Zero())
            .norm();
    exceeded += GravityTorque(model, p, q).norm() > b.g_b * 1.05;
    exceeded += v > b.v_b * qd.squaredNorm() * 1.05;
  }
  EXPECT_LE(exceeded, 4);
}

INSTANTIATE_TEST_SUITE_P(AllModels,
                         ShippedModelDynamics,
                         ::testing::ValuesIn(testing::ShippedModels()));

TEST(Dynamics, CoulombFrictionUsesTheMotorVelocityUnderCoupling) {
  // TX40: motor 6 turns with qd5 + qd6, so its Coulomb term switches on the
  // sum, and acts on both joints.
  const RobotModel model = testing::LoadDataset("tx40");
  DynamicParameters p = model.ZeroParameters();
  p.drive(2, 5) = 2.0;  // fc6
  Eigen::VectorXd qd = Eigen::VectorXd::Zero(6);
  qd(4) = 1.0;
  qd(5) = -0.4;
  const Eigen::VectorXd F = FrictionTorque(model, p, qd);
  EXPECT_DOUBLE_EQ(F(4), 2.0);
  EXPECT_DOUBLE_EQ(F(5), 2.0);
  qd(5) = -1.4;
  EXPECT_DOUBLE_EQ(FrictionTorque(model, p, qd)(5), -2.0);
}

TEST(Dynamics, IndefiniteMassMatrixIsReportedNotInverted) {
  const RobotModel model = testing::LoadDataset("planar2");
  DynamicParameters p = model.ZeroParameters();
  p.links(0, 1) = -1.0;  // negative mass
  p.links(9, 1) = -1.0;
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(2);
  EXPECT_THROW(ForwardDynamics(model, p, z, z, z), InputError);
}

}  // namespace
}  // namespace ident
