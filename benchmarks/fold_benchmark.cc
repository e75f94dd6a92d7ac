// The per-joint QR update that dominates a streamed identification: 64-row
// chunks of each Panda joint's active columns folded into its factor, as
// JointFactors does (the sizes from ActiveColumns, the rows random).
#include <benchmark/benchmark.h>

#include <random>

#include "ident/estimation/base_parameters.h"
#include "ident/estimation/internal/joint_factors.h"
#include "ident/estimation/least_squares.h"
#include "ident/model/model_file.h"

namespace {

constexpr Eigen::Index kChunk = 64;
constexpr int kChunksPerJoint = 64;

void BM_FoldPandaChunks(benchmark::State& state) {
  const ident::RobotModel model = ident::LoadRobotModel(
      std::string(IDENT_DATASETS_DIR) + "/panda/model.yaml");
  const ident::BaseParameters base = ident::ComputeBaseParameters(model);
  const auto active = ident::internal::ActiveColumns(model, base);
  std::mt19937 rng(1);
  std::normal_distribution<double> normal;
  std::vector<ident::StreamingLeastSquares> factors;
  std::vector<std::vector<Eigen::MatrixXd>> chunks(active.size());
  double flops = 0;
  for (size_t j = 0; j < active.size(); ++j) {
    const int c = static_cast<int>(active[j].size());
    factors.emplace_back(c);
    for (int k = 0; k < kChunksPerJoint; ++k) {
      chunks[j].push_back(Eigen::MatrixXd::NullaryExpr(
          kChunk, c + 1, [&] { return normal(rng); }));
    }
    flops += 2.0 * kChunk * (c + 1) * (c + 1) * kChunksPerJoint;
  }
  Eigen::MatrixXd rows;
  for (auto _ : state) {
    for (size_t j = 0; j < active.size(); ++j) {
      for (const Eigen::MatrixXd& chunk : chunks[j]) {
        rows = chunk;  // FoldRows overwrites its rows
        factors[j].FoldRows(rows);
      }
    }
    benchmark::DoNotOptimize(factors[0].factor().data());
  }
  state.counters["GFlop/s"] = benchmark::Counter(
      flops * 1e-9 * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
  state.SetItemsProcessed(state.iterations() * kChunk * kChunksPerJoint);
}
BENCHMARK(BM_FoldPandaChunks)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
