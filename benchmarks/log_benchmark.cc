// Reading, filtering and differentiating a long log: 1M rows, 7 joints.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "ident/logs/log_reader.h"
#include "ident/logs/signal_processing.h"
#include "ident/model/model_file.h"

namespace {

constexpr long kRows = 1000000;

// t, q1..q7, tau1..tau7 at 1 kHz with 9 significant digits (what a logger
// writes), generated once.
const std::string& LogPath() {
  static const std::string path = [] {
    const std::string p =
        (std::filesystem::temp_directory_path() / "ident_bench_1M.csv")
            .string();
    std::FILE* f = std::fopen(p.c_str(), "w");
    std::fprintf(f,
                 "t,q1,q2,q3,q4,q5,q6,q7,tau1,tau2,tau3,tau4,tau5,tau6,tau7\n");
    for (long k = 0; k < kRows; ++k) {
      const double t = 1e-3 * k;
      std::fprintf(f, "%.9g", t);
      for (int i = 0; i < 7; ++i)
        std::fprintf(f, ",%.9g", 0.5 * std::sin((1 + 0.1 * i) * t));
      for (int i = 0; i < 7; ++i)
        std::fprintf(f, ",%.9g", 20 * std::cos((1 + 0.1 * i) * t));
      std::fputc('\n', f);
    }
    std::fclose(f);
    return p;
  }();
  return path;
}

void BM_ReadFilterDifferentiate1M(benchmark::State& state) {
  const ident::RobotModel model = ident::LoadRobotModel(
      std::string(IDENT_DATASETS_DIR) + "/panda/model.yaml");
  const std::string& path = LogPath();
  const ident::LowPassFilter f = ident::ButterworthLowPass(4, 20.0, 1000.0);
  for (auto _ : state) {
    const ident::JointLog log = ident::ReadJointLog(path, model);
    const Eigen::MatrixXd q = ident::ZeroPhaseFilter(f, log.q);
    const Eigen::MatrixXd qd = ident::CentralDifference(q, 1e-3);
    const Eigen::MatrixXd qdd = ident::CentralDifference(qd, 1e-3);
    const Eigen::MatrixXd tau = ident::ZeroPhaseFilter(f, log.tau);
    benchmark::DoNotOptimize(qdd.data());
    benchmark::DoNotOptimize(tau.data());
  }
  state.SetItemsProcessed(state.iterations() * kRows);
}
BENCHMARK(BM_ReadFilterDifferentiate1M)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

void BM_Read1M(benchmark::State& state) {
  const ident::RobotModel model = ident::LoadRobotModel(
      std::string(IDENT_DATASETS_DIR) + "/panda/model.yaml");
  const std::string& path = LogPath();
  for (auto _ : state) {
    const ident::JointLog log = ident::ReadJointLog(path, model);
    benchmark::DoNotOptimize(log.q.data());
  }
  state.SetItemsProcessed(state.iterations() * kRows);
}
BENCHMARK(BM_Read1M)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
