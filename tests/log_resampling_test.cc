#include "ident/logs/log_resampling.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include <random>
#include <utility>

#include "ident/estimation/identification.h"
#include "ident/logs/log_preparation.h"
#include "ident/logs/measurement_simulation.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using ::testing::HasSubstr;

// A log of the cubic q(t) = 1 + 2t - t^2 + 0.5 t^3 per joint (scaled by
// the joint number), exact qd, qdd and a linear tau, at the given times.
JointLog CubicLog(const Eigen::VectorXd& t, int n) {
  JointLog log;
  log.t = t;
  log.q.resize(t.size(), n);
  log.qd.resize(t.size(), n);
  log.qdd.resize(t.size(), n);
  log.tau.resize(t.size(), n);
  log.has_velocity = log.has_acceleration = log.has_torque = true;
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    for (int i = 0; i < n; ++i) {
      const double s = i + 1, x = t(k);
      log.q(k, i) = s * (1 + 2 * x - x * x + 0.5 * x * x * x);
      log.qd(k, i) = s * (2 - 2 * x + 1.5 * x * x);
      log.qdd(k, i) = s * (-2 + 3 * x);
      log.tau(k, i) = s * (3 - x);
    }
  }
  return log;
}

// Times of a 100 Hz clock with every sample late by up to 4 ms.
Eigen::VectorXd JitteredTimes(Eigen::Index N, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> late(0.0, 0.004);
  Eigen::VectorXd t(N);
  for (Eigen::Index k = 0; k < N; ++k) t(k) = 0.01 * k + (k ? late(rng) : 0);
  return t;
}

TEST(Resampling, LeavesAUniformClockUntouched) {
  const JointLog log = CubicLog(Eigen::VectorXd::LinSpaced(101, 0, 1), 2);
  const UniformSegments u = ResampleUniformly(log, {});
  ASSERT_EQ(u.segments.size(), 1u);
  EXPECT_FALSE(u.clock.resampled);
  EXPECT_EQ(u.clock.gaps, 0);
  // Bit for bit: the samples as logged.
  EXPECT_TRUE(u.segments[0].t == log.t);
  EXPECT_TRUE(u.segments[0].q == log.q);
  EXPECT_TRUE(u.segments[0].tau == log.tau);
}

TEST(Resampling, TakesAUniformLogPassedAsAnRvalueWithoutACopy) {
  JointLog log = CubicLog(Eigen::VectorXd::LinSpaced(101, 0, 1), 2);
  const double* t = log.t.data();
  const double* tau = log.tau.data();
  const UniformSegments u = ResampleUniformly(std::move(log), {});
  ASSERT_EQ(u.segments.size(), 1u);
  EXPECT_EQ(u.segments[0].t.data(), t);
  EXPECT_EQ(u.segments[0].tau.data(), tau);
  // And preparation keeps what it does not filter or derive where it is.
  JointLog again = CubicLog(Eigen::VectorXd::LinSpaced(101, 0, 1), 2);
  const double* q = again.q.data();
  tau = again.tau.data();
  PreparationOptions options;
  options.derive_rates = true;
  const PreparedSegments p = PrepareSegments(std::move(again), options);
  ASSERT_EQ(p.segments.size(), 1u);
  EXPECT_EQ(p.segments[0].log.q.data(), q);
  EXPECT_EQ(p.segments[0].log.tau.data(), tau);
}

// The median of the steps by sorting them all.
double SortedMedianStep(const Eigen::VectorXd& t) {
  std::vector<double> steps;
  for (Eigen::Index k = 1; k < t.size(); ++k) steps.push_back(t(k) - t(k - 1));
  std::sort(steps.begin(), steps.end());
  const size_t m = steps.size() / 2;
  return steps.size() % 2 == 1 ? steps[m] : 0.5 * (steps[m - 1] + steps[m]);
}

TEST(Resampling, IsExactForCubicPositionsAndLinearTorques) {
  const JointLog log = CubicLog(JitteredTimes(200, 3), 3);
  const UniformSegments u = ResampleUniformly(log, {});
  ASSERT_EQ(u.segments.size(), 1u);
  ASSERT_TRUE(u.clock.resampled);
  const JointLog& r = u.segments[0];
  const JointLog exact = CubicLog(r.t, 3);
  // Cubic Hermite with the logged slopes reproduces a cubic; qd (quadratic)
  // and tau (linear) come back exactly too, qdd (linear) linearly.
  constexpr double kRoundOff = 1e-12;
  EXPECT_TRUE(testing::MatricesNear(r.q, exact.q, kRoundOff));
  EXPECT_TRUE(testing::MatricesNear(r.qd, exact.qd, kRoundOff));
  EXPECT_TRUE(testing::MatricesNear(r.qdd, exact.qdd, kRoundOff));
  EXPECT_TRUE(testing::MatricesNear(r.tau, exact.tau, kRoundOff));
  // The grid is the median step from the first sample (the median found
  // here by sorting, not by the library's selection).
  EXPECT_NEAR(r.t(1) - r.t(0), u.clock.sample_period, 1e-15);
  EXPECT_NEAR(u.clock.sample_period, SortedMedianStep(log.t), 0.0);
}

// The median of the steps, odd and even counts (the mean of the two middle
// steps), against a sort and against small cases worked by hand.
TEST(Resampling, MedianStepIsTheMedianForOddAndEvenCounts) {
  EXPECT_EQ(MedianStep((Eigen::VectorXd(4) << 0, 1, 3, 6).finished()), 2.0);
  EXPECT_EQ(MedianStep((Eigen::VectorXd(5) << 0, 1, 3, 6, 10).finished()), 2.5);
  EXPECT_EQ(MedianStep((Eigen::VectorXd(5) << 0, 4, 5, 7, 10).finished()), 2.5);
  EXPECT_EQ(MedianStep((Eigen::VectorXd(2) << 1, 1.5).finished()), 0.5);
  for (const int count : {200, 201}) {
    const Eigen::VectorXd t = JitteredTimes(count, count);
    EXPECT_EQ(MedianStep(t), SortedMedianStep(t)) << count;
  }
}

TEST(Resampling, WithoutRatesThePositionsComeBackToSecondOrder) {
  JointLog log = CubicLog(JitteredTimes(400, 5), 1);
  log.has_velocity = log.has_acceleration = false;
  log.qd.resize(0, 1);
  log.qdd.resize(0, 1);
  const JointLog r = ResampleUniformly(log, {}).segments[0];
  const JointLog exact = CubicLog(r.t, 1);
  // Three-point slopes are exact for parabolas: the cubic term leaves an
  // error of order h^3 |q'''| (h = 0.014 s at most).
  EXPECT_TRUE(testing::MatricesNear(r.q, exact.q, 1e-5));
}

TEST(Resampling, SplitsAtGapsAndNeverInterpolatesAcrossThem) {
  Eigen::VectorXd t = JitteredTimes(300, 7);
  t.tail(100).array() += 0.5;  // a 0.5 s gap: 50 median steps
  const JointLog log = CubicLog(t, 2);
  const UniformSegments u = ResampleUniformly(log, {});
  ASSERT_EQ(u.segments.size(), 2u);
  EXPECT_EQ(u.clock.gaps, 1);
  EXPECT_GT(u.clock.largest_step, 0.5);
  EXPECT_LE(u.segments[0].t.maxCoeff(), t(199));
  EXPECT_GE(u.segments[1].t.minCoeff(), t(200));
  // A looser gap policy bridges it.
  ResamplingOptions loose;
  loose.max_gap_steps = 100;
  EXPECT_EQ(ResampleUniformly(log, loose).segments.size(), 1u);
}

TEST(Resampling, AtAGivenRate) {
  const JointLog log = CubicLog(JitteredTimes(101, 9), 1);
  ResamplingOptions options;
  options.rate_hz = 250;
  const UniformSegments u = ResampleUniformly(log, options);
  EXPECT_TRUE(u.clock.resampled);
  EXPECT_NEAR(u.segments[0].t(1) - u.segments[0].t(0), 0.004, 1e-15);
  EXPECT_GE(u.segments[0].num_samples(), 250);
}

TEST(Resampling, NoSegmentLongEnoughIsAnError) {
  // Steps of 10 ms with a 1 s hole every 10 samples: every segment too short.
  Eigen::VectorXd t(100);
  for (Eigen::Index k = 0; k < 100; ++k) t(k) = 0.01 * k + (k / 10) * 1.0;
  // A filter needs segments of its length.
  PreparationOptions filtered;
  filtered.cutoff_hz = 5.0;
  EXPECT_THAT([&] { PrepareSegments(CubicLog(t, 1), filtered); },
              ::testing::ThrowsMessage<InputError>(
                  HasSubstr("expected a segment of at least 16 samples")));
  // Nothing to filter or derive: every sample is fitted as logged, the
  // holes counted but not cut.
  const PreparedSegments as_logged = PrepareSegments(CubicLog(t, 1), {});
  EXPECT_EQ(as_logged.num_kept(), 100);
  EXPECT_FALSE(as_logged.clock.resampled);
  EXPECT_EQ(as_logged.clock.gaps, 9);
}

TEST(TorqueCutoff, ParallelFilteringKeepsTauEqualToWTimesPi) {
  const RobotModel model = testing::LoadDataset("puma560");
  const JointLog trajectory =
      testing::FourierTrajectory(model, 10.0, 200.0, 5, 21);
  const SimulatedLog sim =
      SimulateMeasurements(model, *model.parameters(), trajectory, {}, {});
  IdentificationOptions options;
  options.preparation.torque_cutoff_hz = 2.0;
  options.method = EstimationMethod::kOls;
  const IdentificationResult r = Identify(model, sim.log, options);
  ASSERT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
  // tau and W filtered alike: the noise-free fit stays exact.
  EXPECT_LT(r.relative_error, 1e-10);
  // And the filter acts: on noisy torques the residual drops well below the
  // unfiltered one.
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::VectorXd::Constant(6, 0.5);
  const SimulatedLog noisy =
      SimulateMeasurements(model, *model.parameters(), trajectory, {}, noise);
  const IdentificationResult raw = Identify(model, noisy.log, {});
  IdentificationOptions filtered;
  filtered.preparation.torque_cutoff_hz = 2.0;
  const IdentificationResult low = Identify(model, noisy.log, filtered);
  EXPECT_LT(low.residual_rms.maxCoeff(), 0.3 * raw.residual_rms.minCoeff());
}

// Low-passed torques are correlated from row to row: the reported std is
// scaled for it (without, it would be ~7x too small here).
TEST(TorqueCutoff, ReportedStdMatchesTheErrors) {
  const RobotModel model = testing::LoadDataset("puma560");
  const JointLog trajectory =
      testing::FourierTrajectory(model, 20.0, 200.0, 5, 21);
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::VectorXd::Constant(6, 0.5);
  IdentificationOptions options;
  options.preparation.torque_cutoff_hz = 2.0;
  std::vector<double> z;
  double factor = 0.0;
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    SimulationOptions sim_options;
    sim_options.seed = seed;
    const SimulatedLog sim = SimulateMeasurements(
        model, *model.parameters(), trajectory, sim_options, noise);
    const IdentificationResult r = Identify(model, sim.log, options);
    ASSERT_EQ(r.termination_type, TerminationType::kConverged);
    factor = r.noise_variance_factor;
    const Eigen::VectorXd truth =
        r.base.K * model.ToVector(*model.parameters());
    for (int k = 0; k < r.base.rank; ++k) {
      z.push_back((r.beta(k) - truth(k)) / r.beta_std(k));
    }
  }
  double mean_z2 = 0.0;
  for (double v : z) mean_z2 += v * v / z.size();
  // 100 Hz Nyquist over a 2 Hz cut-off: a factor of about 50 in variance.
  EXPECT_GT(factor, 20.0);
  EXPECT_GT(mean_z2, 0.5);
  EXPECT_LT(mean_z2, 1.6);
  std::printf(
      "torque cutoff: variance factor %.1f, mean z^2 %.3f\n", factor, mean_z2);
}

JointLog Concatenated(const JointLog& a, const JointLog& b) {
  JointLog c = a;
  const Eigen::Index na = a.num_samples(), nb = b.num_samples();
  const double dt = a.t(1) - a.t(0);
  c.t.resize(na + nb);
  c.t << a.t, (b.t.array() - b.t(0) + a.t(na - 1) + dt).matrix();
  for (auto [out, x, y] : {std::tuple{&c.q, &a.q, &b.q},
                           std::tuple{&c.qd, &a.qd, &b.qd},
                           std::tuple{&c.qdd, &a.qdd, &b.qdd},
                           std::tuple{&c.tau, &a.tau, &b.tau}}) {
    out->resize(na + nb, x->cols());
    *out << *x, *y;
  }
  return c;
}

TEST(SeveralLogs, EqualTheirConcatenationAndReportEachOne) {
  const RobotModel model = testing::LoadDataset("panda");
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::VectorXd::Constant(7, 0.2);
  SimulationOptions sim_options;
  sim_options.seed = 1;
  const SimulatedLog a = SimulateMeasurements(
      model,
      *model.parameters(),
      testing::FourierTrajectory(model, 10.0, 100.0, 5, 11),
      sim_options,
      noise);
  sim_options.seed = 2;
  const SimulatedLog b =
      SimulateMeasurements(model,
                           *model.parameters(),
                           testing::FourierTrajectory(model, 8.0, 100.0, 5, 12),
                           sim_options,
                           noise);
  for (const EstimationMethod method :
       {EstimationMethod::kOls, EstimationMethod::kWls}) {
    IdentificationOptions options;
    options.method = method;
    const IdentificationResult two = Identify(model, {a.log, b.log}, options);
    const IdentificationResult one =
        Identify(model, Concatenated(a.log, b.log), options);
    ASSERT_EQ(two.termination_type, TerminationType::kConverged);
    ASSERT_EQ(two.logs.size(), 2u);
    EXPECT_EQ(two.logs[0].samples, a.log.num_samples());
    EXPECT_EQ(two.logs[1].samples, b.log.num_samples());
    EXPECT_EQ(two.samples, one.samples);
    // Same rows, same estimate, to round-off.
    EXPECT_TRUE(testing::MatricesNear(two.beta, one.beta, 1e-9));
    EXPECT_TRUE(testing::MatricesNear(two.beta_std, one.beta_std, 1e-9));
    EXPECT_NEAR(two.relative_error, one.relative_error, 1e-12);
    // Each log's own figures: the overall error lies between them.
    const double lo =
        std::min(two.logs[0].relative_error, two.logs[1].relative_error);
    const double hi =
        std::max(two.logs[0].relative_error, two.logs[1].relative_error);
    EXPECT_GE(two.relative_error, lo - 1e-15);
    EXPECT_LE(two.relative_error, hi + 1e-15);
  }
}

// Noisy logs recorded on a jittery clock with missed cycles, like a real
// controller PC: fitted as logged (nothing filters them) and resampled
// onto a uniform grid, their estimates stay within the reported
// uncertainty.
class JitteredClock : public ::testing::TestWithParam<std::string> {};

TEST_P(JitteredClock, TrueParametersWithinThreeSigma) {
  const RobotModel model = testing::LoadDataset(GetParam());
  const int n = model.num_joints();
  const JointLog trajectory =
      testing::FourierTrajectory(model, 20.0, 100.0, 5, 11);
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::VectorXd::Constant(n, 0.5);
  SimulationOptions sim_options;
  sim_options.clock.jitter = 0.0015;  // 15 % of the 10 ms period
  sim_options.clock.gap_fraction = 0.01;
  for (const bool resample : {false, true}) {
    std::vector<double> z;
    for (std::uint32_t seed = 1; seed <= 10; ++seed) {
      sim_options.seed = seed;
      const SimulatedLog sim = SimulateMeasurements(
          model, *model.parameters(), trajectory, sim_options, noise);
      IdentificationOptions options;
      if (resample) options.preparation.resampling.rate_hz = 100.0;
      const IdentificationResult r = Identify(model, sim.log, options);
      ASSERT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
      ASSERT_EQ(r.logs[0].clock.resampled, resample);
      const Eigen::VectorXd truth =
          r.base.K * model.ToVector(*model.parameters());
      for (int k = 0; k < r.base.rank; ++k) {
        z.push_back((r.beta(k) - truth(k)) / r.beta_std(k));
      }
    }
    int inside = 0;
    double mean_z2 = 0.0, worst = 0.0;
    for (double v : z) {
      inside += std::abs(v) < 3.0;
      mean_z2 += v * v / z.size();
      worst = std::max(worst, std::abs(v));
    }
    // A standard normal has 99.7 % within 3 sigma; allow some slack for the
    // neighbour correlation interpolation adds.
    EXPECT_GE(inside, 0.98 * z.size());
    EXPECT_GT(mean_z2, 0.6);
    EXPECT_LT(mean_z2, 1.4);
    std::printf("%s, %s: %d of %zu |z| < 3, mean z^2 %.3f, worst %.2f\n",
                GetParam().c_str(),
                resample ? "resampled" : "as logged",
                inside,
                z.size(),
                mean_z2,
                worst);
  }
}

INSTANTIATE_TEST_SUITE_P(Models,
                         JitteredClock,
                         ::testing::Values("puma560", "panda"));

}  // namespace
}  // namespace ident
