// Designing an excitation trajectory for a 7-DoF arm (the Panda) with 5
// harmonics, the default options otherwise (3 restarts, 150 L-BFGS
// iterations each, a grid of 200 states). Target on a 2-core machine: 30 s.
#include <benchmark/benchmark.h>

#include "excitation/excitation_design.h"
#include "excitation/trajectory_quality.h"
#include "ident/base_parameters.h"
#include "ident/model_file.h"

namespace {

void BM_DesignExcitation7Dof5Harmonics(benchmark::State& state) {
  const ident::RobotModel model =
      ident::LoadRobotModel(IDENT_DATASETS_DIR "/panda/model.yaml");
  ident::ExcitationOptions options;
  options.harmonics = 5;
  options.period = static_cast<double>(state.range(0));
  double condition_number = 0.0;
  for (auto _ : state) {
    const ident::ExcitationResult result =
        ident::DesignExcitation(model, options);
    condition_number =
        ident::EvaluateTrajectory(model,
                                  ident::ComputeBaseParameters(model),
                                  result.trajectory.Sample(100))
            .condition_number;
    benchmark::DoNotOptimize(condition_number);
  }
  state.counters["cond"] = condition_number;
}
BENCHMARK(BM_DesignExcitation7Dof5Harmonics)
    ->ArgName("period_s")
    ->Arg(10)
    ->Arg(5)
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
