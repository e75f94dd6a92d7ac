// Physically consistent estimation: the log-Cholesky map, its Jacobian, and
// fits that keep every link valid while matching the data.
#include "ident/estimation/consistent_fit.h"

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <random>

#include "ident/estimation/identification.h"
#include "ident/logs/measurement_simulation.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using Link = Eigen::Matrix<double, 10, 1>;

TEST(LogCholesky, EveryThetaGivesAValidLinkAndRoundTrips) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 200; ++trial) {
    Link theta;
    for (int k = 0; k < 10; ++k) theta(k) = normal(rng);
    Link link;
    LinkFromLogCholesky(theta.data(), link.data());
    EXPECT_GT(link(0), 0.0);
    EXPECT_TRUE(IsPhysicallyValid(link, 1e-12)) << link.transpose();
    EXPECT_TRUE(testing::MatricesNear(LogCholeskyFromLink(link), theta, 1e-9));
  }
}

TEST(LogCholesky, ShippedLinksRoundTrip) {
  const RobotModel model = testing::LoadDataset("panda");
  for (int i = 0; i < model.num_joints(); ++i) {
    const Link link = model.parameters()->links.col(i);
    Link back;
    LinkFromLogCholesky(LogCholeskyFromLink(link).data(), back.data());
    EXPECT_TRUE(testing::MatricesNear(back, link, 1e-12)) << "link " << i + 1;
  }
}

TEST(ConsistentFit, TheDataCostsJacobianMatchesFiniteDifferences) {
  const RobotModel model = testing::LoadDataset("uarm2");
  const BaseParameters base = ComputeBaseParameters(model);
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  const int r = base.rank, n = model.num_joints();
  const int drive = model.num_parameters() - 10 * n;
  Eigen::MatrixXd R(r, r);
  Eigen::VectorXd z(r);
  for (int i = 0; i < r; ++i) {
    z(i) = normal(rng);
    for (int j = 0; j < r; ++j) R(i, j) = j >= i ? normal(rng) : 0.0;
  }
  std::unique_ptr<ceres::CostFunction> cost(
      NewConsistentDataCost(model, base, R, z));
  std::vector<Eigen::VectorXd> values;
  for (int i = 0; i < n; ++i) values.push_back(Eigen::VectorXd::Random(10));
  values.push_back(Eigen::VectorXd::Random(drive));
  std::vector<const double*> blocks;
  for (const Eigen::VectorXd& v : values) blocks.push_back(v.data());
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(cost.get(), no_manifolds, {});
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(blocks.data(), 1e-7, &results))
      << results.error_log;
}

TEST(ConsistentFit, ThePriorCostsJacobianMatchesFiniteDifferences) {
  Link reference;
  reference << 2, 0.1, -0.2, 0.05, 0.03, 0.001, 0.04, -0.002, 0.003, 0.02;
  std::unique_ptr<ceres::CostFunction> cost(NewLinkPriorCost(reference, 3.0));
  Link theta;
  theta << 0.3, -0.5, 0.2, 0.1, 0.4, -0.3, 0.2, 0.1, -0.2, 0.3;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(cost.get(), no_manifolds, {});
  ceres::GradientChecker::ProbeResults results;
  const double* blocks[] = {theta.data()};
  EXPECT_TRUE(checker.Probe(blocks, 1e-7, &results)) << results.error_log;
}

// The model to identify with, without its nominal parameters: the fit then
// starts from unit-mass links, not from the truth.
RobotModel WithoutParameters(const RobotModel& model) {
  RobotDescription d = model.description();
  d.parameters.reset();
  return RobotModel(d);
}

// 20 s of the model's Fourier test trajectory at 100 Hz, simulated from its
// own parameters with Gaussian torque noise of `torque_sigma` [N m].
SimulatedLog SimulatedTestLog(const RobotModel& truth, double torque_sigma) {
  const JointLog trajectory =
      testing::FourierTrajectory(truth, 20.0, 100.0, 5, 11);
  MeasurementNoise noise;
  noise.torque_sigma =
      Eigen::VectorXd::Constant(truth.num_joints(), torque_sigma);
  return SimulateMeasurements(
      truth, *truth.parameters(), trajectory, {}, noise);
}

class Consistent : public ::testing::TestWithParam<std::string> {};

TEST_P(Consistent, NoiseFreeDataGiveTheTrueBaseWithValidLinks) {
  const RobotModel truth = testing::LoadDataset(GetParam());
  const RobotModel model = WithoutParameters(truth);
  const SimulatedLog sim = SimulatedTestLog(truth, 0.0);
  IdentificationOptions options;
  options.method = EstimationMethod::kOls;
  options.physically_consistent = true;
  const IdentificationResult r = Identify(model, sim.log, options);
  ASSERT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
  ASSERT_TRUE(r.consistent.has_value());
  EXPECT_TRUE(r.consistent->converged) << r.consistent->message;
  EXPECT_TRUE(r.consistent->all_links_valid);
  const Eigen::VectorXd expected =
      r.base.K * truth.ToVector(*truth.parameters());
  for (int k = 0; k < r.base.rank; ++k) {
    EXPECT_NEAR(r.consistent->beta(k),
                expected(k),
                1e-6 * std::max(1.0, std::abs(expected(k))))
        << r.base.combinations[k];
  }
}

TEST_P(Consistent, OnNoisyDataItCostsUnderOnePercentOfRelativeError) {
  const RobotModel truth = testing::LoadDataset(GetParam());
  const RobotModel model = WithoutParameters(truth);
  const SimulatedLog sim = SimulatedTestLog(truth, 0.2);
  for (const EstimationMethod method :
       {EstimationMethod::kOls, EstimationMethod::kWls}) {
    IdentificationOptions options;
    options.method = method;
    options.physically_consistent = true;
    const IdentificationResult r = Identify(model, sim.log, options);
    ASSERT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
    ASSERT_TRUE(r.consistent->converged) << r.consistent->message;
    EXPECT_TRUE(r.consistent->all_links_valid);
    EXPECT_LE(r.consistent->relative_error, 1.01 * r.relative_error)
        << r.consistent->relative_error << " vs " << r.relative_error;
  }
}

// The standard normal's p-quantile, by bisection of its distribution
// function (std::erfc): accurate to 1e-12, enough for a test bound.
double NormalQuantile(double p) {
  double lo = -10, hi = 10;
  while (hi - lo > 1e-12) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Wilson and Hilferty's cube-root normal approximation of the p-quantile of
// chi^2 with nu degrees of freedom, from the standard normal quantile z_p
// (within 0.1 % of the exact value for nu above 100).
double ChiSquaredQuantile(double nu, double z_p) {
  const double h = 2.0 / (9.0 * nu);
  return nu * std::pow(1.0 - h + z_p * std::sqrt(h), 3);
}

// The block bootstrap's std of the consistent base parameters, over 20 seeds
// of a simulated PUMA log with white torque noise:
// - it covers the consistent estimate's errors: per seed the mean of
//   z^2 = (error / bootstrap std)^2, times (B - 3) / (B - 1) since a std from
//   B resamples makes z Student-t with B - 1 degrees of freedom, has
//   E = 1 (TestMeanZSquared: a std 20 % off fails it);
// - it is no wider than the least-squares std, which the consistency bounds
//   can only narrow: per parameter, sum over seeds of (B - 1) ratio^2 below
//   chi^2 with S (B - 1) degrees of freedom at 1 % over all parameters.
//   (Measured: the geometric-mean ratio is 0.79, the consistent estimate's
//   errors over the least-squares std have mean z^2 0.75.)
TEST(ConsistentFit, BootstrapStdCoversTheErrorsAndIsNoWiderThanLeastSquares) {
  const RobotModel truth = testing::LoadDataset("puma560");
  const RobotModel model = WithoutParameters(truth);
  const JointLog trajectory =
      testing::FourierTrajectory(truth, 20.0, 100.0, 5, 11);
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::VectorXd::Constant(truth.num_joints(), 0.2);
  constexpr int kSeeds = 20;
  constexpr int kResamples = 25;
  std::vector<double> per_seed;
  Eigen::VectorXd ratio_chi2;
  for (std::uint32_t seed = 1; seed <= kSeeds; ++seed) {
    SimulationOptions simulation;
    simulation.seed = seed;
    const SimulatedLog sim = SimulateMeasurements(
        truth, *truth.parameters(), trajectory, simulation, noise);
    IdentificationOptions options;
    options.method = EstimationMethod::kOls;
    options.physically_consistent = true;
    options.consistent.bootstrap = kResamples;
    options.consistent.bootstrap_seed = seed;
    const IdentificationResult r = Identify(model, sim.log, options);
    ASSERT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
    const ConsistentSummary& c = *r.consistent;
    ASSERT_EQ(c.bootstrap, kResamples);
    ASSERT_EQ(c.beta_std.size(), r.base.rank);
    const Eigen::VectorXd expected =
        r.base.K * truth.ToVector(*truth.parameters());
    per_seed.push_back(testing::SeedZSquared(c.beta - expected, c.beta_std) *
                       (kResamples - 3.0) / (kResamples - 1.0));
    if (ratio_chi2.size() == 0) ratio_chi2.setZero(r.base.rank);
    ratio_chi2 +=
        (kResamples - 1.0) * (c.beta_std.array() / r.beta_std.array()).square()
                                 .matrix();
  }
  const testing::MeanZSquared z2 = testing::TestMeanZSquared(per_seed);
  EXPECT_TRUE(z2.Holds()) << "mean z^2 " << z2.mean << " +- "
                          << z2.standard_error << ", t " << z2.t;
  // One-sided 1 % over all parameters: z of 1 - 0.01 / rank.
  const int rank = static_cast<int>(ratio_chi2.size());
  const double upper = ChiSquaredQuantile(kSeeds * (kResamples - 1.0),
                                          NormalQuantile(1.0 - 0.01 / rank));
  for (int k = 0; k < rank; ++k) {
    EXPECT_LT(ratio_chi2(k), upper) << "parameter " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(Models,
                         Consistent,
                         ::testing::Values("uarm2", "puma560", "panda"));

}  // namespace
}  // namespace ident
