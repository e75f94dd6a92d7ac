// Designing an excitation trajectory for a 7-DoF arm (the Panda) with 5
// harmonics, the default options otherwise (3 restarts, 150 L-BFGS
// iterations each, a grid of 200 states). Target on a 2-core machine: 30 s.
#include <benchmark/benchmark.h>

#include "excitation/excitation_design.h"
#include "excitation/trajectory_quality.h"
#include "ident/estimation/base_parameters.h"
#include "ident/model/model_file.h"

namespace {

// Designs, and scores the result at 100 Hz.
ident::ExcitationResult Design(const ident::RobotModel& model,
                               const ident::ExcitationOptions& options,
                               double* condition_number) {
  ident::ExcitationResult result = ident::DesignExcitation(model, options);
  *condition_number =
      ident::EvaluateTrajectory(model,
                                ident::ComputeBaseParameters(model),
                                result.trajectory.Sample(100))
          .condition_number;
  return result;
}

void BM_DesignExcitation7Dof5Harmonics(benchmark::State& state) {
  const ident::RobotModel model =
      ident::LoadRobotModel(IDENT_DATASETS_DIR "/panda/model.yaml");
  ident::ExcitationOptions options;
  options.harmonics = 5;
  options.period = static_cast<double>(state.range(0));
  double condition_number = 0.0;
  for (auto _ : state) {
    Design(model, options, &condition_number);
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

// The constrained case of issue 16: the Panda at omega_f = 0.15 pi (13.33 s,
// rounded to 13.33 s at 100 Hz), a floor at 0.3 m for every frame past
// joint 2 (stricter than the 0.05 m, which the design does not
// reach), a workspace box, self-collision of the model's capsules, the
// torque limits under the nominal parameters. Target: 60 s (issue 32: 20 s).
// The argument: threads for the restarts (0: every core, 1: serial).
void BM_DesignConstrainedPanda(benchmark::State& state) {
  const ident::RobotModel model =
      ident::LoadRobotModel(IDENT_DATASETS_DIR "/panda/model.yaml");
  ident::ExcitationOptions options;
  options.harmonics = 5;
  options.period = 13.33;
  options.workspace.floor = 0.3;
  options.workspace.first_link = 3;
  options.workspace.box = Eigen::AlignedBox3d(Eigen::Vector3d(-0.9, -0.9, 0),
                                              Eigen::Vector3d(0.9, 0.9, 1.3));
  options.workspace.self_collision = ident::SelfCollisionFromModel(model, 0.0);
  options.threads = static_cast<int>(state.range(0));
  double condition_number = 0.0, torque_margin = 0.0;
  ident::WorkspaceMargins margins;
  for (auto _ : state) {
    const ident::ExcitationResult result =
        Design(model, options, &condition_number);
    margins = ident::CheckWorkspace(model, options.workspace,
                                    result.trajectory, 13330);
    torque_margin =
        ident::TorqueMargin(model, options, result.trajectory, 13330);
    benchmark::DoNotOptimize(condition_number);
  }
  state.counters["cond"] = condition_number;
  state.counters["floor_margin_m"] = margins.floor;
  state.counters["box_margin_m"] = margins.box;
  state.counters["self_collision_margin_m"] = margins.self_collision;
  state.counters["tau_margin_Nm"] = torque_margin;
}
BENCHMARK(BM_DesignConstrainedPanda)
    ->Arg(0)
    ->Arg(1)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
