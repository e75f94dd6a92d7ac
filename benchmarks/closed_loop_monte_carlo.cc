// Monte Carlo comparison of the estimators on closed-loop logs, after
// BIRDy's setup (Leboutet et al. 2021): a robot under PD + computed torque
// (whose model is 10 % off) tracking a random Fourier reference (10 s, the
// controller at 1 kHz, logged at 200 Hz), noise on q (Gaussian plus
// encoder quantisation) and on tau; rates derived from q through a 20 Hz
// zero-phase low-pass. Per method over the runs, for each base parameter:
// the bias (mean error) in units of the true value and of its Monte Carlo
// standard error, the spread in units of the true value and of the mean
// predicted sigma; and the median time per estimate.
// Usage: closed_loop_monte_carlo MODEL.yaml [RUNS=100] [Q_SIGMA=5e-4]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "excitation/fourier_trajectory.h"
#include "ident/estimation/closed_loop_estimation.h"
#include "ident/estimation/identification.h"
#include "ident/logs/measurement_simulation.h"
#include "ident/model/model_file.h"

namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

std::string FormatPercent(double fraction) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2g", 100 * fraction);
  return buffer;
}

struct Runs {
  std::vector<Eigen::VectorXd> errors, stds;
  std::vector<double> seconds;
  int failed = 0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: closed_loop_monte_carlo MODEL.yaml [RUNS] "
                 "[Q_SIGMA] [METHODS, e.g. iv,didim]\n");
    return 2;
  }
  const ident::RobotModel model = ident::LoadRobotModel(argv[1]);
  const int runs = argc > 2 ? std::atoi(argv[2]) : 100;
  const double q_sigma = argc > 3 ? std::atof(argv[3]) : 5e-4;
  const int n = model.num_joints();
  const ident::JointLog reference =
      ident::RandomFeasibleTrajectory(model, 5, 2 * M_PI * 0.1, 7)
          .Sample(1000.0);
  ident::ClosedLoopController controller;
  controller.reference = reference;
  controller.nominal = *model.parameters();
  controller.nominal.links *= 0.9;
  controller.nominal.drive *= 0.9;
  controller.substeps = 1;
  ident::SimulationOptions simulation;
  simulation.closed_loop = true;
  simulation.nominal = controller.nominal;
  simulation.substeps = 1;
  simulation.log_every = 5;
  ident::MeasurementNoise noise;
  noise.position_sigma = Eigen::VectorXd::Constant(n, q_sigma);
  noise.encoder_step = Eigen::VectorXd::Constant(n, 2 * M_PI / (1 << 18));
  noise.torque_sigma = Eigen::VectorXd::Constant(n, 0.5);
  ident::PreparationOptions preparation;
  preparation.cutoff_hz = 20.0;
  preparation.derive_rates = true;
  preparation.margin = 40;
  preparation.min_speed = 0.05;
  std::vector<std::string> methods = {"ols", "wls", "tls", "iv", "didim"};
  if (argc > 4) {
    methods.clear();
    std::stringstream list(argv[4]);
    for (std::string m; std::getline(list, m, ',');) methods.push_back(m);
  }
  std::map<std::string, Runs> results;
  Eigen::VectorXd truth;
  ident::BaseParameters base;
  for (int run = 1; run <= runs; ++run) {
    simulation.seed = static_cast<std::uint32_t>(run);
    const ident::JointLog log = ident::SimulateMeasurements(
        model, *model.parameters(), reference, simulation, noise).log;
    for (const std::string& method : methods) {
      const auto start = std::chrono::steady_clock::now();
      Eigen::VectorXd beta, std;
      bool ok = true;
      try {
        if (method == "ols" || method == "wls") {
          ident::IdentificationOptions o;
          o.method = method == "ols" ? ident::EstimationMethod::kOls
                                     : ident::EstimationMethod::kWls;
          o.preparation = preparation;
          const ident::IdentificationResult r = ident::Identify(model, log, o);
          ok = r.termination_type == ident::TerminationType::kConverged;
          beta = r.beta;
          std = r.beta_std;
          base = r.base;
        } else {
          ident::ClosedLoopOptions o;
          o.method = method == "tls"  ? ident::ClosedLoopMethod::kTls
                     : method == "iv" ? ident::ClosedLoopMethod::kIv
                                      : ident::ClosedLoopMethod::kDidim;
          o.preparation = preparation;
          o.controller = controller;
          const ident::ClosedLoopResult r =
              ident::IdentifyClosedLoop(model, log, o);
          ok = r.converged;
          if (!ok) {
            std::fprintf(stderr, "run %d %s: not converged after %d iterations (%s)\n",
                         run, method.c_str(), r.iterations, r.message.c_str());
          }
          beta = r.beta;
          std = r.beta_std;
          base = r.base;
          if (r.damped_instruments > 0) {
            std::fprintf(stderr, "run %d %s: %s\n", run, method.c_str(),
                         r.message.c_str());
          }
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "run %d %s: %s\n", run, method.c_str(), e.what());
        ok = false;
      }
      const double seconds = std::chrono::duration<double>(
                                 std::chrono::steady_clock::now() - start)
                                 .count();
      Runs& r = results[method];
      if (!ok) {
        ++r.failed;
        continue;
      }
      if (truth.size() == 0) truth = base.K * model.ToVector(*model.parameters());
      r.errors.push_back(beta - truth);
      r.stds.push_back(std);
      r.seconds.push_back(seconds);
    }
    if (run % 10 == 0) std::fprintf(stderr, "closed_loop_monte_carlo: %d of %d runs\n", run, runs);
  }
  std::printf("%s, %d runs, q noise %g rad + 2^18-count encoder, tau noise 0.5 N m\n",
              model.name().c_str(), runs, q_sigma);
  std::printf("| method | median abs(bias)/true | max abs(bias)/(MC std error) | params with abs(bias) > 3 MC std errors | median spread/true | median spread/mean sigma | time per estimate |\n|---|---|---|---|---|---|---|\n");
  for (const std::string& method : methods) {
    const Runs& r = results[method];
    const int R = static_cast<int>(r.errors.size());
    if (R < 2) {
      std::printf("| %s | failed in %d runs |\n", method.c_str(), r.failed);
      continue;
    }
    std::vector<double> bias_true, bias_t, spread_true, spread_sigma;
    int biased = 0;
    double worst_t = 0.0;
    for (Eigen::Index k = 0; k < truth.size(); ++k) {
      double mean = 0.0, mean_sigma = 0.0;
      for (int i = 0; i < R; ++i) {
        mean += r.errors[i](k) / R;
        mean_sigma += r.stds[i](k) / R;
      }
      double var = 0.0;
      for (int i = 0; i < R; ++i) {
        var += (r.errors[i](k) - mean) * (r.errors[i](k) - mean) / (R - 1);
      }
      const double spread = std::sqrt(var);
      const double t = std::abs(mean) / (spread / std::sqrt(R));
      worst_t = std::max(worst_t, t);
      biased += t > 3.0;
      bias_t.push_back(t);
      // Relative figures only for parameters that are not ~0.
      if (std::abs(truth(k)) > 1e-3 * truth.cwiseAbs().maxCoeff()) {
        bias_true.push_back(std::abs(mean) / std::abs(truth(k)));
        spread_true.push_back(spread / std::abs(truth(k)));
      }
      spread_sigma.push_back(spread / mean_sigma);
    }
    std::printf("| %s | %.2g %% | %.1f | %d of %d | %.2g %% | %.2f | %.2f s |\n",
                method.c_str(),
                100 * Median(bias_true),
                worst_t,
                biased,
                static_cast<int>(truth.size()),
                100 * Median(spread_true),
                Median(spread_sigma),
                Median(r.seconds));
  }
  for (const std::string& method : methods) {
    if (results[method].failed) {
      std::printf("\n%s did not converge in %d runs\n", method.c_str(),
                  results[method].failed);
    }
  }
  // Per base parameter: bias / true value, bias / its Monte Carlo std
  // error, spread / true value and spread / mean predicted sigma.
  std::printf("\nper base parameter: bias/true %%, bias/(MC std error), spread/true %%, spread/sigma\n");
  std::printf("| base parameter | true |");
  for (const std::string& method : methods) std::printf(" %s |", method.c_str());
  std::printf("\n|---|---|");
  for (size_t m = 0; m < methods.size(); ++m) std::printf("---|");
  std::printf("\n");
  for (Eigen::Index k = 0; k < truth.size(); ++k) {
    std::printf("| %s | %.4g |", base.combinations[k].c_str(), truth(k));
    for (const std::string& method : methods) {
      const Runs& r = results[method];
      const int R = static_cast<int>(r.errors.size());
      if (R < 2) {
        std::printf(" - |");
        continue;
      }
      double mean = 0.0, mean_sigma = 0.0, var = 0.0;
      for (int i = 0; i < R; ++i) {
        mean += r.errors[i](k) / R;
        mean_sigma += r.stds[i](k) / R;
      }
      for (int i = 0; i < R; ++i) {
        var += (r.errors[i](k) - mean) * (r.errors[i](k) - mean) / (R - 1);
      }
      const double spread = std::sqrt(var);
      // Relative to the true value only where it is not ~0.
      const bool relative =
          std::abs(truth(k)) > 1e-3 * truth.cwiseAbs().maxCoeff();
      const std::string bias_true =
          relative ? FormatPercent(mean / std::abs(truth(k))) : "-";
      const std::string spread_true =
          relative ? FormatPercent(spread / std::abs(truth(k))) : "-";
      std::printf(" %s, %.1f, %s, %.2f |",
                  bias_true.c_str(),
                  mean / (spread / std::sqrt(R)),
                  spread_true.c_str(),
                  spread / mean_sigma);
    }
    std::printf("\n");
  }
  return 0;
}
