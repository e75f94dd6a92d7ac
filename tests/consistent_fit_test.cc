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

// The block bootstrap's std of the consistent base parameters is near the
// least-squares std (narrower where consistency bounds a parameter: the
// wrist's Ixz4 and Ixy5 come out at about half of it), and covers the
// errors.
TEST(ConsistentFit, BootstrapStdMatchesTheLeastSquaresOne) {
  const RobotModel truth = testing::LoadDataset("puma560");
  const RobotModel model = WithoutParameters(truth);
  const SimulatedLog sim = SimulatedTestLog(truth, 0.2);
  IdentificationOptions options;
  options.method = EstimationMethod::kOls;
  options.physically_consistent = true;
  options.consistent.bootstrap = 25;
  const IdentificationResult r = Identify(model, sim.log, options);
  ASSERT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
  const ConsistentSummary& c = *r.consistent;
  ASSERT_EQ(c.bootstrap, 25);
  ASSERT_EQ(c.beta_std.size(), r.base.rank);
  const Eigen::VectorXd expected =
      r.base.K * truth.ToVector(*truth.parameters());
  for (int k = 0; k < r.base.rank; ++k) {
    const double ratio = c.beta_std(k) / r.beta_std(k);
    EXPECT_GT(ratio, 0.3) << r.base.combinations[k];
    EXPECT_LT(ratio, 2.0) << r.base.combinations[k];
    EXPECT_NEAR(c.beta(k), expected(k), 4 * c.beta_std(k))
        << r.base.combinations[k];
  }
}

INSTANTIATE_TEST_SUITE_P(Models,
                         Consistent,
                         ::testing::Values("uarm2", "puma560", "panda"));

}  // namespace
}  // namespace ident
