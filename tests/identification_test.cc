#include "ident/estimation/identification.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "ident/logs/measurement_simulation.h"
#include "tests/test_support.h"

namespace ident {
namespace {

// Open-loop log of a Fourier trajectory (exact qd, qdd in the log).
SimulatedLog Simulate(const RobotModel& model,
                      const MeasurementNoise& noise,
                      std::uint32_t seed,
                      double seconds = 20.0) {
  const JointLog trajectory =
      testing::FourierTrajectory(model, seconds, 100.0, 5, 11);
  SimulationOptions options;
  options.seed = seed;
  return SimulateMeasurements(
      model, *model.parameters(), trajectory, options, noise);
}

Eigen::VectorXd TrueBase(const RobotModel& model, const BaseParameters& base) {
  return base.K * model.ToVector(*model.parameters());
}

class NoiseFree : public ::testing::TestWithParam<std::string> {};

TEST_P(NoiseFree, RecoversEveryBaseParameter) {
  const RobotModel model = testing::LoadDataset(GetParam());
  const SimulatedLog sim = Simulate(model, {}, 1);
  for (const EstimationMethod method :
       {EstimationMethod::kOls, EstimationMethod::kWls}) {
    IdentificationOptions options;
    options.method = method;
    const IdentificationResult r = Identify(model, sim.log, options);
    ASSERT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
    const Eigen::VectorXd truth = TrueBase(model, r.base);
    for (int k = 0; k < r.base.rank; ++k) {
      ASSERT_NEAR(r.beta(k), truth(k), 1e-8 * std::max(1.0, std::abs(truth(k))))
          << r.base.combinations[k];
    }
    EXPECT_LT(r.relative_error, 1e-10);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Models,
    NoiseFree,
    ::testing::Values("planar2", "uarm2", "puma560", "panda", "tx40"));

// Torques and regressor low-passed in parallel and decimated keep tau = W
// beta exact: the linear fit (from the packed rows folded in two lanes) and
// the robust one (from the same rows unpacked into W) both find the truth.
TEST(NoiseFreeFiltered, LinearAndRobustFitsRecoverTheBaseParameters) {
  const RobotModel model = testing::LoadDataset("panda");
  const SimulatedLog sim = Simulate(model, {}, 1, 40.0);
  for (const RobustLoss loss : {RobustLoss::kNone, RobustLoss::kHuber}) {
    SCOPED_TRACE(RobustLossName(loss));
    IdentificationOptions options;
    options.loss = loss;
    options.preparation.torque_cutoff_hz = 10.0;
    options.preparation.decimation = 3;
    const IdentificationResult r = Identify(model, sim.log, options);
    ASSERT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
    // Every third sample between the filter's transients at the ends.
    const Eigen::Index margin = r.logs[0].margin;
    EXPECT_TRUE(r.logs[0].margin_from_filters);
    EXPECT_GT(margin, 0);
    EXPECT_EQ(r.samples, (sim.log.num_samples() - 2 * margin + 2) / 3);
    const Eigen::VectorXd truth = TrueBase(model, r.base);
    for (int k = 0; k < r.base.rank; ++k) {
      ASSERT_NEAR(r.beta(k), truth(k), 1e-7 * std::max(1.0, std::abs(truth(k))))
          << r.base.combinations[k];
    }
  }
}

// Errors over their reported std behave like a standard normal, and the
// spread over seeds agrees with the mean reported sigma.
TEST(NoisyLogs, ErrorsAreWithinTheReportedUncertainty) {
  for (const std::string name : {"puma560", "panda", "uarm2"}) {
    const RobotModel model = testing::LoadDataset(name);
    MeasurementNoise noise;
    noise.torque_sigma = Eigen::VectorXd::Constant(
        model.num_joints(), name == "uarm2" ? 0.002 : 0.5);
    std::vector<double> z, per_seed;
    Eigen::MatrixXd errors, stds;
    for (std::uint32_t seed = 1; seed <= 20; ++seed) {
      const SimulatedLog sim = Simulate(model, noise, seed);
      const IdentificationResult r = Identify(model, sim.log, {});
      ASSERT_EQ(r.termination_type, TerminationType::kConverged);
      const Eigen::VectorXd e = r.beta - TrueBase(model, r.base);
      if (errors.size() == 0) {
        errors.resize(20, e.size());
        stds.resize(20, e.size());
      }
      errors.row(seed - 1) = e.transpose();
      stds.row(seed - 1) = r.beta_std.transpose();
      per_seed.push_back(testing::SeedZSquared(e, r.beta_std, &z));
    }
    const testing::MeanZSquared test = testing::TestMeanZSquared(per_seed);
    EXPECT_TRUE(test.Holds()) << name << ": mean z^2 " << test.mean << " +- "
                              << test.standard_error << ", t " << test.t;
    int inside = 0;
    double mean_z2 = 0.0;
    for (double v : z) {
      inside += std::abs(v) < 2.5;
      mean_z2 += v * v / z.size();
    }
    EXPECT_GE(inside, 0.9 * z.size()) << name;
    // Spread over seeds against the mean reported sigma (median ratio over
    // the base parameters, within 25 %).
    std::vector<double> ratios;
    for (int k = 0; k < errors.cols(); ++k) {
      const double spread = std::sqrt(errors.col(k).squaredNorm() / 20.0);
      ratios.push_back(spread / stds.col(k).mean());
    }
    std::nth_element(
        ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
    EXPECT_NEAR(ratios[ratios.size() / 2], 1.0, 0.25) << name;
    std::printf(
        "%s: %d of %zu |z| < 2.5, mean z^2 %.3f, median spread/sigma "
        "%.3f\n",
        name.c_str(),
        inside,
        z.size(),
        mean_z2,
        ratios[ratios.size() / 2]);
  }
}

TEST(NoisyLogs, WlsBeatsOlsWhenJointNoiseDiffersTenfold) {
  const RobotModel model = testing::LoadDataset("puma560");
  MeasurementNoise noise;
  noise.torque_sigma.resize(6);
  noise.torque_sigma << 5.0, 0.5, 0.5, 0.05, 0.05, 0.05;
  double ols_error = 0.0, wls_error = 0.0;
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const SimulatedLog sim = Simulate(model, noise, seed);
    IdentificationOptions options;
    options.method = EstimationMethod::kOls;
    const IdentificationResult ols = Identify(model, sim.log, options);
    options.method = EstimationMethod::kWls;
    const IdentificationResult wls = Identify(model, sim.log, options);
    const Eigen::VectorXd truth = TrueBase(model, ols.base);
    // Errors relative to each parameter's size, so that none dominates.
    const Eigen::ArrayXd scale = truth.cwiseAbs().array().max(1e-3);
    ols_error += ((ols.beta - truth).array() / scale).matrix().norm();
    wls_error += ((wls.beta - truth).array() / scale).matrix().norm();
  }
  EXPECT_LT(wls_error, 0.5 * ols_error);
}

TEST(Identification, StreamingEqualsOneBlock) {
  const RobotModel model = testing::LoadDataset("panda");
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::VectorXd::Constant(7, 0.1);
  const SimulatedLog sim = Simulate(model, noise, 3);
  IdentificationOptions options;
  options.block_samples = 1 << 30;
  const IdentificationResult whole = Identify(model, sim.log, options);
  options.block_samples = 37;
  const IdentificationResult streamed = Identify(model, sim.log, options);
  ASSERT_EQ(whole.termination_type, TerminationType::kConverged);
  EXPECT_TRUE(testing::MatricesNear(streamed.beta, whole.beta, 1e-10));
  EXPECT_TRUE(testing::MatricesNear(streamed.beta_std, whole.beta_std, 1e-10));
}

TEST(Identification, StreamingFromTheFileEqualsInMemory) {
  const RobotModel model = testing::LoadDataset("puma560");
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::VectorXd::Constant(6, 0.3);
  const SimulatedLog sim = Simulate(model, noise, 5);
  const std::string path = testing::UniqueTempPath("stream.csv");
  WriteLogCsv(path, sim.log);
  IdentificationOptions options;
  options.block_samples = 100;
  options.preparation.min_speed = 0.01;
  ASSERT_TRUE(CanStream(options));
  Eigen::Index last_progress = 0;
  const IdentificationResult streamed = IdentifyStreaming(
      model, path, {}, options, [&](Eigen::Index n) { last_progress = n; });
  const IdentificationResult in_memory =
      Identify(model, ReadJointLog(path, model), options);
  ASSERT_EQ(streamed.termination_type, TerminationType::kConverged);
  EXPECT_EQ(streamed.samples, in_memory.samples);
  EXPECT_TRUE(testing::MatricesNear(streamed.beta, in_memory.beta, 1e-10));
  EXPECT_TRUE(testing::MatricesNear(
      streamed.residual_rms, in_memory.residual_rms, 1e-10));
  EXPECT_EQ(last_progress, streamed.samples);
}

TEST(Identification, AJointThatNeverMovesIsNamed) {
  const RobotModel model = testing::LoadDataset("uarm2");
  JointLog trajectory = testing::FourierTrajectory(model, 20.0, 100.0, 5, 11);
  trajectory.q.col(2).setConstant(0.3);
  trajectory.qd.col(2).setZero();
  trajectory.qdd.col(2).setZero();
  const SimulatedLog sim = SimulateMeasurements(
      model, *model.parameters(), trajectory, SimulationOptions{}, {});
  const IdentificationResult r = Identify(model, sim.log, {});
  EXPECT_EQ(r.termination_type, TerminationType::kRankDeficient);
  EXPECT_EQ(r.beta.size(), 0);
  std::vector<std::string> names;
  for (const int k : r.undetermined) names.push_back(r.base.combinations[k]);
  // Joint 3 never turns: its rotor inertia and its friction are not seen.
  EXPECT_THAT(names, ::testing::IsSupersetOf({"Ia3", "fv3", "fc3"}));
}

TEST(Identification, ValidationOnAnotherLog) {
  const RobotModel model = testing::LoadDataset("puma560");
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::VectorXd::Constant(6, 0.2);
  const IdentificationResult r =
      Identify(model, Simulate(model, noise, 4).log, {});
  const JointLog other = SimulateMeasurements(model,
                                              *model.parameters(),
                                              testing::FourierTrajectory(
                                                  model, 10.0, 100.0, 4, 99),
                                              {},
                                              noise)
                             .log;
  const ValidationResult v = Validate(model, r, other, {});
  EXPECT_EQ(v.samples, other.num_samples());
  // Prediction errors close to the noise level.
  EXPECT_LT(v.residual_rms.maxCoeff(), 0.25);
  EXPECT_GT(v.residual_rms.minCoeff(), 0.15);
}

// One log, one estimate: on a log with a controller's irregular clock
// (jitter and missed cycles) and nothing to filter or derive, the streamed
// fit, the in-memory one and the one beside the physically consistent fit
// use the same samples as logged, so the base parameters and their
// standard deviations agree to rounding; a robust loss changes the
// estimate but not the samples.
TEST(Identification, FitOptionsDoNotChangeTheSamplesOfAJitteredLog) {
  const RobotModel model = testing::LoadDataset("panda");
  const JointLog trajectory =
      testing::FourierTrajectory(model, 10.0, 100.0, 5, 11);
  SimulationOptions simulation;
  simulation.clock.jitter = 1.5e-3;
  simulation.clock.gap_fraction = 0.01;
  simulation.clock.gap_min = 1;
  simulation.clock.gap_max = 8;
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::VectorXd::Constant(1, 0.05);
  const SimulatedLog sim = SimulateMeasurements(
      model, *model.parameters(), trajectory, simulation, noise);
  const std::string path = testing::UniqueTempPath("jittered") + ".csv";
  WriteLogCsv(path, sim.log);
  IdentificationOptions options;
  ASSERT_TRUE(CanStream(options));
  const IdentificationResult streamed =
      IdentifyStreaming(model, path, LogFormat{}, options);
  const IdentificationResult in_memory = Identify(model, sim.log, options);
  options.physically_consistent = true;
  const IdentificationResult consistent = Identify(model, sim.log, options);
  options.physically_consistent = false;
  options.loss = RobustLoss::kHuber;
  const IdentificationResult robust = Identify(model, sim.log, options);
  std::remove(path.c_str());
  ASSERT_EQ(streamed.termination_type, TerminationType::kConverged);
  EXPECT_EQ(streamed.samples, sim.log.num_samples());
  // Summation order differs between the paths (blocks of the fold).
  constexpr double kTolerance = 1e-12;
  for (const IdentificationResult* r : {&in_memory, &consistent, &robust}) {
    ASSERT_EQ(r->termination_type, TerminationType::kConverged);
    EXPECT_EQ(r->samples, streamed.samples);
  }
  for (const IdentificationResult* r : {&in_memory, &consistent}) {
    EXPECT_TRUE(testing::MatricesNear(r->beta, streamed.beta, kTolerance));
    EXPECT_TRUE(testing::MatricesNear(r->beta_std, streamed.beta_std,
                                            kTolerance));
  }
}

// The filter options of docs/ on noisy logs of positions only (rates
// derived): with the transients at the ends left out by default, the
// errors against the truth are as large as the reported sigma say. Without
// (margin 0) the position filter's ends bias the estimate.
TEST(FilterEdges, DocumentedFilterOptionsGiveErrorsWithinTheirSigma) {
  const RobotModel model = testing::LoadDataset("puma560");
  const JointLog trajectory =
      testing::FourierTrajectory(model, 8.0, 100.0, 5, 21);
  MeasurementNoise noise;
  noise.position_sigma = Eigen::VectorXd::Constant(6, 1e-4);
  noise.torque_sigma = Eigen::VectorXd::Constant(6, 0.5);
  std::vector<JointLog> logs;
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    SimulationOptions sim_options;
    sim_options.seed = seed;
    sim_options.positions_only = true;
    logs.push_back(SimulateMeasurements(
                       model, *model.parameters(), trajectory, sim_options,
                       noise)
                       .log);
  }
  auto mean_z2 = [&](const PreparationOptions& preparation) {
    double sum = 0.0;
    int count = 0;
    for (const JointLog& log : logs) {
      IdentificationOptions options;
      options.preparation = preparation;
      const IdentificationResult r = Identify(model, log, options);
      EXPECT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
      const Eigen::VectorXd z =
          (r.beta - TrueBase(model, r.base)).cwiseQuotient(r.beta_std);
      sum += z.squaredNorm();
      count += static_cast<int>(z.size());
    }
    return sum / count;
  };
  PreparationOptions position;  // --derive --cutoff 5
  position.derive_rates = true;
  position.cutoff_hz = 5.0;
  PreparationOptions both = position;  // and --torque-cutoff 5
  both.torque_cutoff_hz = 5.0;
  PreparationOptions savitzky_golay = position;  // --savitzky-golay 11,3
  savitzky_golay.cutoff_hz = 10.0;
  savitzky_golay.method = DerivativeMethod::kSavitzkyGolay;
  PreparationOptions decimated = position;  // --decimate 4
  decimated.decimation = 4;
  for (const auto& [name, preparation] :
       {std::pair{"cutoff", position},
        std::pair{"cutoff and torque cutoff", both},
        std::pair{"savitzky-golay", savitzky_golay},
        std::pair{"decimate", decimated}}) {
    const double z2 = mean_z2(preparation);
    std::printf("%s: mean z^2 %.3f\n", name, z2);
    EXPECT_GT(z2, 0.7) << name;
    EXPECT_LT(z2, 1.4) << name;
  }
  position.margin = 0;
  const double without = mean_z2(position);
  std::printf("cutoff, margin 0: mean z^2 %.3f\n", without);
  EXPECT_GT(without, 1.5);
}

// Mean z^2 of the estimate against the truth over logs, with the std the
// result reports and with the white-noise one.
struct ZSquares {
  double reported = 0.0, white = 0.0;
  int correlated_used = 0;
};

ZSquares OverLogs(const RobotModel& model,
                  const std::vector<JointLog>& logs,
                  const IdentificationOptions& options) {
  ZSquares out;
  int count = 0;
  for (const JointLog& log : logs) {
    const IdentificationResult r = Identify(model, log, options);
    EXPECT_EQ(r.termination_type, TerminationType::kConverged) << r.message;
    EXPECT_TRUE(r.correlation.has_value());
    const Eigen::VectorXd error = r.beta - TrueBase(model, r.base);
    out.reported += error.cwiseQuotient(r.beta_std).squaredNorm();
    out.white += error.cwiseQuotient(r.correlation->white_std).squaredNorm();
    out.correlated_used += r.correlation->used;
    count += static_cast<int>(error.size());
  }
  out.reported /= count;
  out.white /= count;
  return out;
}

// Torque noise correlated in time (AR(1), rho = 0.9, as a drive's current
// loop or a filter leaves it): the white-noise std are about four times
// too small; the reported ones, from the residuals' correlation, hold. On
// white noise both agree and the white ones are reported.
TEST(CorrelatedResiduals, StdHoldForAutoregressiveTorqueNoise) {
  const RobotModel model = testing::LoadDataset("puma560");
  const int n = model.num_joints();
  std::vector<JointLog> colored, white;
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    const JointLog trajectory =
        testing::FourierTrajectory(model, 40.0, 100.0, 5, 100 + seed);
    SimulationOptions sim_options;
    sim_options.seed = seed;
    const SimulatedLog sim = SimulateMeasurements(
        model, *model.parameters(), trajectory, sim_options, {});
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal;
    const double rho = 0.9, sigma = 0.5;
    JointLog log = sim.truth;
    JointLog plain = sim.truth;
    Eigen::VectorXd state(n);
    for (int j = 0; j < n; ++j) state(j) = sigma * normal(rng);
    for (Eigen::Index k = 0; k < log.num_samples(); ++k) {
      for (int j = 0; j < n; ++j) {
        state(j) = rho * state(j) +
                   std::sqrt(1 - rho * rho) * sigma * normal(rng);
        log.tau(k, j) += state(j);
        plain.tau(k, j) += sigma * normal(rng);
      }
    }
    colored.push_back(log);
    white.push_back(plain);
  }
  const ZSquares ar1 = OverLogs(model, colored, {});
  std::printf("AR(1) 0.9: mean z^2 %.3f reported, %.3f white (%d of 10 "
              "correlated)\n", ar1.reported, ar1.white, ar1.correlated_used);
  EXPECT_EQ(ar1.correlated_used, 10);
  EXPECT_GT(ar1.reported, 0.7);
  EXPECT_LT(ar1.reported, 1.4);
  EXPECT_GT(ar1.white, 5.0);
  const ZSquares plain = OverLogs(model, white, {});
  std::printf("white: mean z^2 %.3f reported, %.3f white (%d of 10 "
              "correlated)\n", plain.reported, plain.white,
              plain.correlated_used);
  EXPECT_EQ(plain.correlated_used, 0);
  EXPECT_NEAR(plain.reported, plain.white, 1e-12);
  EXPECT_GT(plain.reported, 0.7);
  EXPECT_LT(plain.reported, 1.4);
  IdentificationOptions correlated;
  correlated.std_source = StdSource::kCorrelated;
  const ZSquares forced = OverLogs(model, white, correlated);
  std::printf("white, correlated std: mean z^2 %.3f\n", forced.reported);
  // The two std agree on white noise: within 5 % (10 % in variance).
  EXPECT_NEAR(forced.reported / plain.white, 1.0, 0.1);
}

// A motion that never repeats: per joint a sum of sines of incommensurate
// frequencies (0.05 to 0.5 Hz), scaled into a quarter of its range.
JointLog AperiodicTrajectory(const RobotModel& model,
                             double seconds,
                             double rate_hz,
                             std::uint32_t seed) {
  JointLog t = testing::FourierTrajectory(model, seconds, rate_hz, 1, seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> frequency(0.05, 0.5), phase(0, 6.3);
  for (int i = 0; i < model.num_joints(); ++i) {
    const JointLimits& lim = model.joint(i).limits;
    const double amplitude = 0.25 * (lim.q_max - lim.q_min) / 4;
    const double mid = 0.5 * (lim.q_max + lim.q_min);
    t.q.col(i).setConstant(mid);
    t.qd.col(i).setZero();
    t.qdd.col(i).setZero();
    for (int l = 0; l < 4; ++l) {
      const double w = 2 * M_PI * frequency(rng), p = phase(rng);
      for (Eigen::Index k = 0; k < t.num_samples(); ++k) {
        const double x = w * t.t(k) + p;
        t.q(k, i) += amplitude * std::sin(x);
        t.qd(k, i) += amplitude * w * std::cos(x);
        t.qdd(k, i) -= amplitude * w * w * std::sin(x);
      }
    }
  }
  return t;
}

// A log the model does not explain by 5 %: a torque ripple of each drive
// (cogging: 5 % of the joint's torque RMS, 24 periods a turn, its phase
// set by where the drive was assembled: one per log) that the model leaves
// in the residuals, correlated along the motion. Over logs of motions that
// do not repeat, the white-noise std understate the errors; the reported
// ones hold. (A periodic excitation repeats the same model error every
// period: no std from one log can see it; the summary's model-error line
// does.)
TEST(CorrelatedResiduals, StdHoldForUnmodelledTorqueRipple) {
  const RobotModel model = testing::LoadDataset("puma560");
  const int n = model.num_joints();
  std::vector<JointLog> logs;
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::VectorXd::Constant(n, 0.5);
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    const JointLog trajectory =
        AperiodicTrajectory(model, 200.0, 100.0, 200 + seed);
    SimulationOptions sim_options;
    sim_options.seed = seed;
    JointLog log = SimulateMeasurements(
                       model, *model.parameters(), trajectory, sim_options,
                       noise)
                       .log;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> phase(0.0, 2 * M_PI);
    for (int j = 0; j < n; ++j) {
      const double rms =
          std::sqrt(log.tau.col(j).squaredNorm() / log.num_samples());
      const double assembled = phase(rng);
      for (Eigen::Index k = 0; k < log.num_samples(); ++k) {
        log.tau(k, j) += 0.05 * rms * std::sin(24 * log.q(k, j) + assembled);
      }
    }
    logs.push_back(log);
  }
  const ZSquares z = OverLogs(model, logs, {});
  EXPECT_EQ(z.correlated_used, 10);
  EXPECT_GT(z.white, 2.0);
  std::printf("ripple: mean z^2 %.3f reported, %.3f white (%d of 10 "
              "correlated)\n", z.reported, z.white, z.correlated_used);
  EXPECT_GT(z.reported, 0.7);
  EXPECT_LT(z.reported, 1.4);
}

}  // namespace
}  // namespace ident
