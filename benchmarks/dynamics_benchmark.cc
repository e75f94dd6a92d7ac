// Regressor and inverse dynamics timings on the shipped models, against a
// frozen copy of the 2026-12-17 code (benchmarks/reference_dynamics.cc).
//
// States are drawn within each joint's limits and cycled from a pool far
// larger than the caches (about 40 MB for the Panda), in the order a log
// would feed them.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <random>

#include "benchmarks/reference_dynamics.h"
#include "ident/dynamics/dynamics.h"
#include "ident/dynamics/regressor.h"
#include "ident/model/model_file.h"

namespace {

const char* ModelName(int64_t index) {
  static const char* kNames[] = {
      "planar2", "uarm2", "puma560", "stanford", "panda", "tx40"};
  return kNames[index];
}
constexpr int kNumModels = 6;

ident::RobotModel Load(int64_t index) {
  return ident::LoadRobotModel(std::string(IDENT_DATASETS_DIR) + "/" +
                               ModelName(index) + "/model.yaml");
}

// Column s holds [q; qd; qdd] of state s, uniform within the joint limits
// (a velocity or acceleration limit the model leaves open counts as 2 rad/s
// and 10 rad/s^2).
class StatePool {
 public:
  static constexpr int kCount = 1 << 18;

  explicit StatePool(const ident::RobotModel& model)
      : n_(model.num_joints()), x_(3 * model.num_joints(), kCount) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    for (int s = 0; s < kCount; ++s) {
      for (int i = 0; i < n_; ++i) {
        const ident::JointLimits& l = model.joint(i).limits;
        const double qd_max = std::isfinite(l.qd_max) ? l.qd_max : 2.0;
        const double qdd_max = std::isfinite(l.qdd_max) ? l.qdd_max : 10.0;
        x_(i, s) = 0.5 * (l.q_min + l.q_max) +
                   0.5 * (l.q_max - l.q_min) * unit(rng);
        x_(n_ + i, s) = qd_max * unit(rng);
        x_(2 * n_ + i, s) = qdd_max * unit(rng);
      }
    }
  }
  auto q(int s) const { return x_.col(s).head(n_); }
  auto qd(int s) const { return x_.col(s).segment(n_, n_); }
  auto qdd(int s) const { return x_.col(s).tail(n_); }

 private:
  int n_;
  Eigen::MatrixXd x_;
};

void Label(benchmark::State& state, const ident::RobotModel& model) {
  state.SetLabel(std::string(ModelName(state.range(0))) +
                 " n=" + std::to_string(model.num_joints()));
}

// The two implementations behind one call, so that each benchmark below
// times either with the same loop.
struct Library {
  explicit Library(const ident::RobotModel& model)
      : regressor(model), dynamics(model) {}
  void Regressor(const ident::RobotModel& model,
                 const StatePool& x,
                 int s,
                 Eigen::MatrixXd& Y) {
    ident::ComputeRegressor(model, x.q(s), x.qd(s), x.qdd(s), &regressor, Y);
  }
  void Dynamics(const ident::RobotModel& model,
                const ident::DynamicParameters& p,
                const StatePool& x,
                int s,
                Eigen::VectorXd& tau) {
    ident::InverseDynamics(model, p, x.q(s), x.qd(s), x.qdd(s), &dynamics, tau);
  }
  ident::RegressorWorkspace regressor;
  ident::InverseDynamicsWorkspace dynamics;
};

struct Reference {
  explicit Reference(const ident::RobotModel& model) : ws(model) {}
  void Regressor(const ident::RobotModel& model,
                 const StatePool& x,
                 int s,
                 Eigen::MatrixXd& Y) {
    ident::reference::ComputeRegressor(model, x.q(s), x.qd(s), x.qdd(s), &ws, Y);
  }
  void Dynamics(const ident::RobotModel& model,
                const ident::DynamicParameters& p,
                const StatePool& x,
                int s,
                Eigen::VectorXd& tau) {
    ident::reference::InverseDynamics(
        model, p, x.q(s), x.qd(s), x.qdd(s), &ws, tau);
  }
  ident::reference::Workspace ws;
};

template <typename Implementation>
void BM_Regressor(benchmark::State& state) {
  const ident::RobotModel model = Load(state.range(0));
  const StatePool pool(model);
  Implementation impl(model);
  Eigen::MatrixXd Y(model.num_joints(), model.num_parameters());
  int s = 0;
  for (auto _ : state) {
    impl.Regressor(model, pool, s, Y);
    benchmark::DoNotOptimize(Y.data());
    s = (s + 1) & (StatePool::kCount - 1);
  }
  Label(state, model);
}
BENCHMARK_TEMPLATE(BM_Regressor, Library)->DenseRange(0, kNumModels - 1);
BENCHMARK_TEMPLATE(BM_Regressor, Reference)->DenseRange(0, kNumModels - 1);

template <typename Implementation>
void BM_InverseDynamics(benchmark::State& state) {
  const ident::RobotModel model = Load(state.range(0));
  const StatePool pool(model);
  const ident::DynamicParameters params = *model.parameters();
  Implementation impl(model);
  Eigen::VectorXd tau(model.num_joints());
  int s = 0;
  for (auto _ : state) {
    impl.Dynamics(model, params, pool, s, tau);
    benchmark::DoNotOptimize(tau.data());
    s = (s + 1) & (StatePool::kCount - 1);
  }
  Label(state, model);
}
BENCHMARK_TEMPLATE(BM_InverseDynamics, Library)
    ->DenseRange(0, kNumModels - 1);
BENCHMARK_TEMPLATE(BM_InverseDynamics, Reference)
    ->DenseRange(0, kNumModels - 1);

constexpr int kRound = 4096;

// Times `a` and `b` (each: ns per unit for the round of pool states from
// `start`) in alternating rounds of kRound states, one pair per benchmark
// iteration, so that both see the same machine load; which goes first
// alternates, so neither always meets a warm cache. Sets the counters
// a_name and b_name to their median and ratio_name to the median over
// rounds of a / b.
template <typename RoundA, typename RoundB>
void AlternatingRounds(benchmark::State& state, RoundA a, RoundB b,
                       const char* a_name, const char* b_name,
                       const char* ratio_name) {
  std::vector<double> ratios, a_ns, b_ns;
  int start = 0;
  for (auto _ : state) {
    double ta, tb;
    if (ratios.size() % 2 == 0) {
      ta = a(start);
      tb = b(start);
    } else {
      tb = b(start);
      ta = a(start);
    }
    a_ns.push_back(ta);
    b_ns.push_back(tb);
    ratios.push_back(ta / tb);
    start = (start + kRound) & (StatePool::kCount - 1);
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  state.counters[a_name] = median(a_ns);
  state.counters[b_name] = median(b_ns);
  state.counters[ratio_name] = median(ratios);
}

// Library against reference on the same states, in alternating rounds of
// 4096 states each, so that both see the same machine load: `ratio` is the
// median over rounds of library time / reference time. The exactness of
// the library's regressor is printed beside it: `Ypi_vs_rnea`, the largest
// |Y pi - tau| / |tau| over 1000 pool states, with tau from the library's
// inverse dynamics (the property tests/regressor_test.cc demands to 1e-12).
void BM_SideBySide(benchmark::State& state) {
  const ident::RobotModel model = Load(state.range(0));
  const bool regressor = state.range(1) == 0;
  const StatePool pool(model);
  const ident::DynamicParameters params = *model.parameters();
  Library library(model);
  Reference reference(model);
  Eigen::MatrixXd Y(model.num_joints(), model.num_parameters());
  Eigen::VectorXd tau(model.num_joints());

  double worst = 0.0;
  const Eigen::VectorXd pi = model.ToVector(params);
  for (int s = 0; s < 1000; ++s) {
    library.Regressor(model, pool, s, Y);
    library.Dynamics(model, params, pool, s, tau);
    worst = std::max(worst, (Y * pi - tau).norm() / tau.norm());
  }

  using Clock = std::chrono::steady_clock;
  auto round = [&](auto& impl) {
    return [&](int start) {
      const Clock::time_point t0 = Clock::now();
      for (int s = start; s < start + kRound; ++s) {
        if (regressor) {
          impl.Regressor(model, pool, s, Y);
          benchmark::DoNotOptimize(Y.data());
        } else {
          impl.Dynamics(model, params, pool, s, tau);
          benchmark::DoNotOptimize(tau.data());
        }
      }
      return std::chrono::duration<double, std::nano>(Clock::now() - t0)
                 .count() /
             kRound;
    };
  };
  AlternatingRounds(state, round(library), round(reference), "library_ns",
                    "reference_ns", "ratio");
  state.counters["Ypi_vs_rnea"] = worst;
  state.SetLabel(std::string(ModelName(state.range(0))) +
                 (regressor ? " regressor" : " inverse dynamics"));
}
BENCHMARK(BM_SideBySide)
    ->ArgsProduct({benchmark::CreateDenseRange(0, kNumModels - 1, 1), {0, 1}})
    ->Unit(benchmark::kMillisecond);

// The stacked observation matrix of 10 000 states into preallocated
// storage (reported per state). A fresh 55 MB allocation per iteration would
// measure this VM's page faults instead.
void BM_ObservationMatrix10k(benchmark::State& state) {
  const ident::RobotModel model = Load(state.range(0));
  const int n = model.num_joints();
  const StatePool pool(model);
  Eigen::MatrixXd Q(10000, n), Qd(10000, n), Qdd(10000, n);
  for (int s = 0; s < 10000; ++s) {
    Q.row(s) = pool.q(s).transpose();
    Qd.row(s) = pool.qd(s).transpose();
    Qdd.row(s) = pool.qdd(s).transpose();
  }
  ident::RegressorWorkspace ws(model);
  Eigen::MatrixXd W(10000 * n, model.num_parameters());
  for (auto _ : state) {
    ident::ComputeObservationMatrix(model, Q, Qd, Qdd, &ws, W);
    benchmark::DoNotOptimize(W.data());
  }
  state.SetItemsProcessed(state.iterations() * 10000);
  Label(state, model);
}
BENCHMARK(BM_ObservationMatrix10k)
    ->DenseRange(0, kNumModels - 1)
    ->Unit(benchmark::kMillisecond);

// Inverse and forward dynamics of 10 000 states with one workspace, as the
// Python module's vectorised calls run them (reported per state).
void BM_InverseDynamics10k(benchmark::State& state) {
  const ident::RobotModel model = Load(state.range(0));
  const ident::DynamicParameters params = *model.parameters();
  const StatePool pool(model);
  ident::InverseDynamicsWorkspace ws(model);
  Eigen::VectorXd tau(model.num_joints());
  for (auto _ : state) {
    for (int s = 0; s < 10000; ++s) {
      const int k = s & (StatePool::kCount - 1);
      ident::InverseDynamics(
          model, params, pool.q(k), pool.qd(k), pool.qdd(k), &ws, tau);
      benchmark::DoNotOptimize(tau.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * 10000);
  Label(state, model);
}
BENCHMARK(BM_InverseDynamics10k)
    ->DenseRange(0, kNumModels - 1)
    ->Unit(benchmark::kMillisecond);

void BM_ForwardDynamics10k(benchmark::State& state) {
  const ident::RobotModel model = Load(state.range(0));
  const ident::DynamicParameters params = *model.parameters();
  const StatePool pool(model);
  std::vector<Eigen::VectorXd> tau;
  for (int k = 0; k < StatePool::kCount; ++k) {
    tau.push_back(ident::InverseDynamics(
        model, params, pool.q(k), pool.qd(k), pool.qdd(k)));
  }
  ident::ForwardDynamicsWorkspace ws(model);
  Eigen::VectorXd qdd(model.num_joints());
  for (auto _ : state) {
    for (int s = 0; s < 10000; ++s) {
      const int k = s & (StatePool::kCount - 1);
      ident::ForwardDynamics(
          model, params, pool.q(k), pool.qd(k), tau[k], &ws, qdd);
      benchmark::DoNotOptimize(qdd.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * 10000);
  Label(state, model);
}
BENCHMARK(BM_ForwardDynamics10k)
    ->DenseRange(0, kNumModels - 1)
    ->Unit(benchmark::kMillisecond);

// A tree against a chain, per joint: Baxter's two arms and head (15
// joints on a fixed torso, from ../shared/robots, its fingers held) against
// the Panda, both with the Panda's drive terms, in alternating rounds of
// 4096 states as BM_SideBySide. `per_joint_ratio` is the median over rounds
// of (tree ns / 15) / (chain ns / 7); range(0) 0 times the regressor, 1
// inverse dynamics. Skipped without ../shared/robots.
void BM_TreePerJoint(benchmark::State& state) {
  const std::string urdf =
      std::string(IDENT_SHARED_ROBOTS_DIR) +
      "/example-robot-data/robots/baxter_description/urdf/baxter.urdf";
  if (!std::filesystem::exists(urdf)) {
    state.SkipWithError("../shared/robots is not beside this checkout");
    return;
  }
  const bool regressor = state.range(0) == 0;
  const ident::RobotModel panda = Load(4);
  ident::ModelLoadOptions fifteen;
  fifteen.joints = "head_pan,left_*,right_*";
  ident::RobotDescription d =
      ident::LoadRobotModel(urdf, fifteen).description();
  d.drive = panda.drive();
  const ident::RobotModel baxter(d);
  const StatePool panda_pool(panda), baxter_pool(baxter);
  const ident::DynamicParameters panda_p = *panda.parameters();
  const ident::DynamicParameters baxter_p = *baxter.parameters();
  Library panda_lib(panda), baxter_lib(baxter);
  Eigen::MatrixXd Yp(panda.num_joints(), panda.num_parameters());
  Eigen::MatrixXd Yb(baxter.num_joints(), baxter.num_parameters());
  Eigen::VectorXd tau_p(panda.num_joints()), tau_b(baxter.num_joints());
  using Clock = std::chrono::steady_clock;
  // ns per joint for a round of `model`'s states.
  auto round = [&](const ident::RobotModel& model, const StatePool& pool,
                   const ident::DynamicParameters& p, Library& lib,
                   Eigen::MatrixXd& Y, Eigen::VectorXd& tau) {
    return [&, regressor](int start) {
      const Clock::time_point t0 = Clock::now();
      for (int s = start; s < start + kRound; ++s) {
        if (regressor) {
          lib.Regressor(model, pool, s, Y);
          benchmark::DoNotOptimize(Y.data());
        } else {
          lib.Dynamics(model, p, pool, s, tau);
          benchmark::DoNotOptimize(tau.data());
        }
      }
      return std::chrono::duration<double, std::nano>(Clock::now() - t0)
                 .count() /
             kRound / model.num_joints();
    };
  };
  AlternatingRounds(state,
                    round(baxter, baxter_pool, baxter_p, baxter_lib, Yb, tau_b),
                    round(panda, panda_pool, panda_p, panda_lib, Yp, tau_p),
                    "tree_ns_per_joint", "chain_ns_per_joint",
                    "per_joint_ratio");
  state.SetLabel(regressor ? "baxter15 vs panda regressor"
                           : "baxter15 vs panda inverse dynamics");
}
BENCHMARK(BM_TreePerJoint)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
