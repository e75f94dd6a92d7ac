// Writes a long log CSV (t, q, qd, qdd, tau) for a model with nominal
// parameters, row by row, so that its size is bounded by the disk only:
// a seeded random feasible Fourier trajectory (period 10 s) repeated, exact
// inverse-dynamics torques plus Gaussian noise. For the streaming benchmark
// of identify (hour_log_10khz.sh).
//   long_log_writer MODEL RATE_HZ SECONDS TAU_SIGMA OUT.csv
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "excitation/fourier_trajectory.h"
#include "ident/dynamics/dynamics.h"
#include "ident/model/model_file.h"

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr,
                 "usage: long_log_writer MODEL RATE_HZ SECONDS TAU_SIGMA "
                 "OUT.csv\n");
    return 2;
  }
  const ident::RobotModel model = ident::LoadRobotModel(argv[1]);
  const double rate = std::atof(argv[2]), seconds = std::atof(argv[3]);
  const double sigma = std::atof(argv[4]);
  const int n = model.num_joints();
  const ident::FourierTrajectory tr =
      ident::RandomFeasibleTrajectory(model, 5, 2 * M_PI / 10.0, 1);
  std::FILE* out = std::fopen(argv[5], "w");
  if (out == nullptr) return 1;
  std::fputs("t", out);
  for (const char* kind : {"q", "qd", "qdd", "tau"}) {
    for (int i = 1; i <= n; ++i) std::fprintf(out, ",%s%d", kind, i);
  }
  std::fputc('\n', out);
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, sigma);
  ident::InverseDynamicsWorkspace ws(model);
  Eigen::VectorXd q(n), qd(n), qdd(n), tau(n);
  const long rows = static_cast<long>(rate * seconds);
  for (long k = 0; k < rows; ++k) {
    const double t = k / rate;
    tr.Evaluate(t, q, qd, qdd);
    ident::InverseDynamics(model, *model.parameters(), q, qd, qdd, &ws, tau);
    std::fprintf(out, "%.7f", t);
    for (const Eigen::VectorXd* v : {&q, &qd, &qdd}) {
      for (int i = 0; i < n; ++i) std::fprintf(out, ",%.9g", (*v)(i));
    }
    for (int i = 0; i < n; ++i) std::fprintf(out, ",%.9g", tau(i) + noise(rng));
    std::fputc('\n', out);
    if (k % 3600000 == 0) {
      std::fprintf(stderr, "long_log_writer: %ld of %ld rows\n", k, rows);
    }
  }
  return std::fclose(out) == 0 ? 0 : 1;
}
