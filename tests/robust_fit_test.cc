// Robust fitting: outliers of 20 sigma in 5 % of the samples barely move a
// robust estimate but ruin OLS; the Ceres cost's Jacobian is checked.
#include "ident/estimation/robust_fit.h"

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <Eigen/QR>

#include <random>

#include "ident/dynamics/regressor.h"
#include "ident/estimation/base_parameters.h"
#include "ident/estimation/identification.h"
#include "ident/logs/measurement_simulation.h"
#include "tests/test_support.h"

namespace ident {
namespace {

TEST(RobustFit, TheRowResidualsJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  Eigen::VectorXd w(7), beta(7);
  for (int i = 0; i < 7; ++i) {
    w(i) = normal(rng);
    beta(i) = normal(rng);
  }
  std::unique_ptr<ceres::CostFunction> cost(NewTorqueRowResidual(w, 0.3, 0.2));
  ceres::NumericDiffOptions numeric;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(cost.get(), no_manifolds, numeric);
  ceres::GradientChecker::ProbeResults results;
  const double* parameters[] = {beta.data()};
  EXPECT_TRUE(checker.Probe(parameters, 1e-9, &results)) << results.error_log;
}

// The fit and its std do not depend on the parameters' units: with one
// column of W scaled by 1e6 and another by 1e-6 (those parameters in other
// units) the fit is the same in those units. Ceres' covariance is taken
// on the column-scaled problem: on the raw one it refused a long Panda log
// whose J^T J had a reciprocal condition number near 1e-15.
TEST(RobustFit, IndependentOfTheParametersUnits) {
  const RobotModel model = testing::LoadDataset("panda");
  const int n = model.num_joints();
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::VectorXd::Constant(n, 0.2);
  const JointLog log =
      SimulateMeasurements(model, *model.parameters(),
                           testing::FourierTrajectory(model, 20.0, 100.0, 5, 11),
                           SimulationOptions{}, noise)
          .log;
  const BaseParameters base = ComputeBaseParameters(model);
  const Eigen::MatrixXd W =
      BaseRegressor(base, ObservationMatrix(model, log.q, log.qd, log.qdd));
  Eigen::VectorXd tau(W.rows());
  for (Eigen::Index s = 0; s < log.num_samples(); ++s) {
    tau.segment(s * n, n) = log.tau.row(s).transpose();
  }
  const Eigen::VectorXd beta0 = W.colPivHouseholderQr().solve(tau);
  const RobustFit plain = FitRobustly(W, tau, n, beta0, RobustLoss::kHuber);
  ASSERT_TRUE(plain.converged) << plain.message;
  Eigen::VectorXd units = Eigen::VectorXd::Ones(W.cols());
  units(0) = 1e6;
  units(W.cols() - 1) = 1e-6;
  const RobustFit other =
      FitRobustly(W * units.asDiagonal(), tau, n, beta0.cwiseQuotient(units),
                  RobustLoss::kHuber);
  ASSERT_TRUE(other.converged) << other.message;
  const auto in_std = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return (a - b).cwiseQuotient(plain.beta_std).cwiseAbs().maxCoeff();
  };
  EXPECT_LT(in_std(other.beta.cwiseProduct(units), plain.beta), 1e-6);
  EXPECT_LT(in_std(other.beta_std.cwiseProduct(units), plain.beta_std), 1e-6);
}

// The error of an estimate in units of the clean OLS fit's std: the RMS
// over the base parameters of (estimate - truth) / std.
double Error(const IdentificationResult& r,
             const Eigen::VectorXd& truth,
             const Eigen::VectorXd& std) {
  return std::sqrt(((r.beta - truth).cwiseQuotient(std)).squaredNorm() /
                   truth.size());
}

struct OutlierCase {
  std::string model;
  bool one_sided;
  // OLS on the log with outliers is at least this many times worse than on
  // the clean log. For outliers of either sign the noise variance grows by
  // 1 + 0.05 * 20^2 = 21, so sqrt(21) = 4.6 times is what to expect (3.5
  // leaves room for the spread over seeds); one-sided ones bias OLS too.
  double ols_worse;
  // Huber's loss is not redescending: one-sided outliers bias it (by about
  // 1.8x the clean error here), where Cauchy and Tukey stay within 1.5x.
  double huber_worse;
};

void PrintTo(const OutlierCase& c, std::ostream* os) {
  *os << c.model << (c.one_sided ? ", one-sided" : ", either sign");
}

class Outliers : public ::testing::TestWithParam<OutlierCase> {};

TEST_P(Outliers, RobustLossesIgnoreThemOlsDoesNot) {
  const RobotModel model = testing::LoadDataset(GetParam().model);
  const int n = model.num_joints();
  const JointLog trajectory =
      testing::FourierTrajectory(model, 20.0, 100.0, 5, 11);
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    MeasurementNoise noise;
    noise.torque_sigma = Eigen::VectorXd::Constant(n, 0.2);
    SimulationOptions sim;
    sim.seed = seed;
    const SimulatedLog clean = SimulateMeasurements(
        model, *model.parameters(), trajectory, sim, noise);
    noise.outlier_fraction = 0.05;
    noise.outlier_size = 20.0;
    noise.outliers_one_sided = GetParam().one_sided;
    const SimulatedLog dirty = SimulateMeasurements(
        model, *model.parameters(), trajectory, sim, noise);
    ASSERT_GT(dirty.num_outliers, 0);
    IdentificationOptions ols;
    ols.method = EstimationMethod::kOls;
    const IdentificationResult reference = Identify(model, clean.log, ols);
    ASSERT_EQ(reference.termination_type, TerminationType::kConverged);
    const Eigen::VectorXd truth =
        reference.base.K * model.ToVector(*model.parameters());
    const double clean_error = Error(reference, truth, reference.beta_std);
    const double ols_dirty =
        Error(Identify(model, dirty.log, ols), truth, reference.beta_std);
    EXPECT_GE(ols_dirty, GetParam().ols_worse * clean_error) << "seed " << seed;
    for (const RobustLoss loss :
         {RobustLoss::kHuber, RobustLoss::kCauchy, RobustLoss::kTukey}) {
      IdentificationOptions robust = ols;
      robust.loss = loss;
      const IdentificationResult r = Identify(model, dirty.log, robust);
      ASSERT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
      ASSERT_TRUE(r.robust.has_value());
      const double error = Error(r, truth, reference.beta_std);
      const double bound =
          loss == RobustLoss::kHuber ? GetParam().huber_worse : 1.5;
      EXPECT_LE(error, bound * clean_error)
          << RobustLossName(loss) << " seed " << seed << ": " << error
          << " vs clean OLS " << clean_error << ", dirty OLS " << ols_dirty;
      // Nearly every outlier row (n per outlier sample) is down-weighted.
      EXPECT_GE(r.robust->down_weighted, 0.9 * n * dirty.num_outliers)
          << RobustLossName(loss);
      EXPECT_TRUE(r.beta_std.allFinite());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Models,
    Outliers,
    ::testing::Values(OutlierCase{"puma560", false, 3.5, 1.5},
                      OutlierCase{"panda", false, 3.5, 1.5},
                      OutlierCase{"puma560", true, 5.0, 2.0},
                      OutlierCase{"panda", true, 5.0, 2.0}),
    [](const ::testing::TestParamInfo<OutlierCase>& info) {
      return info.param.model +
             (info.param.one_sided ? "OneSided" : "EitherSign");
    });

}  // namespace
}  // namespace ident
