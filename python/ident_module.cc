// The Python module `ident`: models, regressor, dynamics and base
// parameters on numpy arrays (one state, or many as rows), and
// identification with the report dictionary of `identify --json`.
// InputError becomes ident.InputError (a ValueError) with the same
// one-line message.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "ident/dynamics/dynamics.h"
#include "ident/dynamics/regressor.h"
#include "ident/estimation/base_parameters.h"
#include "ident/estimation/identification.h"
#include "ident/logs/log_format.h"
#include "ident/logs/log_reader.h"
#include "ident/model/model_file.h"
#include "ident/support/error.h"
#include "tasks/excitation_run.h"
#include "reports/identification_report.h"
#include "tasks/excite_task.h"
#include "tasks/inspect_task.h"
#include "tasks/simulate_task.h"
#include "tasks/identify_task.h"

namespace py = pybind11;

namespace ident {
namespace {

using RowMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The parameters to use: the model's nominal ones unless given.
DynamicParameters ParametersOrNominal(const RobotModel& model,
                                      const std::optional<Eigen::VectorXd>& theta) {
  if (theta) {
    IDENT_THROW_UNLESS(theta->size() == model.num_parameters(),
                       "theta: expected ", model.num_parameters(),
                       " parameters, got ", theta->size());
    return model.FromVector(*theta);
  }
  IDENT_THROW_UNLESS(model.parameters().has_value(),
                     model.name(),
                     ": expected theta or a model with parameters, got "
                     "neither");
  return *model.parameters();
}

// Many states as the rows of N x n arrays (one state: N = 1).
RowMatrix States(const py::array_t<double>& a, int n, const char* what) {
  const py::buffer_info b = a.request();
  IDENT_THROW_UNLESS(b.ndim == 1 || b.ndim == 2,
                     what, ": expected a vector or an N x ", n,
                     " array, got ", b.ndim, " dimensions");
  const Eigen::Index rows = b.ndim == 1 ? 1 : b.shape[0];
  const Eigen::Index cols = b.ndim == 1 ? b.shape[0] : b.shape[1];
  IDENT_THROW_UNLESS(cols == n, what, ": expected ", n, " joints, got ", cols);
  RowMatrix m(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r) {
    for (Eigen::Index c = 0; c < cols; ++c) {
      m(r, c) = b.ndim == 1 ? a.at(c) : a.at(r, c);
    }
  }
  return m;
}

// Three arrays of states (q, qd and qdd or tau) that must agree in size.
struct States3 {
  RowMatrix a, b, c;
  bool one_state;
};

States3 ReadStates(const RobotModel& model,
                   const py::array_t<double>& a,
                   const py::array_t<double>& b,
                   const py::array_t<double>& c,
                   const char* c_name) {
  const int n = model.num_joints();
  States3 s{States(a, n, "q"), States(b, n, "qd"), States(c, n, c_name),
            a.ndim() == 1};
  IDENT_THROW_UNLESS(s.a.rows() == s.b.rows() && s.a.rows() == s.c.rows(),
                     "q, qd, ", c_name, ": expected as many states each, got ",
                     s.a.rows(), ", ", s.b.rows(), ", ", s.c.rows());
  return s;
}

py::object RegressorOf(const RobotModel& model,
                       const py::array_t<double>& q,
                       const py::array_t<double>& qd,
                       const py::array_t<double>& qdd,
                       const py::object& out) {
  const States3 s = ReadStates(model, q, qd, qdd, "qdd");
  const Eigen::Index rows = s.a.rows() * model.num_joints(),
                     cols = model.num_parameters();
  if (out.is_none()) {
    Eigen::MatrixXd W;
    {
      py::gil_scoped_release release;
      W = ObservationMatrix(model, s.a, s.b, s.c);
    }
    return py::cast(std::move(W));
  }
  // Into the caller's array (column-major, as Eigen's): no allocation, so
  // repeated calls cost what the C++ call costs.
  const bool usable = [&] {
    if (!py::isinstance<py::array>(out)) return false;
    const auto a = py::reinterpret_borrow<py::array>(out);
    return a.dtype().is(py::dtype::of<double>()) && a.ndim() == 2 &&
           a.shape(0) == rows && a.shape(1) == cols && a.writeable() &&
           (a.flags() & py::array::f_style);
  }();
  IDENT_THROW_UNLESS(usable,
                     "out: expected a writeable Fortran-ordered float64 "
                     "array of ", rows, " x ", cols);
  auto array = py::reinterpret_borrow<py::array>(out);
  Eigen::Map<Eigen::MatrixXd> target(
      static_cast<double*>(array.mutable_data()), rows, cols);
  {
    py::gil_scoped_release release;
    RegressorWorkspace workspace(model);
    ComputeObservationMatrix(model, s.a, s.b, s.c, &workspace, target);
  }
  return out;
}

// The rows of an N x n result as Python gives them back: a vector for one
// state.
py::object StatesResult(RowMatrix result, bool one_state) {
  if (one_state) return py::cast(Eigen::VectorXd(result.row(0).transpose()));
  return py::cast(std::move(result));
}

// tau of every state, with one workspace for all of them.
py::object InverseDynamicsOf(const RobotModel& model,
                             const py::array_t<double>& q,
                             const py::array_t<double>& qd,
                             const py::array_t<double>& qdd,
                             const std::optional<Eigen::VectorXd>& theta) {
  const DynamicParameters p = ParametersOrNominal(model, theta);
  const States3 s = ReadStates(model, q, qd, qdd, "qdd");
  const int n = model.num_joints();
  RowMatrix tau(s.a.rows(), n);
  {
    py::gil_scoped_release release;
    InverseDynamicsWorkspace workspace(model);
    Eigen::VectorXd qk(n), qdk(n), qddk(n), tauk(n);
    for (Eigen::Index k = 0; k < s.a.rows(); ++k) {
      qk = s.a.row(k).transpose();
      qdk = s.b.row(k).transpose();
      qddk = s.c.row(k).transpose();
      CheckState(model, qk, qdk, qddk);
      InverseDynamics(model, p, qk, qdk, qddk, &workspace, tauk);
      tau.row(k) = tauk.transpose();
    }
  }
  return StatesResult(std::move(tau), s.one_state);
}

// qdd of every state, with one workspace for all of them.
py::object ForwardDynamicsOf(const RobotModel& model,
                             const py::array_t<double>& q,
                             const py::array_t<double>& qd,
                             const py::array_t<double>& tau,
                             const std::optional<Eigen::VectorXd>& theta) {
  const DynamicParameters p = ParametersOrNominal(model, theta);
  const States3 s = ReadStates(model, q, qd, tau, "tau");
  const int n = model.num_joints();
  RowMatrix qdd(s.a.rows(), n);
  {
    py::gil_scoped_release release;
    ForwardDynamicsWorkspace workspace(model);
    Eigen::VectorXd qk(n), qdk(n), tauk(n), qddk(n);
    for (Eigen::Index k = 0; k < s.a.rows(); ++k) {
      qk = s.a.row(k).transpose();
      qdk = s.b.row(k).transpose();
      tauk = s.c.row(k).transpose();
      CheckState(model, qk, qdk, workspace.zero);
      IDENT_THROW_UNLESS(
          ForwardDynamics(model, p, qk, qdk, tauk, &workspace, qddk),
          "forward dynamics: expected a positive definite M(q), got an "
          "indefinite one (physically invalid parameters)");
      qdd.row(k) = qddk.transpose();
    }
  }
  return StatesResult(std::move(qdd), s.one_state);
}

py::dict BaseParametersOf(const RobotModel& model) {
  const BaseParameters base = ComputeBaseParameters(model);
  py::dict d;
  d["rank"] = base.rank;
  d["num_standard_parameters"] = base.num_standard_parameters;
  d["standard_names"] = base.standard_names;
  d["independent"] = base.independent;
  d["combinations"] = base.combinations;
  d["K"] = base.K;
  return d;
}

// The report as `identify --json` writes it, as Python objects.
py::object ToPython(const nlohmann::json& report) {
  return py::module_::import("json").attr("loads")(report.dump());
}

JointLog LogFromArrays(const RobotModel& model, const py::dict& arrays) {
  const int n = model.num_joints();
  JointLog log;
  auto column = [&](const char* key) {
    return Eigen::MatrixXd(States(arrays[key].cast<py::array_t<double>>(), n, key));
  };
  IDENT_THROW_UNLESS(arrays.contains("t") && arrays.contains("q") &&
                         arrays.contains("tau"),
                     "log: expected arrays t, q and tau (and qd, qdd), got ",
                     py::str(arrays.attr("keys")()).cast<std::string>());
  log.t = arrays["t"].cast<Eigen::VectorXd>();
  log.q = column("q");
  log.tau = column("tau");
  log.has_torque = true;
  if (arrays.contains("qd")) {
    log.qd = column("qd");
    log.has_velocity = true;
  }
  if (arrays.contains("qdd")) {
    log.qdd = column("qdd");
    log.has_acceleration = true;
  }
  IDENT_THROW_UNLESS(log.q.rows() == log.t.size() &&
                         log.tau.rows() == log.t.size(),
                     "log: expected as many rows in q and tau as in t, got ",
                     log.q.rows(), " and ", log.tau.rows(), " for ",
                     log.t.size());
  return log;
}

// A task's options as keywords: the CLI's names in snake_case, stored into
// the task's struct (whose defaults are the CLI's), with the CLI's check of
// each value. tests/test_ident.py checks the names against the CLI's
// --help.
template <typename Options>
using KeywordSetter = std::function<void(const std::string& name,
                                         const py::handle& value,
                                         Options* options)>;
template <typename Options>
using KeywordTable = std::vector<std::pair<std::string, KeywordSetter<Options>>>;

enum class Bound { kNone, kAtLeastZero, kAboveZero };

template <typename T>
void CheckBound(const std::string& name, const T& value, Bound bound) {
  if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
    IDENT_THROW_UNLESS(bound != Bound::kAtLeastZero || value >= 0,
                       name, ": expected a number >= 0, got ", value);
    IDENT_THROW_UNLESS(bound != Bound::kAboveZero || value > 0,
                       name, ": expected a number > 0, got ", value);
  }
}

template <typename Options, typename T>
KeywordSetter<Options> Keyword(T& (*field)(Options&),
                               Bound bound = Bound::kNone) {
  return [field, bound](const std::string& name, const py::handle& value,
                        Options* options) {
    T v;
    try {
      v = value.template cast<T>();
    } catch (const py::cast_error&) {
      internal::ThrowInputError(internal::StrCat(
          name, ": expected ", py::type_id<T>(), ", got ",
          py::str(value).cast<std::string>()));
    }
    CheckBound(name, v, bound);
    field(*options) = v;
  };
}

// One of a list of words, as the CLI's IsMember.
template <typename Options>
KeywordSetter<Options> Word(std::string& (*field)(Options&),
                            std::vector<std::string> words) {
  return [field, words](const std::string& name, const py::handle& value,
                        Options* options) {
    const std::string v = py::str(value).cast<std::string>();
    if (std::find(words.begin(), words.end(), v) == words.end()) {
      std::string list;
      for (const std::string& w : words) list += (list.empty() ? "" : ", ") + w;
      internal::ThrowInputError(
          internal::StrCat(name, ": expected ", list, ", got ", v));
    }
    field(*options) = v;
  };
}

// Stores the keywords into the options; each one given is recorded by its
// CLI name (a flag set to False counts as not given, as on the command
// line).
template <typename Options>
void ApplyKeywords(const KeywordTable<Options>& table,
                   const py::kwargs& keywords,
                   const char* task,
                   Options* options) {
  for (const auto& [key, value] : keywords) {
    const std::string name = py::str(key).cast<std::string>();
    const auto it = std::find_if(table.begin(), table.end(),
                                 [&](const auto& k) { return k.first == name; });
    IDENT_THROW_UNLESS(it != table.end(), name, ": expected a keyword of ",
                       task, " (ident.", task, "_keywords()), got an unknown "
                       "one");
    it->second(name, value, options);
    if (py::isinstance<py::bool_>(value) && !value.template cast<bool>()) {
      continue;
    }
    std::string cli = "--" + name;
    std::replace(cli.begin(), cli.end(), '_', '-');
    options->given.insert(cli);
  }
}

template <typename Options>
std::vector<std::string> KeywordNames(const KeywordTable<Options>& table) {
  std::vector<std::string> names;
  for (const auto& entry : table) names.push_back(entry.first);
  return names;
}

template <typename Options>
std::string KeywordList(const KeywordTable<Options>& table) {
  std::string list;
  for (const auto& entry : table) list += (list.empty() ? "" : ", ") + entry.first;
  return list;
}

#define IDENT_FIELD(Options, expr) \
  +[](Options& o) -> auto& { return o.expr; }
#define IDENT_ID(expr) IDENT_FIELD(IdentifyTaskOptions, expr)
#define IDENT_EX(expr) IDENT_FIELD(ExciteTaskOptions, expr)
#define IDENT_SIM(expr) IDENT_FIELD(SimulateTaskOptions, expr)
#define IDENT_INS(expr) IDENT_FIELD(InspectTaskOptions, expr)

const KeywordTable<IdentifyTaskOptions>& IdentifyKeywords() {
  static const KeywordTable<IdentifyTaskOptions> keywords = {
      {"output", Keyword(IDENT_ID(output))},
      {"method", Word(IDENT_ID(method), {"ols", "wls", "huber", "cauchy",
                                         "tukey", "tls", "iv", "didim"})},
      {"reference", Keyword(IDENT_ID(reference))},
      {"nominal", Keyword(IDENT_ID(nominal))},
      {"kp", Keyword(IDENT_ID(kp))},
      {"kd", Keyword(IDENT_ID(kd))},
      {"substeps", Keyword(IDENT_ID(substeps), Bound::kAboveZero)},
      {"validate", Keyword(IDENT_ID(validate))},
      {"cutoff", Keyword(IDENT_ID(estimation.preparation.cutoff_hz),
                         Bound::kAtLeastZero)},
      {"order", Keyword(IDENT_ID(estimation.preparation.order))},
      {"derive", Keyword(IDENT_ID(estimation.preparation.derive_rates))},
      {"savitzky_golay", Keyword(IDENT_ID(savitzky_golay))},
      {"decimate", Keyword(IDENT_ID(estimation.preparation.decimation),
                           Bound::kAboveZero)},
      {"margin", Keyword(IDENT_ID(estimation.preparation.margin),
                         Bound::kAtLeastZero)},
      {"min_speed", Keyword(IDENT_ID(estimation.preparation.min_speed),
                            Bound::kAtLeastZero)},
      {"sample_period",
       Keyword(IDENT_ID(format.sample_period), Bound::kAboveZero)},
      {"torque_cutoff",
       Keyword(IDENT_ID(estimation.preparation.torque_cutoff_hz),
               Bound::kAtLeastZero)},
      {"resample_rate",
       Keyword(IDENT_ID(estimation.preparation.resampling.rate_hz),
               Bound::kAboveZero)},
      {"max_gap",
       Keyword(IDENT_ID(estimation.preparation.resampling.max_gap_steps))},
      {"log_format", Keyword(IDENT_ID(log_format))},
      {"torque_constants", Keyword(IDENT_ID(format.torque_constants))},
      {"time_column", Keyword(IDENT_ID(format.time_column))},
      {"position_columns", Keyword(IDENT_ID(format.position_pattern))},
      {"torque_columns", Keyword(IDENT_ID(format.torque_pattern))},
      {"torque_file", Keyword(IDENT_ID(format.torque_path))},
      {"degrees", Keyword(IDENT_ID(format.degrees))},
      {"motor_side", Keyword(IDENT_ID(format.motor_side))},
      {"position_offsets", Keyword(IDENT_ID(format.position_offsets))},
      {"physically_consistent",
       Keyword(IDENT_ID(estimation.physically_consistent))},
      {"prior_weight", Keyword(IDENT_ID(estimation.consistent.prior_weight),
                               Bound::kAtLeastZero)},
      {"bootstrap", Keyword(IDENT_ID(estimation.consistent.bootstrap),
                            Bound::kAtLeastZero)},
      {"bootstrap_block",
       Keyword(IDENT_ID(estimation.consistent.bootstrap_block),
               Bound::kAboveZero)},
      {"export_model", Keyword(IDENT_ID(export_model))},
      {"friction", Word(IDENT_ID(friction), {"linear", "stribeck", "sigmoid"})},
      {"export_urdf", Keyword(IDENT_ID(export_urdf))},
      {"robust_scale", Keyword(IDENT_ID(robust_scale))},
      {"ignore_unknown_columns",
       Keyword(IDENT_ID(format.ignore_unknown_columns))},
      {"payload", Keyword(IDENT_ID(payload))},
      {"unloaded", Keyword(IDENT_ID(unloaded))},
      {"known_payload_mass", Keyword(IDENT_ID(known_payload_mass))},
      {"known_payload_com", Keyword(IDENT_ID(known_payload_com))},
      {"export_payload", Keyword(IDENT_ID(export_payload))},
      {"current_columns", Keyword(IDENT_ID(format.current_pattern))},
  };
  return keywords;
}

const KeywordTable<ExciteTaskOptions>& ExciteKeywords() {
  static const KeywordTable<ExciteTaskOptions> keywords = {
      {"output", Keyword(IDENT_EX(output))},
      {"evaluate", Keyword(IDENT_EX(evaluate))},
      {"harmonics", Keyword(IDENT_EX(harmonics))},
      {"period", Keyword(IDENT_EX(period))},
      {"rate", Keyword(IDENT_EX(rate))},
      {"start", Keyword(IDENT_EX(start))},
      {"home", Keyword(IDENT_EX(home))},
      {"seed", Keyword(IDENT_EX(seed))},
      {"random", Keyword(IDENT_EX(random))},
      {"criterion", Word(IDENT_EX(criterion), {"cond", "logdet"})},
      {"grid", Keyword(IDENT_EX(design.grid))},
      {"restarts", Keyword(IDENT_EX(design.restarts))},
      {"iterations", Keyword(IDENT_EX(design.max_iterations))},
      {"floor", Keyword(IDENT_EX(floor))},
      {"box", Keyword(IDENT_EX(box))},
      {"workspace_from_link", Keyword(IDENT_EX(design.workspace.first_link))},
      {"clearance", Keyword(IDENT_EX(design.workspace_clearance))},
      {"self_collision", Keyword(IDENT_EX(self_collision))},
      {"link_distance", Keyword(IDENT_EX(link_distance))},
      {"torque_margin", Keyword(IDENT_EX(design.torque_margin))},
      {"html", Keyword(IDENT_EX(html))},
      {"ignore_torque_limits", Keyword(IDENT_EX(ignore_torque_limits))},
  };
  return keywords;
}

const KeywordTable<SimulateTaskOptions>& SimulateKeywords() {
  static const KeywordTable<SimulateTaskOptions> keywords = {
      {"output", Keyword(IDENT_SIM(output))},
      {"closed_loop", Keyword(IDENT_SIM(simulation.closed_loop))},
      {"kp", Keyword(IDENT_SIM(kp))},
      {"kd", Keyword(IDENT_SIM(kd))},
      {"substeps", Keyword(IDENT_SIM(simulation.substeps))},
      {"nominal", Keyword(IDENT_SIM(nominal))},
      {"log_every", Keyword(IDENT_SIM(simulation.log_every))},
      {"q_noise", Keyword(IDENT_SIM(q_noise))},
      {"tau_noise", Keyword(IDENT_SIM(tau_noise))},
      {"encoder_counts", Keyword(IDENT_SIM(encoder_counts))},
      {"outliers", Keyword(IDENT_SIM(noise.outlier_fraction))},
      {"outlier_size", Keyword(IDENT_SIM(noise.outlier_size))},
      {"positions_only", Keyword(IDENT_SIM(simulation.positions_only))},
      {"time_jitter",
       Keyword(IDENT_SIM(simulation.clock.jitter), Bound::kAtLeastZero)},
      {"time_gaps", Keyword(IDENT_SIM(time_gaps))},
      {"seed", Keyword(IDENT_SIM(simulation.seed))},
      {"payload", Keyword(IDENT_SIM(payload))},
      {"torque_constants", Keyword(IDENT_SIM(torque_constants))},
  };
  return keywords;
}

const KeywordTable<InspectTaskOptions>& InspectKeywords() {
  static const KeywordTable<InspectTaskOptions> keywords = {
      {"q", Keyword(IDENT_INS(q))},
      {"qd", Keyword(IDENT_INS(qd))},
      {"qdd", Keyword(IDENT_INS(qdd))},
      {"base", Keyword(IDENT_INS(base))},
      {"seed", Keyword(IDENT_INS(seed))},
      {"root", Keyword(IDENT_INS(root))},
      {"tip", Keyword(IDENT_INS(tip))},
  };
  return keywords;
}

#undef IDENT_INS
#undef IDENT_SIM
#undef IDENT_EX
#undef IDENT_ID
#undef IDENT_FIELD

// identify on a model (a Model, or a model file's path) and logs (files,
// dicts of arrays, or a list of either), with identify's keywords.
py::object IdentifyPy(const py::object& model, const py::object& logs,
                      const py::kwargs& keywords) {
  IdentifyTaskOptions options;
  std::optional<RobotModel> loaded;
  if (py::isinstance<RobotModel>(model)) {
    loaded = model.cast<RobotModel>();
  } else {
    options.model = py::str(model).cast<std::string>();
  }
  auto add = [&](const py::handle& item) {
    if (py::isinstance<py::dict>(item)) {
      IDENT_THROW_UNLESS(loaded.has_value(),
                         "logs: arrays need a loaded model (ident.load_model)");
      options.array_logs[static_cast<int>(options.logs.size())] =
          LogFromArrays(*loaded, item.cast<py::dict>());
      options.logs.push_back("<arrays>");
    } else {
      options.logs.push_back(py::str(item).cast<std::string>());
    }
  };
  if (py::isinstance<py::list>(logs) || py::isinstance<py::tuple>(logs)) {
    for (const py::handle item : logs) add(item);
  } else {
    add(logs);
  }
  ApplyKeywords(IdentifyKeywords(), keywords, "identify", &options);
  const std::string problem = UsageProblem(options);
  IDENT_THROW_UNLESS(problem.empty(), problem);
  IdentifyTaskResult result;
  {
    py::gil_scoped_release release;
    result = loaded ? RunIdentifyTask(std::move(options), *loaded)
                    : RunIdentifyTask(std::move(options));
  }
  return ToPython(result.report);
}

// excite on a model (a Model, or a model file's path), with excite's
// keywords: its JSON (coefficients, margins, quality; for evaluate= the
// quality) and, for a design, the samples t, q, qd, qdd.
py::object ExcitePy(const py::object& model, const py::kwargs& keywords) {
  ExciteTaskOptions options;
  std::optional<RobotModel> loaded;
  if (py::isinstance<RobotModel>(model)) {
    loaded = model.cast<RobotModel>();
  } else {
    options.model = py::str(model).cast<std::string>();
  }
  ApplyKeywords(ExciteKeywords(), keywords, "excite", &options);
  ExciteTaskResult result;
  {
    py::gil_scoped_release release;
    result = loaded ? RunExciteTask(options, *loaded)
                    : RunExciteTask(options);
  }
  py::dict out = ToPython(result.json);
  if (options.evaluate.empty()) {
    out["t"] = result.samples.t;
    out["q"] = result.samples.q;
    out["qd"] = result.samples.qd;
    out["qdd"] = result.samples.qdd;
  }
  return out;
}

// simulate on a model file and a trajectory file, with simulate's
// keywords: the log as arrays (tau, or i for currents) and the sidecar.
py::object SimulatePy(const std::string& model, const std::string& trajectory,
                      const py::kwargs& keywords) {
  SimulateTaskOptions options;
  options.model = model;
  options.trajectory = trajectory;
  ApplyKeywords(SimulateKeywords(), keywords, "simulate", &options);
  const std::string problem = UsageProblem(options);
  IDENT_THROW_UNLESS(problem.empty(), problem);
  const bool currents = !options.torque_constants.empty();
  SimulateTaskResult result;
  {
    py::gil_scoped_release release;
    result = RunSimulateTask(std::move(options));
  }
  py::dict out;
  out["t"] = result.log.t;
  out["q"] = result.log.q;
  if (result.log.has_velocity) out["qd"] = result.log.qd;
  if (result.log.has_acceleration) out["qdd"] = result.log.qdd;
  out[currents ? "i" : "tau"] = result.log.tau;
  out["sidecar"] = ToPython(result.sidecar);
  return out;
}

// `excite --evaluate` on arrays of states (rows).
py::object EvaluateTrajectoryPy(const RobotModel& model,
                                const py::array_t<double>& q,
                                const py::array_t<double>& qd,
                                const py::array_t<double>& qdd) {
  const States3 s = ReadStates(model, q, qd, qdd, "qdd");
  JointLog log;
  log.t = Eigen::VectorXd::LinSpaced(s.a.rows(), 0.0, s.a.rows() - 1.0);
  log.q = s.a;
  log.qd = s.b;
  log.qdd = s.c;
  log.has_velocity = log.has_acceleration = true;
  const BaseParameters base = ComputeBaseParameters(model);
  const TrajectoryQuality quality = EvaluateTrajectory(model, base, log);
  RefuseUndetermined("trajectory", base, quality);
  return ToPython(QualityJson(quality));
}

}  // namespace
}  // namespace ident

PYBIND11_MODULE(ident, m) {
  using ident::RobotModel;
  m.doc() = "Dynamic identification of serial robot arms (the ident toolkit)";
  py::register_exception<ident::InputError>(m, "InputError",
                                            PyExc_ValueError);
  py::class_<RobotModel>(m, "Model")
      .def_property_readonly("name", &RobotModel::name)
      .def_property_readonly("num_joints", &RobotModel::num_joints)
      .def_property_readonly("num_parameters", &RobotModel::num_parameters)
      .def_property_readonly("parameter_names", &RobotModel::ParameterNames)
      .def_property_readonly(
          "parameters",
          [](const RobotModel& model) -> std::optional<Eigen::VectorXd> {
            if (!model.parameters()) return std::nullopt;
            return model.ToVector(*model.parameters());
          },
          "The nominal parameter vector (regressor column order), or None")
      .def("regressor", &ident::RegressorOf, py::arg("q"), py::arg("qd"),
           py::arg("qdd"), py::arg("out") = py::none(),
           "Y (n x P) at one state, or the observation matrix (N n x P) of "
           "N states given as rows; out: a Fortran-ordered array to fill")
      .def("inverse_dynamics", &ident::InverseDynamicsOf, py::arg("q"),
           py::arg("qd"), py::arg("qdd"), py::arg("theta") = py::none(),
           "tau at one state (vector) or N states (rows); theta defaults to "
           "the model's parameters")
      .def("forward_dynamics", &ident::ForwardDynamicsOf, py::arg("q"),
           py::arg("qd"), py::arg("tau"), py::arg("theta") = py::none(),
           "qdd at one state or N states")
      .def("base_parameters", &ident::BaseParametersOf,
           "rank, names, independent columns, combinations and K "
           "(beta = K theta)");
  m.def(
      "load_model",
      [](const std::string& path, const std::string& root,
         const std::string& tip) {
        ident::ModelLoadOptions options;
        options.root_link = root;
        options.tip_link = tip;
        return ident::LoadRobotModel(path, options);
      },
      py::arg("path"), py::arg("root") = "", py::arg("tip") = "",
      "Loads a model YAML or a URDF (root and tip links: its chain's ends)");
  m.def("excite", &ident::ExcitePy, py::arg("model"),
        ("Runs excite on a model (a Model or a model file): the same task, "
         "options and defaults as the CLI (keywords: its names, '_' for "
         "'-'; output=TRAJ.csv also writes the files). Returns excite's "
         "JSON with the samples t, q, qd, qdd, or for evaluate=TRAJ the "
         "quality. Keywords: " +
         ident::KeywordList(ident::ExciteKeywords()))
            .c_str());
  m.def("design_excitation", &ident::ExcitePy, py::arg("model"),
        "excite's design (the same as excite(model, ...))");
  m.def("excite_keywords", [] { return ident::KeywordNames(ident::ExciteKeywords()); },
        "The keywords of excite: the CLI's options in snake_case");
  m.def("simulate", &ident::SimulatePy, py::arg("model"),
        py::arg("trajectory"),
        ("Runs simulate on a model file with its true parameters and a "
         "trajectory CSV: the same task, options and defaults as the CLI "
         "(keywords: its names, '_' for '-'; output=LOG.csv also writes the "
         "log and its sidecar). Returns the log as arrays t, q, [qd, qdd,] "
         "tau (or i with torque_constants) and the sidecar. Keywords: " +
         ident::KeywordList(ident::SimulateKeywords()))
            .c_str());
  m.def("simulate_keywords",
        [] { return ident::KeywordNames(ident::SimulateKeywords()); },
        "The keywords of simulate: the CLI's options in snake_case");
  m.def(
      "inspect",
      [](const std::string& model, const py::kwargs& keywords) {
        ident::InspectTaskOptions options;
        options.model = model;
        ident::ApplyKeywords(ident::InspectKeywords(), keywords, "inspect",
                             &options);
        return ident::ToPython(ident::RunInspectTask(options).json);
      },
      py::arg("model"),
      ("Runs robot on a model file: the JSON of robot --json (kinematics "
       "and dynamics at q, qd, qdd, or with base=True the base "
       "parameters). Keywords: " +
       ident::KeywordList(ident::InspectKeywords()))
          .c_str());
  m.def("inspect_keywords",
        [] { return ident::KeywordNames(ident::InspectKeywords()); },
        "The keywords of inspect: robot's options in snake_case");
  m.def("evaluate_trajectory", &ident::EvaluateTrajectoryPy, py::arg("model"),
        py::arg("q"), py::arg("qd"), py::arg("qdd"),
        "Condition number, log det and limit margins of states (rows), as "
        "excite --evaluate; raises InputError if they leave base parameters "
        "undetermined");
  m.def("identify", &ident::IdentifyPy, py::arg("model"), py::arg("logs"),
        ("Runs identify on a model (a Model or a model file) and logs (a log "
         "file, a dict of arrays t, q, [qd, qdd,] tau, or a list of either): "
         "the same task, options and defaults as the CLI (keywords: the "
         "CLI's names, '_' for '-'; output=DIR also writes the report "
         "folder). Returns the report of identify --json. Keywords: " +
         ident::KeywordList(ident::IdentifyKeywords()))
            .c_str());
  m.def("identify_keywords",
        [] { return ident::KeywordNames(ident::IdentifyKeywords()); },
        "The keywords of identify: the CLI's options in snake_case");
}
