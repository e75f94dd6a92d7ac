#pragma once

#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "tasks/model_choice.h"
#include <vector>

#include "ident/estimation/identification.h"
#include "ident/logs/log_format.h"
#include "ident/logs/log_reader.h"
#include "ident/model/robot_model.h"

namespace ident {

/// Everything `identify` is asked, one field per option of the CLI (its
/// name in snake_case, its default). The CLI binds its options to these
/// fields; another front end fills them the same way.
struct IdentifyTaskOptions {
  std::vector<std::string> logs;  // several: one estimate from all
  /// logs[i] given as arrays (the Python module), read from here instead
  /// of a file; only for the robot's base parameters.
  std::map<int, JointLog> array_logs;
  std::string model;   // YAML or URDF; "": model.yaml beside the log, or
                       // the model its simulation sidecar names
  ModelChoice chain;  // --root, --tip, --hold, --package-path
  std::string output;  // report folder; "": none written (the CLI's
                       // default is <log stem>_identification)
  std::string method = "wls";  // ols wls huber cauchy tukey tls iv didim
  std::string std_source = "auto";  // auto white correlated (--std)
  std::string validate;        // a second log whose torques are predicted
  /// Preparation (--cutoff, --order, --derive, --decimate, --margin,
  /// --min-speed, --torque-cutoff, --resample-rate, --max-gap), the
  /// consistent fit (--physically-consistent, --prior-weight, --bootstrap,
  /// --bootstrap-block); method, loss and friction are set from the
  /// strings here.
  IdentificationOptions estimation;
  std::string savitzky_golay;  // "WINDOW,DEGREE"
  std::string friction = "linear";  // linear, stribeck, sigmoid
  std::vector<double> robust_scale;  // one, or one per joint [N m]
  /// The log's columns (--sample-period, --time-column, the column
  /// patterns, --torque-file, --degrees, --motor-side, --position-offsets,
  /// --torque-constants, --ignore-unknown-columns).
  LogFormat format;
  std::string log_format;  // a preset or a log-format YAML
  std::string export_model, export_urdf, export_mjcf;
  // Closed loop (iv, didim): the controller.
  std::string reference, nominal;
  std::vector<double> kp, kd;
  int substeps = 0;
  // Payload and drive gains.
  bool payload = false;
  std::string unloaded;
  double known_payload_mass = 0.0;
  std::vector<double> known_payload_com;
  std::string export_payload;
  /// The options given explicitly, by their CLI names ("--order"): an
  /// option without effect where it was given is a usage error, and a log
  /// format's values yield to the ones given.
  std::set<std::string> given;

  bool Given(const std::string& name) const { return given.count(name) > 0; }
};

/// The reason the options cannot be run as given (an option without
/// effect, or options that exclude each other), as one line; "" when they
/// can. These are usage errors: the CLI exits 2 with the line.
std::string UsageProblem(const IdentifyTaskOptions& options);

/// What a run of identify gives.
struct IdentifyTaskResult {
  nlohmann::json report;  // what report.json holds
  std::string summary;    // the text identify prints, before the paths
  std::string output;     // the report folder written
};

/// Lines of progress on long logs.
using TaskProgress = std::function<void(const std::string&)>;

/// Runs identify: finds and loads the model, reads the logs, estimates
/// (robot, payload, drive gains or closed loop, as the options ask),
/// writes report.json, report.html and the exports as one commit, and
/// returns the report.
/// @pre UsageProblem(options) is "".
/// @throws InputError naming the file and what was wrong.
IdentifyTaskResult RunIdentifyTask(IdentifyTaskOptions options,
                                   const TaskProgress& progress = {});

/// The same for a model already loaded (options.model, or the model's
/// source file, then only names it and serves the exports).
IdentifyTaskResult RunIdentifyTask(IdentifyTaskOptions options,
                                   const RobotModel& model,
                                   const TaskProgress& progress = {});

/// Writes the HTML page of a report identify returned (identification,
/// payload or drive gains: report.html as the report folder holds it) to
/// `path`, atomically: for a notebook that keeps the report and wants its
/// page too.
/// @throws InputError when `report` is not such a report (naming the key
/// missing or of the wrong type) or the file cannot be written.
void WriteReportPage(const nlohmann::json& report, const std::string& path);

}  // namespace ident
