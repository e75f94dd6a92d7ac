// The Python module `ident`: models, regressor, dynamics and base
// parameters on numpy arrays (one state, or many as rows), and the tasks
// of the four executables (identify, excite, simulate, robot) with their
// options as keywords (python/task_keywords.h). InputError becomes
// ident.InputError (a ValueError) with the same one-line message.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <unistd.h>

#include <string>
#include <utility>
#include <vector>

#include "ident/dynamics/dynamics.h"
#include "ident/dynamics/regressor.h"
#include "ident/estimation/base_parameters.h"
#include "ident/logs/log_reader.h"
#include "ident/model/model_file.h"
#include "ident/support/error.h"
#include "python/task_keywords.h"
#include "tasks/model_choice.h"
#include "tasks/excitation_run.h"
#include "tasks/excite_task.h"
#include "tasks/identify_task.h"
#include "tasks/inspect_task.h"
#include "tasks/simulate_task.h"

namespace py = pybind11;

namespace ident {
namespace {

using python::ApplyKeywords;
using python::ExciteKeywords;
using python::IdentifyKeywords;
using python::InspectKeywords;
using python::SimulateKeywords;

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

// Refuses, before anything is copied or allocated, a call whose arrays
// would not fit in the machine's memory (a bare MemoryError after many GB
// of copies otherwise).
void RequireMemory(double bytes, const char* what) {
  const double physical = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) *
                          static_cast<double>(::sysconf(_SC_PAGE_SIZE));
  IDENT_THROW_UNLESS(!(physical > 0) || bytes <= 0.8 * physical, what,
                     ": expected arrays that fit in memory (", physical / 1e9,
                     " GB here), got ", bytes / 1e9,
                     " GB; give fewer states at a time");
}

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
  {
    // The states copied (three arrays) and, without `out`, the matrix.
    const double states = q.ndim() == 2 ? static_cast<double>(q.shape(0)) : 1.0;
    const int n = model.num_joints();
    RequireMemory(8.0 * states * n *
                      (3.0 + (out.is_none() ? model.num_parameters() : 0.0)),
                  "regressor");
  }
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

// A report given back from Python (as identify returned it), as JSON.
nlohmann::json FromPython(const py::object& report) {
  return nlohmann::json::parse(
      py::module_::import("json").attr("dumps")(report).cast<std::string>());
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


// A task's model argument: a Model (returned) or a model file's path
// (stored in `path`).
std::optional<RobotModel> ModelArgument(const py::object& model,
                                        std::string* path) {
  if (py::isinstance<RobotModel>(model)) return model.cast<RobotModel>();
  *path = py::str(model).cast<std::string>();
  return std::nullopt;
}

// identify on a model (a Model, or a model file's path) and logs (files,
// dicts of arrays, or a list of either), with identify's keywords.
py::object IdentifyPy(const py::object& model, const py::object& logs,
                      const py::kwargs& keywords) {
  IdentifyTaskOptions options;
  const std::optional<RobotModel> loaded = ModelArgument(model, &options.model);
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
  const std::optional<RobotModel> loaded = ModelArgument(model, &options.model);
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
         const std::string& tip, const std::vector<std::string>& hold,
         const std::vector<std::string>& package_path,
         const std::string& joints) {
        ident::ModelChoice choice;
        choice.root = root;
        choice.tip = tip;
        choice.joints = joints;
        choice.hold = hold;
        choice.package_path = package_path;
        return ident::LoadRobotModel(path, ident::LoadOptions(choice));
      },
      py::arg("path"), py::arg("root") = "", py::arg("tip") = "",
      py::arg("hold") = std::vector<std::string>{},
      py::arg("package_path") = std::vector<std::string>{},
      py::arg("joints") = "",
      "Loads a model YAML or a URDF (root and tip links: its chain's ends; "
      "joints: a tree's joints by name or pattern, 'left_*,head_pan'; "
      "hold: 'joint=value' for joints off the model; package_path: folders "
      "for package:// names)");
  m.def("excite", &ident::ExcitePy, py::arg("model"),
        ("Runs excite on a model (a Model or a model file): the same task, "
         "options and defaults as the CLI (keywords: its names, '_' for "
         "'-'; output=TRAJ.csv also writes the files). Returns excite's "
         "JSON with the samples t, q, qd, qdd, or for evaluate=TRAJ the "
         "quality. Keywords: " +
         ident::python::KeywordList(ident::python::ExciteKeywords()))
            .c_str());
  m.def("design_excitation", &ident::ExcitePy, py::arg("model"),
        "excite's design (the same as excite(model, ...))");
  m.def("excite_keywords", [] { return ident::python::KeywordNames(ident::python::ExciteKeywords()); },
        "The keywords of excite: the CLI's options in snake_case");
  m.def("simulate", &ident::SimulatePy, py::arg("model"),
        py::arg("trajectory"),
        ("Runs simulate on a model file with its true parameters and a "
         "trajectory CSV: the same task, options and defaults as the CLI "
         "(keywords: its names, '_' for '-'; output=LOG.csv also writes the "
         "log and its sidecar). Returns the log as arrays t, q, [qd, qdd,] "
         "tau (or i with torque_constants) and the sidecar. Keywords: " +
         ident::python::KeywordList(ident::python::SimulateKeywords()))
            .c_str());
  m.def("simulate_keywords",
        [] { return ident::python::KeywordNames(ident::python::SimulateKeywords()); },
        "The keywords of simulate: the CLI's options in snake_case");
  m.def(
      "inspect",
      [](const std::string& model, const py::kwargs& keywords) {
        ident::InspectTaskOptions options;
        options.model = model;
        ident::python::ApplyKeywords(ident::python::InspectKeywords(), keywords, "inspect",
                             &options);
        return ident::ToPython(ident::RunInspectTask(options).json);
      },
      py::arg("model"),
      ("Runs robot on a model file: the JSON of robot --json (kinematics "
       "and dynamics at q, qd, qdd, or with base=True the base "
       "parameters). Keywords: " +
       ident::python::KeywordList(ident::python::InspectKeywords()))
          .c_str());
  m.def("inspect_keywords",
        [] { return ident::python::KeywordNames(ident::python::InspectKeywords()); },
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
         ident::python::KeywordList(ident::python::IdentifyKeywords()))
            .c_str());
  m.def("write_report",
        [](const py::object& report, const std::string& path) {
          ident::WriteReportPage(ident::FromPython(report), path);
        },
        py::arg("report"), py::arg("path"),
        "Writes the HTML page of a report identify returned (identification, "
        "payload or drive gains), as report.html in its output folder: "
        "self-contained, it opens offline");
  m.def("identify_keywords",
        [] { return ident::python::KeywordNames(ident::python::IdentifyKeywords()); },
        "The keywords of identify: the CLI's options in snake_case");
}
