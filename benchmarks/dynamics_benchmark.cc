// Regressor and inverse dynamics timings on the shipped models.
#include <benchmark/benchmark.h>

#include <random>

#include "ident/dynamics.h"
#include "ident/model_file.h"
#include "ident/regressor.h"

namespace {

ident::RobotModel Load(const char* name) {
  return ident::LoadRobotModel(std::string(IDENT_DATASETS_DIR) + "/" + name +
                               "/model.yaml");
}

// A pool of random states so that branch prediction and caches see varied
// inputs, as in a real log.
struct States {
  explicit States(const ident::RobotModel& model, int count = 256) {
    std::mt19937 rng(7);
    std::normal_distribution<double> normal;
    const int n = model.num_joints();
    q.resize(n, count);
    qd.resize(n, count);
    qdd.resize(n, count);
    for (int s = 0; s < count; ++s) {
      for (int i = 0; i < n; ++i) {
        q(i, s) = normal(rng);
        qd(i, s) = normal(rng);
        qdd(i, s) = normal(rng);
      }
    }
  }
  Eigen::MatrixXd q, qd, qdd;
};

const char* ModelName(int64_t index) {
  static const char* kNames[] = {"planar2", "uarm2", "puma560", "panda"};
  return kNames[index];
}

void BM_Regressor(benchmark::State& state) {
  const ident::RobotModel model = Load(ModelName(state.range(0)));
  const States states(model);
  ident::RegressorWorkspace ws(model);
  Eigen::MatrixXd Y(model.num_joints(), model.num_parameters());
  int s = 0;
  for (auto _ : state) {
    ident::ComputeRegressor(
        model, states.q.col(s), states.qd.col(s), states.qdd.col(s), &ws, Y);
    benchmark::DoNotOptimize(Y.data());
    s = (s + 1) & 255;
  }
  state.SetLabel(std::string(ModelName(state.range(0))) +
                 " n=" + std::to_string(model.num_joints()));
}
BENCHMARK(BM_Regressor)->DenseRange(0, 3);

void BM_InverseDynamics(benchmark::State& state) {
  const ident::RobotModel model = Load(ModelName(state.range(0)));
  const States states(model);
  const ident::DynamicParameters params = *model.parameters();
  ident::InverseDynamicsWorkspace ws(model);
  Eigen::VectorXd tau(model.num_joints());
  int s = 0;
  for (auto _ : state) {
    ident::InverseDynamics(model,
                           params,
                           states.q.col(s),
                           states.qd.col(s),
                           states.qdd.col(s),
                           &ws,
                           tau);
    benchmark::DoNotOptimize(tau.data());
    s = (s + 1) & 255;
  }
  state.SetLabel(std::string(ModelName(state.range(0))) +
                 " n=" + std::to_string(model.num_joints()));
}
BENCHMARK(BM_InverseDynamics)->DenseRange(0, 3);

// The stacked observation matrix of 10 000 states into preallocated
// storage (reported per state). A fresh 55 MB allocation per iteration would
// measure this VM's page faults instead.
void BM_ObservationMatrix10k(benchmark::State& state) {
  const ident::RobotModel model = Load(ModelName(state.range(0)));
  const int n = model.num_joints();
  const States pool(model, 10000);
  const Eigen::MatrixXd Q = pool.q.transpose(), Qd = pool.qd.transpose(),
                        Qdd = pool.qdd.transpose();
  ident::RegressorWorkspace ws(model);
  Eigen::MatrixXd W(10000 * n, model.num_parameters());
  for (auto _ : state) {
    ident::ComputeObservationMatrix(model, Q, Qd, Qdd, &ws, W);
    benchmark::DoNotOptimize(W.data());
  }
  state.SetItemsProcessed(state.iterations() * 10000);
  state.SetLabel(std::string(ModelName(state.range(0))) +
                 " n=" + std::to_string(n));
}
BENCHMARK(BM_ObservationMatrix10k)
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
