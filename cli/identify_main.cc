// identify: base parameters, their uncertainty and a report from a log.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <utility>
#include <nlohmann/json.hpp>

#include "cli/cli_common.h"
#include "ident/estimation/closed_loop_estimation.h"
#include "ident/model/model_file.h"
#include "ident/support/internal/atomic_file.h"
#include "reports/identification_report.h"
#include "reports/model_export.h"
#include "reports/payload_report.h"

namespace fs = std::filesystem;

namespace {

// --model, else model.yaml beside the log, else the model its simulation
// sidecar (log.json) names.
std::string FindModel(const std::string& given, const std::string& log_path) {
  if (!given.empty()) return given;
  const fs::path dir = fs::path(log_path).parent_path();
  if (fs::exists(dir / "model.yaml")) return (dir / "model.yaml").string();
  const fs::path sidecar = fs::path(log_path).replace_extension(".json");
  if (fs::exists(sidecar)) {
    std::ifstream in(sidecar);
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_object() && j.contains("model") && j["model"].is_string()) {
      const fs::path model(j["model"].get<std::string>());
      return (model.is_absolute() ? model : dir / model).string();
    }
  }
  throw ident::InputError(log_path +
                          ": expected a model (--model, model.yaml beside "
                          "the log, or a sidecar naming one), found none");
}

// The estimate's errors name the log they come from.
template <typename Fit>
auto WithLogPath(const std::string& log_path, const Fit& fit) {
  try {
    return fit();
  } catch (const ident::InputError& e) {
    ident::internal::ThrowInputError(log_path + ": " + e.what());
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Identify the base parameters of a robot from a log CSV (t, q, [qd, "
      "qdd,] tau): OLS or WLS by QR, their standard deviations, the "
      "condition number, residuals per joint; writes report.json and "
      "report.html into the output folder."};
  std::vector<std::string> log_paths;
  std::string model_path, out_dir, method = "wls", validate_path;
  bool json = false;
  ident::IdentificationOptions options;
  ident::LogFormat format;
  std::string savgol;
  app.add_option("log",
                 log_paths,
                 "log CSV(s): several logs (experiments) are prepared each "
                 "on its own and identified together")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--model", model_path, "model YAML or URDF")
      ->check(CLI::ExistingFile);
  app.add_option("-o,--output",
                 out_dir,
                 "output folder (default: <log stem>_identification beside "
                 "the log)");
  app.add_option("--method",
                 method,
                 "ols, wls, a robust loss (huber, cauchy, tukey) fitted by "
                 "Ceres from the OLS estimate, or for closed-loop logs tls, "
                 "iv, didim (iv and didim need --reference)")
      ->check(CLI::IsMember(
          {"ols", "wls", "huber", "cauchy", "tukey", "tls", "iv", "didim"}));
  std::string reference_path, nominal_path;
  std::vector<double> kp, kd;
  int substeps = 0;
  app.add_option("--reference",
                 reference_path,
                 "iv, didim: the trajectory CSV the controller tracked")
      ->check(CLI::ExistingFile);
  app.add_option("--nominal",
                 nominal_path,
                 "iv, didim: model whose parameters the controller's "
                 "computed torque used (default: --model's)")
      ->check(CLI::ExistingFile);
  app.add_option("--kp", kp, "iv, didim: the controller's PD stiffness per "
                 "joint (default as simulate --closed-loop)")->delimiter(',');
  app.add_option("--kd", kd, "iv, didim: its PD damping per joint")
      ->delimiter(',');
  app.add_option("--substeps",
                 substeps,
                 "iv, didim: RK4 steps per reference row (default: steps "
                 "of at most 2 ms)")
      ->check(ident::AboveZero());
  app.add_flag("--json", json, "also print the report on stdout");
  app.add_option("--validate",
                 validate_path,
                 "second log whose torques the estimate predicts")
      ->check(CLI::ExistingFile);
  app.add_option("--cutoff",
                 options.preparation.cutoff_hz,
                 "zero-phase Butterworth low-pass on q [Hz] (0: none)")
      ->check(ident::AtLeastZero());
  app.add_option("--order", options.preparation.order, "filter order");
  app.add_flag("--derive",
               options.preparation.derive_rates,
               "derive qd, qdd from q even when the log has them");
  app.add_option("--savitzky-golay",
                 savgol,
                 "derive with a Savitzky-Golay filter: WINDOW,DEGREE");
  app.add_option("--decimate",
                 options.preparation.decimation,
                 "keep every k-th sample after parallel filtering")
      ->check(ident::AboveZero());
  app.add_option(
         "--margin", options.preparation.margin, "samples dropped at each end")
      ->check(ident::AtLeastZero());
  app.add_option("--min-speed",
                 options.preparation.min_speed,
                 "drop samples with some |qd| below this")
      ->check(ident::AtLeastZero());
  app.add_option("--sample-period",
                 format.sample_period,
                 "sample period [s] when the log has no time column")
      ->check(ident::AboveZero());
  app.add_option("--torque-cutoff",
                 options.preparation.torque_cutoff_hz,
                 "zero-phase low-pass on the torques [Hz], applied in "
                 "parallel to the regressor columns (0: none)")
      ->check(ident::AtLeastZero());
  app.add_option("--resample-rate",
                 options.preparation.resampling.rate_hz,
                 "resample the log onto a uniform grid at this rate [Hz] "
                 "(default: its median step, when the clock is irregular)")
      ->check(ident::AboveZero());
  app.add_option("--max-gap",
                 options.preparation.resampling.max_gap_steps,
                 "a step longer than this many median steps splits the log "
                 "into segments prepared separately (default 10)");
  std::string log_format;
  app.add_option("--log-format",
                 log_format,
                 "column layout: a preset (ur-rtde, ros-joint-states, "
                 "franka) or a log-format YAML file");
  app.add_option("--torque-constants",
                 format.torque_constants,
                 "motor torque constants [N m/A] per joint, for logs of "
                 "currents (default: the log format's or the model's)")
      ->delimiter(',');
  app.add_option(
      "--time-column", format.time_column, "name of the time column");
  app.add_option("--position-columns",
                 format.position_pattern,
                 "pattern of the position columns, e.g. position_{i0}");
  app.add_option("--torque-columns",
                 format.torque_pattern,
                 "pattern of the torque columns");
  app.add_option("--torque-file",
                 format.torque_path,
                 "torques in a second CSV with the same rows")
      ->check(CLI::ExistingFile);
  app.add_flag("--degrees", format.degrees, "angles in the log are degrees");
  app.add_flag("--motor-side",
               format.motor_side,
               "positions and torques are motor side");
  app.add_option("--position-offsets",
                 format.position_offsets,
                 "added to the joint positions after conversion")
      ->delimiter(',');
  app.add_flag("--physically-consistent",
               options.physically_consistent,
               "also fit full standard parameters with every link physically "
               "consistent (log-Cholesky, Ceres) and report their cost");
  app.add_option("--prior-weight",
                 options.consistent.prior_weight,
                 "pull the consistent fit towards the model's nominal "
                 "parameters with this weight")
      ->check(ident::AtLeastZero());
  app.add_option("--bootstrap",
                 options.consistent.bootstrap,
                 "std of the consistent fit from N block-bootstrap refits")
      ->check(ident::AtLeastZero());
  app.add_option("--bootstrap-block",
                 options.consistent.bootstrap_block,
                 "samples per bootstrap block")
      ->check(ident::AboveZero());
  std::string export_model;
  app.add_option("--export-model",
                 export_model,
                 "write the model YAML with the physically consistent "
                 "parameters (implies --physically-consistent)");
  std::string friction = "linear";
  app.add_option("--friction",
                 friction,
                 "also fit per-joint friction curves jointly with the base "
                 "parameters: stribeck or sigmoid (Ceres)")
      ->check(CLI::IsMember({"linear", "stribeck", "sigmoid"}));
  std::string export_urdf;
  app.add_option("--export-urdf",
                 export_urdf,
                 "write the model's URDF with the physically consistent "
                 "inertials (implies --physically-consistent)");
  std::vector<double> robust_scale;
  app.add_option("--robust-scale",
                 robust_scale,
                 "noise scale of the robust loss, one or per joint [N m] "
                 "(default: 1.4826 MAD of the OLS residuals)")
      ->delimiter(',');
  app.add_flag("--ignore-unknown-columns",
               format.ignore_unknown_columns,
               "skip columns that match no pattern");
  bool payload = false;
  app.add_flag("--payload",
               payload,
               "identify the payload on the flange instead of the robot, "
               "whose parameters the model gives");
  std::string unloaded_path;
  app.add_option("--unloaded",
                 unloaded_path,
                 "log of the same trajectory without the payload: robot "
                 "model errors cancel (--payload), or the second log of "
                 "--known-payload-mass")
      ->check(CLI::ExistingFile);
  double known_mass = 0.0;
  app.add_option("--known-payload-mass",
                 known_mass,
                 "identify the joint drive gains (tau = k u) with the robot's "
                 "base parameters, from a log with this payload [kg] and "
                 "--unloaded");
  std::vector<double> known_com;
  app.add_option("--known-payload-com",
                 known_com,
                 "the known payload's centre of mass x,y,z in the flange "
                 "frame [m]")
      ->delimiter(',')
      ->expected(3);
  std::string export_payload;
  app.add_option("--export-payload",
                 export_payload,
                 "write the physically consistent payload: FILE.yaml (for "
                 "simulate --payload) or FILE.urdf (a link to paste)");
  app.add_option("--current-columns",
                 format.current_pattern,
                 "pattern of motor current columns (e.g. i{i}), read through "
                 "--torque-constants");
  if (const int code = ident::ParseCommandLine(app, argc, argv); code >= 0) {
    return code;
  }
  // Every option acts or is refused: one with no effect here is bad usage.
  const bool consistent = app.count("--physically-consistent") ||
                          app.count("--export-model") ||
                          app.count("--export-urdf");
  const bool robust =
      method == "huber" || method == "cauchy" || method == "tukey";
  const std::pair<bool, const char*> refusals[] = {
      {app.count("--order") && !app.count("--cutoff") &&
           !app.count("--torque-cutoff") && !app.count("--decimate"),
       "--order: has no effect without --cutoff, --torque-cutoff or "
       "--decimate"},
      {app.count("--bootstrap") && !consistent,
       "--bootstrap: has no effect without --physically-consistent"},
      {app.count("--bootstrap") && options.consistent.bootstrap == 1,
       "--bootstrap: expected 0 or at least 2 refits, got 1"},
      {app.count("--bootstrap-block") && !app.count("--bootstrap"),
       "--bootstrap-block: has no effect without --bootstrap"},
      {app.count("--prior-weight") && !consistent,
       "--prior-weight: has no effect without --physically-consistent"},
      {app.count("--robust-scale") && !robust,
       "--robust-scale: has no effect without --method huber, cauchy or "
       "tukey"},
      {app.count("--sample-period") && app.count("--time-column"),
       "--sample-period: expected either it or --time-column, got both"},
      {app.count("--friction") && friction != "linear" &&
           app.count("--decimate") && options.preparation.decimation > 1,
       "--friction: the curves are fitted on the samples as logged, "
       "expected no --decimate"},
  };
  for (const auto& [refused, why] : refusals) {
    if (refused) return ident::UsageError(argv[0], why);
  }
  auto apply_savitzky_golay = [&] {
    if (savgol.empty()) return;
    options.preparation.method = ident::DerivativeMethod::kSavitzkyGolay;
    IDENT_THROW_UNLESS(
        std::sscanf(savgol.c_str(),
                    "%d,%d",
                    &options.preparation.savitzky_golay_window,
                    &options.preparation.savitzky_golay_degree) == 2,
        "--savitzky-golay: expected WINDOW,DEGREE, got '",
        savgol,
        "'");
    options.preparation.derive_rates = true;
  };
  auto resolve_format = [&](const ident::RobotModel& model) {
    if (log_format.empty()) return;
    // The preset or file first, then what the command line says.
    const ident::LogFormat given = format;
    format = ident::LoadLogFormat(log_format, model.num_joints(), format);
    if (app.count("--sample-period")) format.sample_period = given.sample_period;
    if (app.count("--time-column")) format.time_column = given.time_column;
    if (app.count("--position-columns")) {
      format.position_pattern = given.position_pattern;
    }
    if (app.count("--torque-columns")) {
      format.torque_pattern = given.torque_pattern;
    }
    if (app.count("--current-columns")) {
      format.current_pattern = given.current_pattern;
    }
    if (app.count("--torque-constants")) {
      format.torque_constants = given.torque_constants;
    }
  };
  auto default_output = [&] {
    if (!out_dir.empty()) return;
    const fs::path p(log_paths.front());
    out_dir =
        (p.parent_path() / (p.stem().string() + "_identification")).string();
  };
  const bool gains = app.count("--known-payload-mass") > 0;
  const bool closed_loop =
      method == "tls" || method == "iv" || method == "didim";
  {
    const bool controller_given = app.count("--reference") ||
                                  app.count("--nominal") || app.count("--kp") ||
                                  app.count("--kd") || app.count("--substeps");
    const std::pair<bool, std::string> closed_loop_refusals[] = {
        {controller_given && method != "iv" && method != "didim",
         "--reference, --nominal, --kp, --kd, --substeps: have no effect "
         "without --method iv or didim"},
        {(method == "iv" || method == "didim") && !app.count("--reference"),
         "--method " + method + ": expected --reference TRAJ.csv (the "
         "trajectory the controller tracked)"},
        {closed_loop && log_paths.size() != 1,
         "--method " + method + ": expected one log, got " +
             std::to_string(log_paths.size())},
        {closed_loop && (consistent || app.count("--friction") ||
                         payload || gains),
         "--method " + method + ": expected none of --physically-consistent, "
         "--export-model, --export-urdf, --friction, --payload, "
         "--known-payload-mass"},
    };
    for (const auto& [refused, why] : closed_loop_refusals) {
      if (refused) return ident::UsageError(argv[0], why);
    }
  }
  if (closed_loop) {
    return ident::RunFrontEnd("identify", [&] {
      apply_savitzky_golay();
      const std::string& log_path = log_paths.front();
      const std::string found_model = FindModel(model_path, log_path);
      const ident::RobotModel model = ident::LoadRobotModel(found_model);
      resolve_format(model);
      default_output();
      const std::vector<std::string> inputs = {log_path,
                                               found_model,
                                               reference_path,
                                               nominal_path,
                                               validate_path,
                                               format.torque_path,
                                               log_format};
      for (const std::string& out :
           {out_dir + "/report.json", out_dir + "/report.html"}) {
        ident::CheckNotAnInput(out, inputs);
      }
      IDENT_THROW_UNLESS(!fs::exists(out_dir) || fs::is_directory(out_dir),
                         out_dir,
                         ": expected an output folder or a new path, got a "
                         "file that is not a folder");
      ident::ClosedLoopOptions cl;
      cl.method = method == "tls"  ? ident::ClosedLoopMethod::kTls
                  : method == "iv" ? ident::ClosedLoopMethod::kIv
                                   : ident::ClosedLoopMethod::kDidim;
      cl.preparation = options.preparation;
      if (!reference_path.empty()) {
        ident::ClosedLoopController controller;
        controller.reference = ident::ReadJointLog(reference_path, model);
        IDENT_THROW_UNLESS(
            controller.reference.has_velocity &&
                controller.reference.has_acceleration,
            reference_path,
            ": expected a trajectory with qd1..qd",
            model.num_joints(),
            " and qdd1..qdd",
            model.num_joints(),
            " columns, got positions only");
        const ident::RobotModel nominal =
            nominal_path.empty() ? model : ident::LoadRobotModel(nominal_path);
        IDENT_THROW_UNLESS(
            nominal.parameters() && nominal.num_joints() == model.num_joints(),
            nominal_path.empty() ? found_model : nominal_path,
            ": parameters: expected the controller's computed-torque "
            "parameters for ",
            model.num_joints(),
            " joints (--nominal MODEL), got none");
        controller.nominal = *nominal.parameters();
        controller.kp = Eigen::Map<const Eigen::VectorXd>(kp.data(), kp.size());
        controller.kd = Eigen::Map<const Eigen::VectorXd>(kd.data(), kd.size());
        controller.substeps = substeps;
        cl.controller = controller;
      }
      const ident::JointLog log = ident::ReadJointLog(log_path, model, format);
      if (cl.controller) {
        const ident::JointLog& ref = cl.controller->reference;
        const double span = ref.t(ref.num_samples() - 1) - ref.t(0);
        const double needed = log.t(log.num_samples() - 1) - log.t(0);
        IDENT_THROW_UNLESS(
            ref.num_samples() >= 2 &&
                needed <= span + 0.5 * (ref.t(1) - ref.t(0)),
            reference_path,
            ": expected a trajectory covering the log's ",
            needed,
            " s, got ",
            span,
            " s");
      }
      const ident::ClosedLoopResult estimate = WithLogPath(
          log_path, [&] { return ident::IdentifyClosedLoop(model, log, cl); });
      const ident::IdentificationResult result =
          ident::ToIdentificationResult(estimate, cl.method);
      std::optional<ident::ValidationResult> validation;
      if (!validate_path.empty()) {
        validation =
            ident::Validate(model,
                            result,
                            ident::ReadJointLog(validate_path, model, format),
                            options.preparation);
      }
      const nlohmann::json report = ident::IdentificationReport(
          model, log_paths, result, validation, options.preparation);
      ident::OutputFolder folder(out_dir);
      folder.Write("report.json", report.dump(2) + "\n");
      folder.Write("report.html", ident::IdentificationHtml(report));
      ident::CommitTogether({}, &folder);
      std::cout << (json ? report.dump(2) + "\n"
                         : ident::IdentificationSummary(report) +
                               (estimate.converged ? "" : "  NOT CONVERGED: " +
                                                              estimate.message +
                                                              "\n") +
                               "report: " + out_dir + "/report.json, " +
                               out_dir + "/report.html\n");
      return 0;
    });
  }
  if (payload || gains) {
    const char* mode = payload ? "--payload" : "--known-payload-mass";
    const std::pair<bool, std::string> payload_refusals[] = {
        {payload && gains,
         "--known-payload-mass: identifies the gains with the payload; "
         "expected it without --payload"},
        {log_paths.size() != 1,
         std::string(mode) + ": expected one log, got " +
             std::to_string(log_paths.size())},
        {gains && unloaded_path.empty(),
         "--known-payload-mass: expected --unloaded LOG too (the same "
         "robot without the payload)"},
        {robust || app.count("--friction") || app.count("--validate") ||
             app.count("--bootstrap") || app.count("--prior-weight") ||
             app.count("--export-model") || app.count("--export-urdf"),
         std::string(mode) +
             ": expected --method ols or wls and none of --friction, "
             "--validate, --bootstrap, --prior-weight, --export-model, "
             "--export-urdf"},
        {gains && app.count("--physically-consistent"),
         "--physically-consistent: has no effect with --known-payload-mass"},
    };
    for (const auto& [refused, why] : payload_refusals) {
      if (refused) return ident::UsageError(argv[0], why);
    }
  } else {
    const std::pair<bool, const char*> unused[] = {
        {app.count("--unloaded") > 0,
         "--unloaded: has no effect without --payload or "
         "--known-payload-mass"},
        {app.count("--export-payload") > 0,
         "--export-payload: has no effect without --payload"},
    };
    for (const auto& [refused, why] : unused) {
      if (refused) return ident::UsageError(argv[0], why);
    }
  }
  if (app.count("--known-payload-com") && !gains) {
    return ident::UsageError(
        argv[0], "--known-payload-com: has no effect without --known-payload-mass");
  }
  if (gains && app.count("--export-payload")) {
    return ident::UsageError(
        argv[0], "--export-payload: has no effect with --known-payload-mass");
  }
  if (payload || gains) {
    return ident::RunFrontEnd("identify", [&] {
      apply_savitzky_golay();
      const std::string& log_path = log_paths.front();
      const std::string found_model = FindModel(model_path, log_path);
      const ident::RobotModel model = ident::LoadRobotModel(found_model);
      resolve_format(model);
      default_output();
      const std::string ext = fs::path(export_payload).extension().string();
      IDENT_THROW_UNLESS(export_payload.empty() || ext == ".yaml" ||
                             ext == ".yml" || ext == ".urdf",
                         "--export-payload: expected a .yaml, .yml or .urdf "
                         "path, got '",
                         export_payload,
                         "'");
      const std::vector<std::string> inputs = {
          log_path, unloaded_path, found_model, format.torque_path, log_format};
      for (const std::string& out : {out_dir + "/report.json",
                                     out_dir + "/report.html",
                                     export_payload}) {
        if (!out.empty()) ident::CheckNotAnInput(out, inputs);
      }
      IDENT_THROW_UNLESS(!fs::exists(out_dir) || fs::is_directory(out_dir),
                         out_dir,
                         ": expected an output folder or a new path, got a "
                         "file that is not a folder");
      if (!export_payload.empty()) ident::CheckOutputPath(export_payload);
      const ident::JointLog loaded =
          ident::ReadJointLog(log_path, model, format);
      std::optional<ident::JointLog> unloaded;
      if (!unloaded_path.empty()) {
        unloaded = ident::ReadJointLog(unloaded_path, model, format);
      }
      const bool weighted = method == "wls";
      nlohmann::json report;
      std::string exported;
      if (payload) {
        ident::PayloadOptions payload_options;
        payload_options.preparation = options.preparation;
        payload_options.weighted = weighted;
        payload_options.physically_consistent =
            options.physically_consistent || !export_payload.empty();
        IDENT_THROW_UNLESS(unloaded || model.parameters(),
                           found_model,
                           ": parameters: --payload expected the robot's "
                           "parameters (e.g. a model written by "
                           "--export-model) or --unloaded LOG, got none");
        const ident::PayloadResult result = WithLogPath(log_path, [&] {
          return ident::IdentifyPayload(
              model, loaded, unloaded ? &*unloaded : nullptr, payload_options);
        });
        report = ident::PayloadReport(
            model, log_path, unloaded_path, weighted, result);
        if (!export_payload.empty()) {
          IDENT_THROW_UNLESS(
              result.consistent && result.consistent->converged &&
                  ident::IsPhysicallyValid(result.consistent->parameters),
              "--export-payload: the physically consistent payload fit did "
              "not converge (",
              result.consistent ? result.consistent->message : "",
              "); nothing written");
          exported = ext == ".urdf"
                         ? ident::PayloadUrdf(model, result.consistent->parameters)
                         : ident::PayloadYaml(model,
                                              result.consistent->parameters,
                                              log_path);
        }
      } else {
        const Eigen::MatrixXd& Nq = model.motor_from_joint();
        IDENT_THROW_UNLESS(
            Nq.size() == 0 ||
                (Nq - Eigen::MatrixXd(Nq.diagonal().asDiagonal())).isZero(0.0),
            found_model,
            ": transmission: --known-payload-mass expected one motor per "
            "joint (per-joint gains), got coupled joints");
        ident::DriveGainOptions gain_options;
        gain_options.preparation = options.preparation;
        gain_options.weighted = weighted;
        gain_options.known_mass = known_mass;
        if (!known_com.empty()) {
          gain_options.known_com =
              Eigen::Vector3d(known_com[0], known_com[1], known_com[2]);
        }
        // The constant each logged column was read with (1: torques).
        std::vector<double> nominal(model.num_joints(), 1.0);
        if (!format.current_pattern.empty()) {
          const std::vector<double>& k = !format.torque_constants.empty()
                                             ? format.torque_constants
                                             : model.torque_constants();
          if (k.size() == nominal.size()) nominal = k;
        }
        const ident::DriveGainResult result = WithLogPath(log_path, [&] {
          return ident::IdentifyDriveGains(
              model, loaded, *unloaded, gain_options);
        });
        report = ident::DriveGainReport(model,
                                        log_path,
                                        unloaded_path,
                                        weighted,
                                        known_mass,
                                        nominal,
                                        result);
      }
      ident::OutputFolder folder(out_dir);
      folder.Write("report.json", report.dump(2) + "\n");
      folder.Write("report.html", ident::PayloadHtml(report));
      std::optional<ident::AtomicFileWriter> payload_file;
      std::vector<ident::AtomicFileWriter*> files;
      if (!export_payload.empty()) {
        payload_file.emplace(export_payload);
        payload_file->stream() << exported;
        files.push_back(&*payload_file);
      }
      ident::CommitTogether(files, &folder);
      std::cout << (json ? report.dump(2) + "\n"
                         : ident::PayloadSummary(report) + "report: " +
                               out_dir + "/report.json, " + out_dir +
                               "/report.html\n");
      return 0;
    });
  }
  return ident::RunFrontEnd("identify", [&] {
    options.method = method == "wls" ? ident::EstimationMethod::kWls
                                     : ident::EstimationMethod::kOls;
    options.loss = method == "huber"    ? ident::RobustLoss::kHuber
                   : method == "cauchy" ? ident::RobustLoss::kCauchy
                   : method == "tukey"  ? ident::RobustLoss::kTukey
                                        : ident::RobustLoss::kNone;
    options.robust_scale = Eigen::Map<const Eigen::VectorXd>(
        robust_scale.data(), robust_scale.size());
    apply_savitzky_golay();
    if (!export_model.empty() || !export_urdf.empty()) {
      options.physically_consistent = true;
    }
    options.friction = friction == "stribeck"  ? ident::FrictionModel::kStribeck
                       : friction == "sigmoid" ? ident::FrictionModel::kSigmoid
                                               : ident::FrictionModel::kLinear;
    const std::string& log_path = log_paths.front();
    const std::string found_model = FindModel(model_path, log_path);
    const ident::RobotModel model = ident::LoadRobotModel(found_model);
    resolve_format(model);
    default_output();
    std::vector<std::string> inputs = log_paths;
    for (const std::string& in :
         {found_model, validate_path, format.torque_path, log_format}) {
      inputs.push_back(in);
    }
    for (const std::string& out : {out_dir + "/report.json",
                                   out_dir + "/report.html",
                                   export_model,
                                   export_urdf}) {
      if (!out.empty()) ident::CheckNotAnInput(out, inputs);
    }
    // Refused before the fit, not after it.
    IDENT_THROW_UNLESS(!fs::exists(out_dir) || fs::is_directory(out_dir),
                       out_dir,
                       ": expected an output folder or a new path, got a "
                       "file that is not a folder");
    for (const std::string& out : {export_model, export_urdf}) {
      if (!out.empty()) ident::CheckOutputPath(out);
    }
    IDENT_THROW_UNLESS(export_model.empty() || export_model != export_urdf,
                       export_model,
                       ": expected different paths for --export-model and ",
                       "--export-urdf, got the same");
    // Stream the file when nothing needs the whole log at once (filtering,
    // derivation, decimation, margins): memory then stays bounded.
    const bool stream =
        ident::CanStream(options) && !app.count("--max-gap") && [&] {
          for (const std::string& path : log_paths) {
            const ident::LogReader header(path, model, format);
            if (!header.has_velocity() || !header.has_acceleration()) {
              return false;
            }
          }
          return true;
        }();
    ident::IdentificationResult result;
    if (stream) {
      Eigen::Index reported = 0;
      result = ident::IdentifyStreaming(
          model, log_paths, format, options, [&](Eigen::Index samples) {
            if (samples - reported >= 200000) {
              std::cerr << "identify: " << samples << " samples read\n";
              reported = samples;
            }
          });
    } else {
      // Progress only where it takes a while (large files): a bad small
      // input gets its one error line alone.
      std::vector<ident::JointLog> logs;
      Eigen::Index samples = 0;
      bool large = false;
      for (const std::string& path : log_paths) {
        const bool big = fs::file_size(path) > (32u << 20);
        if (big) std::cerr << "identify: reading " << path << "\n";
        large |= big;
        logs.push_back(ident::ReadJointLog(path, model, format));
        samples += logs.back().num_samples();
      }
      if (large) {
        std::cerr << "identify: " << samples
                  << " samples, preparing and estimating\n";
      }
      // Moved: the logs are prepared in place, not copied.
      result = ident::Identify(model, std::move(logs), options);
    }
    if (result.termination_type == ident::TerminationType::kRankDeficient) {
      throw ident::InputError(log_path + ": " +
                              ident::UndeterminedMessage(result));
    }
    IDENT_THROW_UNLESS(
        result.termination_type == ident::TerminationType::kConverged,
        log_path,
        ": the estimate is not usable: ",
        result.message);
    std::optional<ident::ValidationResult> validation;
    if (!validate_path.empty()) {
      validation =
          ident::Validate(model,
                          result,
                          ident::ReadJointLog(validate_path, model, format),
                          options.preparation);
    }
    const nlohmann::json report =
        ident::IdentificationReport(
            model, log_paths, result, validation, options.preparation);
    std::string exported, exported_urdf;
    if (!export_model.empty() || !export_urdf.empty()) {
      IDENT_THROW_UNLESS(
          result.consistent && result.consistent->converged &&
              result.consistent->all_links_valid,
          "--export-model/--export-urdf: the physically consistent fit did "
          "not converge (",
          result.consistent ? result.consistent->message : "",
          "); nothing written");
      if (!export_model.empty()) {
        exported = ident::ModelYamlWithParameters(
            found_model, result.consistent->parameters);
      }
      if (!export_urdf.empty()) {
        exported_urdf = ident::UrdfWithParameters(
            found_model, result.consistent->parameters);
      }
    }
    // The report folder and the exports are committed as one unit.
    ident::OutputFolder folder(out_dir);
    folder.Write("report.json", report.dump(2) + "\n");
    folder.Write("report.html", ident::IdentificationHtml(report));
    std::optional<ident::AtomicFileWriter> model_file, urdf_file;
    std::vector<ident::AtomicFileWriter*> files;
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
    ident::CommitTogether(files, &folder);
    std::cout << (json ? report.dump(2) + "\n"
                       : ident::IdentificationSummary(report) +
                             "report: " + out_dir + "/report.json, " + out_dir +
                             "/report.html\n");
    return 0;
  });
}
