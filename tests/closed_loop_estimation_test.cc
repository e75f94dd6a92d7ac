#include "ident/estimation/closed_loop_estimation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "ident/estimation/identification.h"
#include "ident/logs/measurement_simulation.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using ::testing::HasSubstr;

// A closed-loop log (PD + computed torque whose model is 10 % light, so
// that the robot does not track exactly) along a Fourier reference.
struct ClosedLoopCase {
  RobotModel model;
  ClosedLoopController controller;
  SimulatedLog sim;
};

// The controller runs at 1 kHz (RK4, one step per cycle) and the log keeps
// every `log_every`-th cycle: the torque held over a cycle then changes
// little from one logged sample to the next, as on a real robot whose
// controller runs faster than its log.
ClosedLoopCase Simulate(const std::string& name,
                        const MeasurementNoise& noise,
                        std::uint32_t seed,
                        double seconds = 10.0,
                        int log_every = 5) {
  ClosedLoopCase c{testing::LoadDataset(name), {}, {}};
  c.controller.reference =
      testing::FourierTrajectory(c.model, seconds, 1000.0, 5, 11);
  c.controller.substeps = 1;
  c.controller.nominal = *c.model.parameters();
  c.controller.nominal.links *= 0.9;
  SimulationOptions options;
  options.closed_loop = true;
  options.nominal = c.controller.nominal;
  options.substeps = 1;
  options.log_every = log_every;
  options.seed = seed;
  c.sim = SimulateMeasurements(c.model,
                               *c.model.parameters(),
                               c.controller.reference,
                               options,
                               noise);
  return c;
}

Eigen::VectorXd TrueBase(const RobotModel& model, const BaseParameters& base) {
  return base.K * model.ToVector(*model.parameters());
}

class NoiseFreeClosedLoop : public ::testing::TestWithParam<std::string> {};

TEST_P(NoiseFreeClosedLoop, EveryMethodReturnsTheTruth) {
  const ClosedLoopCase c = Simulate(GetParam(), {}, 1);
  for (const ClosedLoopMethod method :
       {ClosedLoopMethod::kTls, ClosedLoopMethod::kIv,
        ClosedLoopMethod::kDidim}) {
    ClosedLoopOptions options;
    options.method = method;
    options.controller = c.controller;
    const ClosedLoopResult r = IdentifyClosedLoop(c.model, c.sim.log, options);
    EXPECT_TRUE(r.converged) << r.message;
    const Eigen::VectorXd truth = TrueBase(c.model, r.base);
    for (int k = 0; k < r.base.rank; ++k) {
      ASSERT_NEAR(r.beta(k), truth(k), 1e-6 * std::max(1.0, std::abs(truth(k))))
          << int(method) << " " << r.base.combinations[k];
    }
  }
  // And the open-loop estimators on the same log (its exact rates).
  for (const EstimationMethod method :
       {EstimationMethod::kOls, EstimationMethod::kWls}) {
    IdentificationOptions options;
    options.method = method;
    const IdentificationResult r = Identify(c.model, c.sim.log, options);
    ASSERT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
    const Eigen::VectorXd truth = TrueBase(c.model, r.base);
    for (int k = 0; k < r.base.rank; ++k) {
      ASSERT_NEAR(r.beta(k), truth(k), 1e-6 * std::max(1.0, std::abs(truth(k))))
          << int(method) << " " << r.base.combinations[k];
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models,
                         NoiseFreeClosedLoop,
                         ::testing::Values("puma560", "panda"));

// The noisy closed-loop logs of both tests below: the same seeds.
constexpr int kNoisySeeds = 12;
ClosedLoopCase NoisyCase(std::uint32_t seed) {
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::VectorXd::Constant(6, 0.5);
  noise.position_sigma = Eigen::VectorXd::Constant(6, 2e-4);
  return Simulate("puma560", noise, seed);
}
PreparationOptions NoisyPreparation() {
  PreparationOptions p;
  p.cutoff_hz = 10.0;
  p.derive_rates = true;
  p.margin = 20;
  // sign(qd) is ill-defined at reversals, where derived rates also jump.
  p.min_speed = 0.05;
  return p;
}

// Positions with noise, rates derived through a low-pass: OLS is biased by
// the noise in W_b; IV and DIDIM are not, and their errors over the
// reported sigma pass the tests WLS passes on open-loop logs.
class NoisyClosedLoop : public ::testing::TestWithParam<ClosedLoopMethod> {};

TEST_P(NoisyClosedLoop, ErrorsAreWithinTheReportedUncertainty) {
  constexpr int kSeeds = kNoisySeeds;
  std::vector<double> z, per_seed;
  Eigen::MatrixXd errors, stds;
  for (std::uint32_t seed = 1; seed <= kSeeds; ++seed) {
    ClosedLoopCase c = NoisyCase(seed);
    ClosedLoopOptions options;
    options.method = GetParam();
    options.controller = c.controller;
    options.preparation = NoisyPreparation();
    const ClosedLoopResult r = IdentifyClosedLoop(c.model, c.sim.log, options);
    ASSERT_TRUE(r.converged) << r.message;
    const Eigen::VectorXd e = r.beta - TrueBase(c.model, r.base);
    if (errors.size() == 0) {
      errors.resize(kSeeds, e.size());
      stds.resize(kSeeds, e.size());
    }
    errors.row(seed - 1) = e.transpose();
    stds.row(seed - 1) = r.beta_std.transpose();
    per_seed.push_back(testing::SeedZSquared(e, r.beta_std, &z));
  }
  const testing::MeanZSquared test = testing::TestMeanZSquared(per_seed);
  EXPECT_TRUE(test.Holds()) << "mean z^2 " << test.mean << " +- "
                            << test.standard_error << ", t " << test.t;
  int inside = 0;
  double mean_z2 = 0.0;
  for (double v : z) {
    inside += std::abs(v) < 2.5;
    mean_z2 += v * v / z.size();
  }
  EXPECT_GE(inside, 0.9 * z.size());
  std::vector<double> ratios;
  for (int k = 0; k < errors.cols(); ++k) {
    ratios.push_back(std::sqrt(errors.col(k).squaredNorm() / kSeeds) /
                     stds.col(k).mean());
  }
  std::nth_element(
      ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
  EXPECT_NEAR(ratios[ratios.size() / 2], 1.0, 0.3);
  std::printf("%d of %zu |z| < 2.5, mean z^2 %.3f (+- %.3f, t %.2f), median "
              "spread/sigma %.3f\n",
              inside,
              z.size(),
              mean_z2,
              test.standard_error,
              test.t,
              ratios[ratios.size() / 2]);
}

// The negative control: on the same logs, OLS and WLS (noise in the
// derived rates inside W_b, which least squares takes as exact) fail the
// same test: their errors exceed their sigma (measured: mean z^2 1.94 and
// 1.38, t 5.5 and 4.4).
TEST(NoisyClosedLoop, OlsAndWlsFailWhereIvAndDidimPass) {
  for (const EstimationMethod method :
       {EstimationMethod::kOls, EstimationMethod::kWls}) {
    std::vector<double> per_seed;
    for (std::uint32_t seed = 1; seed <= kNoisySeeds; ++seed) {
      ClosedLoopCase c = NoisyCase(seed);
      IdentificationOptions options;
      options.method = method;
      options.preparation = NoisyPreparation();
      const IdentificationResult r = Identify(c.model, c.sim.log, options);
      ASSERT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
      per_seed.push_back(testing::SeedZSquared(
          r.beta - TrueBase(c.model, r.base), r.beta_std));
    }
    const testing::MeanZSquared test = testing::TestMeanZSquared(per_seed);
    EXPECT_GT(test.t, test.critical)
        << int(method) << ": mean z^2 " << test.mean;
    std::printf("%s: mean z^2 %.2f (+- %.2f, t %.1f)\n",
                method == EstimationMethod::kOls ? "ols" : "wls", test.mean,
                test.standard_error, test.t);
  }
}

INSTANTIATE_TEST_SUITE_P(Methods,
                         NoisyClosedLoop,
                         ::testing::Values(ClosedLoopMethod::kIv,
                                           ClosedLoopMethod::kDidim));

// The log at the controller's own rate, as the issue that found IV biased
// ran it: a 100 Hz loop (RK4, 4 steps per cycle) whose model is 20 % heavy,
// positions only, rates derived through a 10 Hz low-pass. Two things bias
// IV there, both deterministic: the torque logged at t_k is held over
// [t_k, t_k + 10 ms) while the derived rates are centred on t_k (half a
// cycle; IV pairs them with the torque 5 ms earlier), and Coulomb friction
// steps the acceleration at each velocity reversal, which the filter
// smears (IV refuses such logs without --min-speed).
ClosedLoopCase ControllerRateCase(std::uint32_t seed, double noise_scale) {
  ClosedLoopCase c{testing::LoadDataset("puma560"), {}, {}};
  c.controller.reference =
      testing::FourierTrajectory(c.model, 10.0, 100.0, 5, 11);
  c.controller.substeps = 4;
  c.controller.nominal = *c.model.parameters();
  c.controller.nominal.links *= 1.2;
  SimulationOptions options;
  options.closed_loop = true;
  options.nominal = c.controller.nominal;
  options.substeps = 4;
  options.positions_only = true;
  options.seed = seed;
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::VectorXd::Constant(6, 0.5 * noise_scale);
  noise.position_sigma = Eigen::VectorXd::Constant(6, 2e-4 * noise_scale);
  c.sim = SimulateMeasurements(c.model, *c.model.parameters(),
                               c.controller.reference, options, noise);
  return c;
}

ClosedLoopOptions ControllerRateIv(const ClosedLoopCase& c) {
  ClosedLoopOptions options;
  options.method = ClosedLoopMethod::kIv;
  options.controller = c.controller;
  options.preparation.cutoff_hz = 10.0;
  options.preparation.derive_rates = true;
  options.preparation.min_speed = 0.1;
  return options;
}

// Noise-free, the torque paired half a cycle early: median relative error
// of the base parameters 0.83 % (paired as logged: 2.9 %).
TEST(ControllerRateIv, NoiseFreeLogGivesTheTruthToTheFiltersError) {
  const ClosedLoopCase c = ControllerRateCase(1, 0.0);
  const ClosedLoopResult r =
      IdentifyClosedLoop(c.model, c.sim.log, ControllerRateIv(c));
  ASSERT_TRUE(r.converged) << r.message;
  const Eigen::VectorXd truth = TrueBase(c.model, r.base);
  std::vector<double> relative;
  for (int k = 0; k < r.base.rank; ++k) {
    relative.push_back(std::abs(r.beta(k) - truth(k)) /
                       std::max(std::abs(truth(k)), 1e-3));
  }
  std::nth_element(relative.begin(), relative.begin() + relative.size() / 2,
                   relative.end());
  EXPECT_LT(relative[relative.size() / 2], 0.015);
}

// Five noisy seeds: the mean z of each base parameter over the seeds within
// 3 / sqrt(5) for at least 95 % of them (measured: 2 of 52 outside; with
// the torque paired as logged 12; with --min-speed 0.05, 3, and 0.02, 8:
// the reversals' neighbourhoods must go).
TEST(ControllerRateIv, FiveNoisySeedsAreUnbiased) {
  constexpr int kSeeds = 5;
  Eigen::VectorXd mean_z;
  for (std::uint32_t seed = 1; seed <= kSeeds; ++seed) {
    const ClosedLoopCase c = ControllerRateCase(seed, 1.0);
    const ClosedLoopResult r =
        IdentifyClosedLoop(c.model, c.sim.log, ControllerRateIv(c));
    ASSERT_TRUE(r.converged) << r.message;
    const Eigen::VectorXd z =
        (r.beta - TrueBase(c.model, r.base)).cwiseQuotient(r.beta_std);
    mean_z = mean_z.size() == 0 ? Eigen::VectorXd(z / kSeeds)
                                : Eigen::VectorXd(mean_z + z / kSeeds);
  }
  const int outside =
      (mean_z.array().abs() > 3.0 / std::sqrt(double(kSeeds))).count();
  EXPECT_LE(outside, 0.05 * mean_z.size()) << mean_z.transpose();
}

// Without --min-speed such a log is refused, saying why.
TEST(ControllerRateIv, DerivedRatesWithCoulombFrictionNeedAMinimumSpeed) {
  const ClosedLoopCase c = ControllerRateCase(1, 1.0);
  ClosedLoopOptions options = ControllerRateIv(c);
  options.preparation.min_speed = 0.0;
  EXPECT_THAT([&] { IdentifyClosedLoop(c.model, c.sim.log, options); },
              ::testing::ThrowsMessage<InputError>(
                  HasSubstr("expected --min-speed")));
}

TEST(ClosedLoop, IvAndDidimNeedTheController) {
  const ClosedLoopCase c = Simulate("puma560", {}, 1, 2.0);
  ClosedLoopOptions options;
  options.method = ClosedLoopMethod::kIv;
  EXPECT_THAT([&] { IdentifyClosedLoop(c.model, c.sim.log, options); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("--reference")));
}

TEST(ClosedLoop, AReferenceShorterThanTheLogIsRefused) {
  ClosedLoopCase c = Simulate("puma560", {}, 1, 4.0);
  ClosedLoopOptions options;
  options.method = ClosedLoopMethod::kDidim;
  options.controller = c.controller;
  options.controller->reference =
      testing::FourierTrajectory(c.model, 2.0, 1000.0, 5, 11);
  EXPECT_THAT([&] { IdentifyClosedLoop(c.model, c.sim.log, options); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("covering")));
}

TEST(ParametersFromBase, HaveTheBaseParametersGiven) {
  const RobotModel model = testing::LoadDataset("panda");
  const BaseParameters base = ComputeBaseParameters(model);
  const Eigen::VectorXd beta = TrueBase(model, base);
  const Eigen::VectorXd again =
      base.K * model.ToVector(ParametersFromBase(model, base, beta));
  EXPECT_TRUE(testing::MatricesNear(again, beta, 1e-14));
}

}  // namespace
}  // namespace ident
