// Stribeck and sigmoid friction fitted jointly with the base parameters:
// analytic Jacobians, and a log simulated with Stribeck friction.
#include "ident/estimation/nonlinear_friction.h"

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <random>

#include "ident/dynamics/dynamics.h"
#include "ident/estimation/identification.h"
#include "tests/test_support.h"

namespace ident {
namespace {

class FrictionJacobian : public ::testing::TestWithParam<FrictionModel> {};

TEST_P(FrictionJacobian, MatchesFiniteDifferences) {
  const FrictionModel model = GetParam();
  Eigen::VectorXd w(4), beta(4);
  w << 0.3, -1.2, 0.7, 2.0;
  beta << 0.1, 0.2, -0.3, 0.05;
  Eigen::VectorXd phi(FrictionParameterCount(model));
  if (model == FrictionModel::kStribeck) {
    phi << 0.8, 1.1, std::log(0.15), std::log(1.7), 0.4;
  } else {
    phi << 1.6, 15.0, 0.02, 0.4;
  }
  // Where the curves bend (far out their derivatives vanish below the
  // finite differences' round-off).
  for (const double v : {-0.25, -0.12, 0.05, 0.2}) {
    std::unique_ptr<ceres::CostFunction> cost(
        NewFrictionRowResidual(w, v, 0.7, 0.2, model));
    const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
    ceres::GradientChecker checker(cost.get(), no_manifolds, {});
    ceres::GradientChecker::ProbeResults results;
    const double* blocks[] = {beta.data(), phi.data()};
    EXPECT_TRUE(checker.Probe(blocks, 1e-6, &results))
        << "v = " << v << ": " << results.error_log;
  }
}

// Far out on a steep Stribeck curve (|v| / vs)^delta overflows: the curve is
// then Coulomb plus viscous and its shape derivatives are 0, not inf * 0 =
// NaN (a NaN Jacobian made Ceres stop with FAILURE on logs without a
// Stribeck effect, where delta runs away).
TEST(StribeckCurve, FiniteWhereTheBreakawayHasDiedOut) {
  const double fc = 0.8, fs = 1.1, fv = 0.4;
  const double phi[] = {fc, fs, std::log(0.1), std::log(3000.0), fv};
  for (const double v : {-2.0, 1.5}) {
    double g[5];
    const double f = FrictionTorque(FrictionModel::kStribeck, phi, v, g);
    EXPECT_DOUBLE_EQ(f, fc * (v > 0 ? 1 : -1) + fv * v);
    EXPECT_EQ(g[2], 0.0);
    EXPECT_EQ(g[3], 0.0);
    EXPECT_DOUBLE_EQ(g[0], v > 0 ? 1 : -1);
  }
}

INSTANTIATE_TEST_SUITE_P(Models,
                         FrictionJacobian,
                         ::testing::Values(FrictionModel::kStribeck,
                                           FrictionModel::kSigmoid),
                         [](const auto& info) {
                           return std::string(FrictionModelName(info.param));
                         });

// PUMA 560 torques with friction curves on every joint and 0.2 N m noise:
// Stribeck with a breakaway 1.6x Coulomb below 0.15 rad/s, or a sigmoid
// whose slope at rest is 1 / (0.05 rad/s), shifted by 0.02 rad/s.
class FrictionCurves : public ::testing::TestWithParam<FrictionModel> {};

TEST_P(FrictionCurves, RecoveredWithinTheirUncertaintyAndBetterInertia) {
  const FrictionModel kind = GetParam();
  const RobotModel model = testing::LoadDataset("puma560");
  const int n = model.num_joints();
  DynamicParameters rigid = *model.parameters();
  Eigen::MatrixXd curves(n, FrictionParameterCount(kind));
  for (int j = 0; j < n; ++j) {
    const double fc = rigid.drive(2, j), fv = rigid.drive(1, j);
    if (kind == FrictionModel::kStribeck) {
      curves.row(j) << fc, 1.6 * fc, std::log(0.15), std::log(2.0), fv;
    } else {
      curves.row(j) << 2.0 * fc, 20.0, 0.02, fv;
    }
    rigid.drive(1, j) = rigid.drive(2, j) = 0.0;  // the curves replace them
  }
  JointLog log = testing::FourierTrajectory(model, 60.0, 100.0, 5, 11);
  log.tau.resize(log.num_samples(), n);
  log.has_torque = true;
  std::mt19937 rng(21);
  std::normal_distribution<double> noise(0.0, 0.2);
  for (Eigen::Index k = 0; k < log.num_samples(); ++k) {
    Eigen::VectorXd tau = InverseDynamics(model,
                                          rigid,
                                          log.q.row(k).transpose(),
                                          log.qd.row(k).transpose(),
                                          log.qdd.row(k).transpose());
    for (int j = 0; j < n; ++j) {
      tau(j) += FrictionTorque(kind,
                               Eigen::RowVectorXd(curves.row(j)).data(),
                               log.qd(k, j),
                               nullptr) +
                noise(rng);
    }
    log.tau.row(k) = tau.transpose();
  }
  IdentificationOptions options;
  options.method = EstimationMethod::kOls;
  options.friction = kind;
  const IdentificationResult r = Identify(model, log, options);
  ASSERT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
  ASSERT_TRUE(r.friction.has_value());
  const FrictionFit& fit = *r.friction;
  ASSERT_TRUE(fit.converged) << fit.message;
  for (int j = 0; j < n; ++j) {
    for (int k = 0; k < curves.cols(); ++k) {
      EXPECT_NEAR(fit.friction(j, k), curves(j, k), 4 * fit.friction_std(j, k))
          << "joint " << j + 1 << " " << FrictionParameterNames(kind)[k];
    }
  }
  // The other base parameters: closer to the truth than the linear fit's.
  const Eigen::VectorXd truth = r.base.K * model.ToVector(rigid);
  double nonlinear = 0.0, linear = 0.0;
  for (size_t i = 0; i < fit.kept.size(); ++i) {
    const int k = fit.kept[i];
    nonlinear += std::pow((fit.beta(i) - truth(k)) / fit.beta_std(i), 2);
    linear += std::pow((r.beta(k) - truth(k)) / fit.beta_std(i), 2);
  }
  EXPECT_LT(nonlinear, 0.5 * linear) << nonlinear << " vs " << linear;
  EXPECT_LT(fit.relative_error, r.relative_error);
}

INSTANTIATE_TEST_SUITE_P(Models,
                         FrictionCurves,
                         ::testing::Values(FrictionModel::kStribeck,
                                           FrictionModel::kSigmoid),
                         [](const auto& info) {
                           return std::string(FrictionModelName(info.param));
                         });

}  // namespace
}  // namespace ident
