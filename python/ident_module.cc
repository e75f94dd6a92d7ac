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
#include "reports/excitation_run.h"
#include "reports/identification_report.h"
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

// f(a_k, b_k, c_k) of every state k, as the rows of an N x n array (a
// vector for one state), computed without the GIL.
template <typename F>
py::object EachState(const States3& s, int n, const F& f) {
  RowMatrix result(s.a.rows(), n);
  {
    py::gil_scoped_release release;
    for (Eigen::Index k = 0; k < s.a.rows(); ++k) {
      result.row(k) = f(s.a.row(k).transpose(), s.b.row(k).transpose(),
                        s.c.row(k).transpose())
                          .transpose();
    }
  }
  if (s.one_state) return py::cast(Eigen::VectorXd(result.row(0).transpose()));
  return py::cast(std::move(result));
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

py::object InverseDynamicsOf(const RobotModel& model,
                             const py::array_t<double>& q,
                             const py::array_t<double>& qd,
                             const py::array_t<double>& qdd,
                             const std::optional<Eigen::VectorXd>& theta) {
  const DynamicParameters p = ParametersOrNominal(model, theta);
  return EachState(ReadStates(model, q, qd, qdd, "qdd"), model.num_joints(),
                   [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                       const Eigen::VectorXd& c) {
                     return InverseDynamics(model, p, a, b, c);
                   });
}

py::object ForwardDynamicsOf(const RobotModel& model,
                             const py::array_t<double>& q,
                             const py::array_t<double>& qd,
                             const py::array_t<double>& tau,
                             const std::optional<Eigen::VectorXd>& theta) {
  const DynamicParameters p = ParametersOrNominal(model, theta);
  return EachState(ReadStates(model, q, qd, tau, "tau"), model.num_joints(),
                   [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                       const Eigen::VectorXd& c) {
                     return ForwardDynamics(model, p, a, b, c);
                   });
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

// identify's options as keywords: the CLI's names in snake_case, stored
// into the task's struct (whose defaults are the CLI's), with the CLI's
// check of each value. tests/test_ident.py checks the names against
// `identify --help`.
using KeywordSetter = std::function<void(const std::string& name,
                                         const py::handle& value,
                                         IdentifyTaskOptions* options)>;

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

template <typename T>
KeywordSetter Keyword(T& (*field)(IdentifyTaskOptions&),
                      Bound bound = Bound::kNone) {
  return [field, bound](const std::string& name, const py::handle& value,
                        IdentifyTaskOptions* options) {
    T v;
    try {
      v = value.cast<T>();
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
KeywordSetter Word(std::string& (*field)(IdentifyTaskOptions&),
                   std::vector<std::string> words) {
  return [field, words](const std::string& name, const py::handle& value,
                        IdentifyTaskOptions* options) {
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

#define IDENT_FIELD(expr) \
  +[](IdentifyTaskOptions& o) -> auto& { return o.expr; }

const std::vector<std::pair<std::string, KeywordSetter>>& IdentifyKeywords() {
  static const std::vector<std::pair<std::string, KeywordSetter>> keywords = {
      {"output", Keyword(IDENT_FIELD(output))},
      {"method", Word(IDENT_FIELD(method), {"ols", "wls", "huber", "cauchy",
                                            "tukey", "tls", "iv", "didim"})},
      {"reference", Keyword(IDENT_FIELD(reference))},
      {"nominal", Keyword(IDENT_FIELD(nominal))},
      {"kp", Keyword(IDENT_FIELD(kp))},
      {"kd", Keyword(IDENT_FIELD(kd))},
      {"substeps", Keyword(IDENT_FIELD(substeps), Bound::kAboveZero)},
      {"validate", Keyword(IDENT_FIELD(validate))},
      {"cutoff", Keyword(IDENT_FIELD(estimation.preparation.cutoff_hz),
                         Bound::kAtLeastZero)},
      {"order", Keyword(IDENT_FIELD(estimation.preparation.order))},
      {"derive", Keyword(IDENT_FIELD(estimation.preparation.derive_rates))},
      {"savitzky_golay", Keyword(IDENT_FIELD(savitzky_golay))},
      {"decimate", Keyword(IDENT_FIELD(estimation.preparation.decimation),
                           Bound::kAboveZero)},
      {"margin", Keyword(IDENT_FIELD(estimation.preparation.margin),
                         Bound::kAtLeastZero)},
      {"min_speed", Keyword(IDENT_FIELD(estimation.preparation.min_speed),
                            Bound::kAtLeastZero)},
      {"sample_period",
       Keyword(IDENT_FIELD(format.sample_period), Bound::kAboveZero)},
      {"torque_cutoff",
       Keyword(IDENT_FIELD(estimation.preparation.torque_cutoff_hz),
               Bound::kAtLeastZero)},
      {"resample_rate",
       Keyword(IDENT_FIELD(estimation.preparation.resampling.rate_hz),
               Bound::kAboveZero)},
      {"max_gap",
       Keyword(IDENT_FIELD(estimation.preparation.resampling.max_gap_steps))},
      {"log_format", Keyword(IDENT_FIELD(log_format))},
      {"torque_constants", Keyword(IDENT_FIELD(format.torque_constants))},
      {"time_column", Keyword(IDENT_FIELD(format.time_column))},
      {"position_columns", Keyword(IDENT_FIELD(format.position_pattern))},
      {"torque_columns", Keyword(IDENT_FIELD(format.torque_pattern))},
      {"torque_file", Keyword(IDENT_FIELD(format.torque_path))},
      {"degrees", Keyword(IDENT_FIELD(format.degrees))},
      {"motor_side", Keyword(IDENT_FIELD(format.motor_side))},
      {"position_offsets", Keyword(IDENT_FIELD(format.position_offsets))},
      {"physically_consistent",
       Keyword(IDENT_FIELD(estimation.physically_consistent))},
      {"prior_weight", Keyword(IDENT_FIELD(estimation.consistent.prior_weight),
                               Bound::kAtLeastZero)},
      {"bootstrap", Keyword(IDENT_FIELD(estimation.consistent.bootstrap),
                            Bound::kAtLeastZero)},
      {"bootstrap_block",
       Keyword(IDENT_FIELD(estimation.consistent.bootstrap_block),
               Bound::kAboveZero)},
      {"export_model", Keyword(IDENT_FIELD(export_model))},
      {"friction",
       Word(IDENT_FIELD(friction), {"linear", "stribeck", "sigmoid"})},
      {"export_urdf", Keyword(IDENT_FIELD(export_urdf))},
      {"robust_scale", Keyword(IDENT_FIELD(robust_scale))},
      {"ignore_unknown_columns",
       Keyword(IDENT_FIELD(format.ignore_unknown_columns))},
      {"payload", Keyword(IDENT_FIELD(payload))},
      {"unloaded", Keyword(IDENT_FIELD(unloaded))},
      {"known_payload_mass", Keyword(IDENT_FIELD(known_payload_mass))},
      {"known_payload_com", Keyword(IDENT_FIELD(known_payload_com))},
      {"export_payload", Keyword(IDENT_FIELD(export_payload))},
      {"current_columns", Keyword(IDENT_FIELD(format.current_pattern))},
  };
  return keywords;
}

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
  for (const auto& [key, value] : keywords) {
    const std::string name = py::str(key).cast<std::string>();
    const auto& table = IdentifyKeywords();
    const auto it = std::find_if(table.begin(), table.end(),
                                 [&](const auto& k) { return k.first == name; });
    IDENT_THROW_UNLESS(it != table.end(), name,
                       ": expected a keyword of identify (ident.identify_"
                       "keywords()), got an unknown one");
    it->second(name, value, &options);
    // A flag set to False is a flag not given, as on the command line.
    if (py::isinstance<py::bool_>(value) && !value.cast<bool>()) continue;
    std::string cli = "--" + name;
    std::replace(cli.begin(), cli.end(), '_', '-');
    options.given.insert(cli);
  }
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

// `excite`'s design, checks and JSON, with the samples as arrays.
py::object DesignExcitationPy(const RobotModel& model,
                              const ExcitationRequest& request) {
  const BaseParameters base = ComputeBaseParameters(model);
  ExcitationRun run;
  {
    py::gil_scoped_release release;
    run = RunExcitation(model, base, request, model.name(), "trajectory");
  }
  py::dict result = ToPython(run.json);
  result["t"] = run.samples.t;
  result["q"] = run.samples.q;
  result["qd"] = run.samples.qd;
  result["qdd"] = run.samples.qdd;
  return result;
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
  const ident::ExcitationOptions design;
  m.def(
      "design_excitation",
      [](const RobotModel& model, double period, int harmonics, double rate,
         std::uint32_t seed, int restarts, int iterations, int grid,
         const std::string& criterion,
         const std::optional<Eigen::VectorXd>& start, bool random) {
        IDENT_THROW_UNLESS(criterion == "cond" || criterion == "logdet",
                           "criterion: expected cond or logdet, got ",
                           criterion);
        ident::ExcitationRequest request;
        request.design.period = period;
        request.design.harmonics = harmonics;
        request.design.seed = seed;
        request.design.restarts = restarts;
        request.design.max_iterations = iterations;
        request.design.grid = grid;
        request.design.criterion =
            criterion == "logdet" ? ident::ExcitationCriterion::kLogDet
                                  : ident::ExcitationCriterion::kConditionNumber;
        if (start) request.design.start = *start;
        request.rate = rate;
        request.random = random;
        return ident::DesignExcitationPy(model, request);
      },
      py::arg("model"), py::kw_only(), py::arg("period") = design.period,
      py::arg("harmonics") = design.harmonics, py::arg("rate") = 100.0,
      py::arg("seed") = design.seed, py::arg("restarts") = design.restarts,
      py::arg("iterations") = design.max_iterations,
      py::arg("grid") = design.grid, py::arg("criterion") = "cond",
      py::arg("start") = py::none(), py::arg("random") = false,
      "Designs an excitation trajectory as excite does (same options, same "
      "checks); returns excite's JSON with the samples t, q, qd, qdd");
  m.def("evaluate_trajectory", &ident::EvaluateTrajectoryPy, py::arg("model"),
        py::arg("q"), py::arg("qd"), py::arg("qdd"),
        "Condition number, log det and limit margins of states (rows), as "
        "excite --evaluate; raises InputError if they leave base parameters "
        "undetermined");
  std::string keyword_list;
  for (const auto& [name, setter] : ident::IdentifyKeywords()) {
    keyword_list += (keyword_list.empty() ? "" : ", ") + name;
  }
  m.def("identify", &ident::IdentifyPy, py::arg("model"), py::arg("logs"),
        ("Runs identify on a model (a Model or a model file) and logs (a log "
         "file, a dict of arrays t, q, [qd, qdd,] tau, or a list of either): "
         "the same task, options and defaults as the CLI (keywords: the "
         "CLI's names, '_' for '-'; output=DIR also writes the report "
         "folder). Returns the report of identify --json. Keywords: " +
         keyword_list)
            .c_str());
  m.def(
      "identify_keywords",
      [] {
        std::vector<std::string> names;
        for (const auto& [name, setter] : ident::IdentifyKeywords()) {
          names.push_back(name);
        }
        return names;
      },
      "The keywords of identify: the CLI's options in snake_case");
}
