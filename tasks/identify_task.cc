#include "tasks/identify_task.h"

#include <filesystem>
#include <optional>
#include <utility>

#include "ident/logs/log_reader.h"
#include "ident/logs/ros2_bag.h"
#include "ident/support/internal/atomic_file.h"
#include "reports/identification_report.h"
#include "reports/payload_report.h"
#include "ident/estimation/consistent_fit.h"
#include "ident/model/mjcf_writer.h"
#include "reports/model_export.h"
#include "tasks/internal/identify_setup.h"

namespace fs = std::filesystem;

namespace ident {
namespace {

bool IsRobust(const std::string& method) {
  return method == "huber" || method == "cauchy" || method == "tukey";
}

bool IsClosedLoop(const std::string& method) {
  return method == "tls" || method == "iv" || method == "didim";
}

// The first reason of a list, or "".
std::string FirstOf(
    std::initializer_list<std::pair<bool, std::string>> refusals) {
  for (const auto& [refused, why] : refusals) {
    if (refused) return why;
  }
  return "";
}

// The robot's base parameters from the logs: streamed where nothing needs
// the whole log at once (filtering, derivation, decimation, margins), so
// that memory stays bounded.
IdentifyTaskResult RunRobotIdentify(const IdentifyTaskOptions& options,
                                    const internal::IdentifySetup& setup,
                                    const TaskProgress& progress) {
  const RobotModel& model = setup.model;
  const LogFormat& format = options.format;
  const std::string& log_path = options.logs.front();
  const std::string& out_dir = options.output;
  IdentificationOptions estimation = options.estimation;
  const std::string& method = options.method;
  estimation.method = method == "wls" ? EstimationMethod::kWls
                                      : EstimationMethod::kOls;
  estimation.loss = method == "huber"    ? RobustLoss::kHuber
                    : method == "cauchy" ? RobustLoss::kCauchy
                    : method == "tukey"  ? RobustLoss::kTukey
                                         : RobustLoss::kNone;
  estimation.log_names = options.logs;
  estimation.std_source = options.std_source == "white" ? StdSource::kWhite
                          : options.std_source == "correlated"
                              ? StdSource::kCorrelated
                              : StdSource::kAuto;
  estimation.robust_scale = Eigen::Map<const Eigen::VectorXd>(
      options.robust_scale.data(), options.robust_scale.size());
  const std::string& export_model = options.export_model;
  const std::string& export_urdf = options.export_urdf;
  const std::string& export_mjcf = options.export_mjcf;
  const bool exports =
      !export_model.empty() || !export_urdf.empty() || !export_mjcf.empty();
  if (exports) estimation.physically_consistent = true;
  estimation.friction = options.friction == "stribeck"
                            ? FrictionModel::kStribeck
                        : options.friction == "sigmoid"
                            ? FrictionModel::kSigmoid
                            : FrictionModel::kLinear;
  std::vector<std::string> inputs = options.logs;
  for (const std::string& in : {setup.model_path,
                                options.validate,
                                format.torque_path,
                                options.log_format}) {
    inputs.push_back(in);
  }
  // Refused before the fit, not after it.
  internal::CheckOutputs(out_dir, {export_model, export_urdf, export_mjcf},
                         inputs);
  for (const std::string& out : {export_model, export_urdf, export_mjcf}) {
    if (!out.empty()) CheckOutputPath(out);
  }
  const std::pair<const std::string*, const char*> named[] = {
      {&export_model, "--export-model"},
      {&export_urdf, "--export-urdf"},
      {&export_mjcf, "--export-mjcf"}};
  for (int a = 0; a < 3; ++a) {
    for (int b = a + 1; b < 3; ++b) {
      IDENT_THROW_UNLESS(named[a].first->empty() ||
                             *named[a].first != *named[b].first,
                         *named[a].first, ": expected different paths for ",
                         named[a].second, " and ", named[b].second,
                         ", got the same");
    }
  }
  if (!export_mjcf.empty()) CheckMjcfExport(model);
  const bool stream =
      CanStream(estimation) && !options.Given("--max-gap") &&
      options.array_logs.empty() && [&] {
        for (const std::string& path : options.logs) {
          if (IsRos2Bag(path)) return false;  // read whole, then prepared
          const LogReader header(path, model, format);
          if (!header.has_velocity() || !header.has_acceleration()) {
            return false;
          }
        }
        return true;
      }();
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  IdentificationResult result;
  if (stream) {
    Eigen::Index reported = 0;
    result = IdentifyStreaming(
        model, options.logs, format, estimation, [&](Eigen::Index samples) {
          if (samples - reported >= 200000) {
            say(std::to_string(samples) + " samples read");
            reported = samples;
          }
        });
  } else {
    // Progress only where it takes a while (large files): a bad small
    // input gets its one error line alone.
    std::vector<JointLog> logs;
    Eigen::Index samples = 0;
    bool large = false;
    for (int i = 0; i < static_cast<int>(options.logs.size()); ++i) {
      const std::string& path = options.logs[i];
      if (const auto given = options.array_logs.find(i);
          given != options.array_logs.end()) {
        logs.push_back(given->second);
      } else {
        std::error_code error;
        const bool big = fs::is_regular_file(path, error) &&
                         fs::file_size(path) > (32u << 20);
        if (big) say("reading " + path);
        large |= big;
        logs.push_back(ReadJointLog(path, model, format));
      }
      samples += logs.back().num_samples();
    }
    if (large) {
      say(std::to_string(samples) + " samples, preparing and estimating");
    }
    // Moved: the logs are prepared in place, not copied.
    result = Identify(model, std::move(logs), estimation);
  }
  if (result.termination_type == TerminationType::kRankDeficient) {
    throw InputError(log_path + ": " + UndeterminedMessage(result));
  }
  IDENT_THROW_UNLESS(result.termination_type == TerminationType::kConverged,
                     log_path,
                     ": the estimate is not usable: ",
                     result.message);
  std::optional<ValidationResult> validation;
  if (!options.validate.empty()) {
    validation = Validate(model,
                          result,
                          ReadJointLog(options.validate, model, format),
                          estimation.preparation);
  }
  IdentifyTaskResult out;
  out.output = out_dir;
  out.report = IdentificationReport(
      model, options.logs, result, validation, estimation.preparation);
  std::string exported, exported_urdf, exported_mjcf;
  if (exports) {
    IDENT_THROW_UNLESS(
        result.consistent && result.consistent->converged &&
            result.consistent->all_links_valid,
        "--export-model/--export-urdf/--export-mjcf: the physically "
        "consistent fit did not converge (",
        result.consistent ? result.consistent->message : "",
        "); nothing written");
    if (!export_model.empty()) {
      exported = ModelYamlWithParameters(setup.model_path,
                                         result.consistent->parameters);
    }
    // The model file keeps the inertials of bodies merged into a link (an
    // MJCF's welded bodies, held branches): the same estimate, within a
    // thousandth of each base parameter's std, with links that are those
    // bodies plus a body of their own.
    std::optional<DynamicParameters> split;
    if (!export_urdf.empty() || !export_mjcf.empty()) {
      split = EquivalentAboveKnownParts(model, result.base,
                                        result.consistent->parameters,
                                        model.kept_in_file(),
                                        1e-3 * result.beta_std);
      IDENT_THROW_UNLESS(split, !export_mjcf.empty() ? export_mjcf : export_urdf,
                         ": expected the estimate to hold the inertials the "
                         "model file keeps for the bodies merged into its "
                         "links (held branches, an MJCF's welded bodies), got "
                         "links lighter than them; nothing written");
    }
    if (!export_urdf.empty()) {
      DynamicParameters own = *split;
      own.links -= model.kept_in_file();  // the held branches keep theirs
      exported_urdf =
          UrdfWithParameters(model, own, model.drive());
    }
    if (!export_mjcf.empty()) exported_mjcf = MjcfWithParameters(model, *split);
  }
  // The report folder and the exports are committed as one unit.
  std::optional<AtomicFileWriter> model_file, urdf_file, mjcf_file;
  std::vector<AtomicFileWriter*> files;
  if (!export_model.empty()) {
    model_file.emplace(export_model);
    model_file->stream() << exported;
    files.push_back(&*model_file);
  }
  if (!export_urdf.empty()) {
    urdf_file.emplace(export_urdf);
    urdf_file->stream() << exported_urdf;
    files.push_back(&*urdf_file);
  }
  if (!export_mjcf.empty()) {
    mjcf_file.emplace(export_mjcf);
    mjcf_file->stream() << exported_mjcf;
    files.push_back(&*mjcf_file);
  }
  internal::CommitReport(
      out_dir, out.report, IdentificationHtml(out.report), files);
  out.summary = IdentificationSummary(out.report);
  return out;
}

}  // namespace

std::string UsageProblem(const IdentifyTaskOptions& o) {
  const std::string& method = o.method;
  const bool consistent = o.Given("--physically-consistent") ||
                          o.Given("--export-model") ||
                          o.Given("--export-urdf") || o.Given("--export-mjcf");
  const bool robust = IsRobust(method);
  std::string why = FirstOf({
      {o.Given("--order") && !o.Given("--cutoff") &&
           !o.Given("--torque-cutoff") && !o.Given("--decimate"),
       "--order: has no effect without --cutoff, --torque-cutoff or "
       "--decimate"},
      {o.Given("--bootstrap") && !consistent,
       "--bootstrap: has no effect without --physically-consistent"},
      {o.Given("--bootstrap") && o.estimation.consistent.bootstrap == 1,
       "--bootstrap: expected 0 or at least 2 refits, got 1"},
      {o.Given("--bootstrap-block") && !o.Given("--bootstrap"),
       "--bootstrap-block: has no effect without --bootstrap"},
      {o.Given("--prior-weight") && !consistent,
       "--prior-weight: has no effect without --physically-consistent"},
      {o.Given("--std") &&
           (robust || IsClosedLoop(method) || o.payload ||
            o.Given("--known-payload-mass")),
       "--std: has no effect but with --method ols or wls of the robot's "
       "parameters"},
      {o.Given("--robust-scale") && !robust,
       "--robust-scale: has no effect without --method huber, cauchy or "
       "tukey"},
      {o.Given("--sample-period") && o.Given("--time-column"),
       "--sample-period: expected either it or --time-column, got both"},
      {o.Given("--friction") && o.friction != "linear" &&
           o.Given("--decimate") && o.estimation.preparation.decimation > 1,
       "--friction: the curves are fitted on the samples as logged, "
       "expected no --decimate"},
  });
  if (!why.empty()) return why;
  const bool gains = o.Given("--known-payload-mass");
  const bool closed_loop = IsClosedLoop(method);
  const bool controller_given = o.Given("--reference") ||
                                o.Given("--nominal") || o.Given("--kp") ||
                                o.Given("--kd") || o.Given("--substeps");
  why = FirstOf({
      {controller_given && method != "iv" && method != "didim",
       "--reference, --nominal, --kp, --kd, --substeps: have no effect "
       "without --method iv or didim"},
      {(method == "iv" || method == "didim") && !o.Given("--reference"),
       "--method " + method +
           ": expected --reference TRAJ.csv (the trajectory the controller "
           "tracked)"},
      {closed_loop && o.logs.size() != 1,
       "--method " + method + ": expected one log, got " +
           std::to_string(o.logs.size())},
      {closed_loop &&
           (consistent || o.Given("--friction") || o.payload || gains),
       "--method " + method +
           ": expected none of --physically-consistent, --export-model, "
           "--export-urdf, --export-mjcf, --friction, --payload, "
           "--known-payload-mass"},
  });
  if (!why.empty() || closed_loop) return why;
  if (o.payload || gains) {
    const std::string mode = o.payload ? "--payload" : "--known-payload-mass";
    why = FirstOf({
        {o.payload && gains,
         "--known-payload-mass: identifies the gains with the payload; "
         "expected it without --payload"},
        {o.logs.size() != 1,
         mode + ": expected one log, got " + std::to_string(o.logs.size())},
        {gains && o.unloaded.empty(),
         "--known-payload-mass: expected --unloaded LOG too (the same "
         "robot without the payload)"},
        {robust || o.Given("--friction") || o.Given("--validate") ||
             o.Given("--bootstrap") || o.Given("--prior-weight") ||
             o.Given("--export-model") || o.Given("--export-urdf") ||
             o.Given("--export-mjcf"),
         mode +
             ": expected --method ols or wls and none of --friction, "
             "--validate, --bootstrap, --prior-weight, --export-model, "
             "--export-urdf, --export-mjcf"},
        {gains && o.Given("--physically-consistent"),
         "--physically-consistent: has no effect with --known-payload-mass"},
    });
  } else {
    why = FirstOf({
        {o.Given("--unloaded"),
         "--unloaded: has no effect without --payload or "
         "--known-payload-mass"},
        {o.Given("--export-payload"),
         "--export-payload: has no effect without --payload"},
    });
  }
  if (!why.empty()) return why;
  return FirstOf({
      {o.Given("--known-payload-com") && !gains,
       "--known-payload-com: has no effect without --known-payload-mass"},
      {gains && o.Given("--export-payload"),
       "--export-payload: has no effect with --known-payload-mass"},
  });
}

namespace {

IdentifyTaskResult Run(IdentifyTaskOptions options,
                       const RobotModel* model,
                       const TaskProgress& progress) {
  IDENT_THROW_UNLESS(!options.logs.empty(), "logs: expected a log, got none");
  const bool robot = !IsClosedLoop(options.method) && !options.payload &&
                     !options.Given("--known-payload-mass");
  IDENT_THROW_UNLESS(robot || options.array_logs.empty(),
                     "logs: expected log files for --payload, "
                     "--known-payload-mass and --method tls, iv or didim, "
                     "got arrays");
  const internal::IdentifySetup setup =
      internal::SetUpIdentify(&options, model);
  if (IsClosedLoop(options.method)) {
    return internal::RunClosedLoopIdentify(options, setup);
  }
  if (options.payload || options.Given("--known-payload-mass")) {
    return internal::RunPayloadIdentify(options, setup);
  }
  return RunRobotIdentify(options, setup, progress);
}

}  // namespace

IdentifyTaskResult RunIdentifyTask(IdentifyTaskOptions options,
                                   const TaskProgress& progress) {
  return Run(std::move(options), nullptr, progress);
}

IdentifyTaskResult RunIdentifyTask(IdentifyTaskOptions options,
                                   const RobotModel& model,
                                   const TaskProgress& progress) {
  return Run(std::move(options), &model, progress);
}

void WriteReportPage(const nlohmann::json& report, const std::string& path) {
  IDENT_THROW_UNLESS(report.is_object() && report.contains("model"),
                     path, ": expected a report as identify returns it (with "
                     "its model, samples and estimate), got ",
                     report.is_object() ? "an object without 'model'"
                                        : report.type_name());
  const std::string task = report.value("task", "");
  std::string html;
  try {
    html = task == "payload" || task == "drive_gains" ? PayloadHtml(report)
                                                      : IdentificationHtml(report);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": expected a report as identify returns it, got "
                     "one the page cannot be made of (" + e.what() + ")");
  }
  AtomicFileWriter file(path);
  file.stream() << html;
  file.Commit();
}

}  // namespace ident
