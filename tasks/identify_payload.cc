// identify --payload and --known-payload-mass: the body on the flange with
// the robot known (or cancelled by an unloaded log), or the drive gains
// from a known payload.
#include <filesystem>
#include <optional>

#include "ident/estimation/payload.h"
#include "ident/logs/log_reader.h"
#include "ident/support/internal/atomic_file.h"
#include "reports/payload_report.h"
#include "tasks/internal/identify_setup.h"

namespace fs = std::filesystem;

namespace ident {
namespace internal {
namespace {

// The payload's report, and the exported payload file's text when asked.
nlohmann::json PayloadFit(const IdentifyTaskOptions& options,
                          const IdentifySetup& setup,
                          const JointLog& loaded,
                          const std::optional<JointLog>& unloaded,
                          std::string* exported) {
  const RobotModel& model = setup.model;
  const std::string& log_path = options.logs.front();
  const std::string& export_payload = options.export_payload;
  PayloadOptions payload_options;
  payload_options.preparation = options.estimation.preparation;
  payload_options.weighted = options.method == "wls";
  payload_options.physically_consistent =
      options.estimation.physically_consistent || !export_payload.empty();
  IDENT_THROW_UNLESS(unloaded || model.parameters(),
                     setup.model_path,
                     ": parameters: --payload expected the robot's "
                     "parameters (e.g. a model written by --export-model) or "
                     "--unloaded LOG, got none");
  const PayloadResult result = WithLogPath(log_path, [&] {
    return IdentifyPayload(
        model, loaded, unloaded ? &*unloaded : nullptr, payload_options);
  });
  nlohmann::json report = PayloadReport(model,
                                        log_path,
                                        options.unloaded,
                                        payload_options.weighted,
                                        result);
  if (!export_payload.empty()) {
    IDENT_THROW_UNLESS(
        result.consistent && result.consistent->converged &&
            IsPhysicallyValid(result.consistent->parameters),
        "--export-payload: the physically consistent payload fit did not "
        "converge (",
        result.consistent ? result.consistent->message : "",
        "); nothing written");
    *exported = fs::path(export_payload).extension() == ".urdf"
                    ? PayloadUrdf(model, result.consistent->parameters)
                    : PayloadYaml(model, result.consistent->parameters,
                                  log_path);
  }
  return report;
}

// The drive gains' report.
nlohmann::json GainFit(const IdentifyTaskOptions& options,
                       const IdentifySetup& setup,
                       const JointLog& loaded,
                       const JointLog& unloaded) {
  const RobotModel& model = setup.model;
  const LogFormat& format = options.format;
  const Eigen::MatrixXd& Nq = model.motor_from_joint();
  IDENT_THROW_UNLESS(
      Nq.size() == 0 ||
          (Nq - Eigen::MatrixXd(Nq.diagonal().asDiagonal())).isZero(0.0),
      setup.model_path,
      ": transmission: --known-payload-mass expected one motor per joint "
      "(per-joint gains), got coupled joints");
  DriveGainOptions gain_options;
  gain_options.preparation = options.estimation.preparation;
  gain_options.weighted = options.method == "wls";
  gain_options.known_mass = options.known_payload_mass;
  const std::vector<double>& com = options.known_payload_com;
  if (!com.empty()) gain_options.known_com = Eigen::Vector3d(com[0], com[1], com[2]);
  // The constant each logged column was read with (1: torques).
  std::vector<double> nominal(model.num_joints(), 1.0);
  if (!format.current_pattern.empty()) {
    const std::vector<double>& k = !format.torque_constants.empty()
                                       ? format.torque_constants
                                       : model.torque_constants();
    if (k.size() == nominal.size()) nominal = k;
  }
  const DriveGainResult result = WithLogPath(options.logs.front(), [&] {
    return IdentifyDriveGains(model, loaded, unloaded, gain_options);
  });
  return DriveGainReport(model,
                         options.logs.front(),
                         options.unloaded,
                         gain_options.weighted,
                         options.known_payload_mass,
                         nominal,
                         result);
}

}  // namespace

IdentifyTaskResult RunPayloadIdentify(const IdentifyTaskOptions& options,
                                      const IdentifySetup& setup) {
  const RobotModel& model = setup.model;
  const LogFormat& format = options.format;
  const std::string& log_path = options.logs.front();
  const std::string& out_dir = options.output;
  const std::string& export_payload = options.export_payload;
  const std::string ext = fs::path(export_payload).extension().string();
  IDENT_THROW_UNLESS(export_payload.empty() || ext == ".yaml" ||
                         ext == ".yml" || ext == ".urdf",
                     "--export-payload: expected a .yaml, .yml or .urdf "
                     "path, got '",
                     export_payload,
                     "'");
  CheckOutputs(out_dir,
               {export_payload},
               {log_path,
                options.unloaded,
                setup.model_path,
                format.torque_path,
                options.log_format});
  if (!export_payload.empty()) CheckOutputPath(export_payload);
  const JointLog loaded = ReadJointLog(log_path, model, format);
  std::optional<JointLog> unloaded;
  if (!options.unloaded.empty()) {
    unloaded = ReadJointLog(options.unloaded, model, format);
  }
  IdentifyTaskResult out;
  out.output = out_dir;
  std::string exported;
  out.report = options.payload
                   ? PayloadFit(options, setup, loaded, unloaded, &exported)
                   : GainFit(options, setup, loaded, *unloaded);
  std::optional<AtomicFileWriter> payload_file;
  std::vector<AtomicFileWriter*> files;
  if (!export_payload.empty()) {
    payload_file.emplace(export_payload);
    payload_file->stream() << exported;
    files.push_back(&*payload_file);
  }
  CommitReport(out_dir, out.report, PayloadHtml(out.report), files);
  out.summary = PayloadSummary(out.report);
  return out;
}

}  // namespace internal
}  // namespace ident
