// identify --method tls|iv|didim: a closed-loop log, with the controller
// that produced it for iv and didim.
#include <filesystem>
#include <optional>

#include "ident/estimation/closed_loop_estimation.h"
#include "ident/logs/log_reader.h"
#include "ident/model/model_file.h"
#include "ident/support/internal/atomic_file.h"
#include "reports/identification_report.h"
#include "tasks/internal/identify_setup.h"

namespace ident {
namespace internal {
namespace {

namespace fs = std::filesystem;

// The controller the log was recorded under, from --reference, --nominal,
// --kp, --kd and --substeps.
ClosedLoopController ReadController(const IdentifyTaskOptions& options,
                                    const IdentifySetup& setup) {
  const RobotModel& model = setup.model;
  ClosedLoopController controller;
  controller.reference = ReadJointLog(options.reference, model);
  IDENT_THROW_UNLESS(controller.reference.has_velocity &&
                         controller.reference.has_acceleration,
                     options.reference,
                     ": expected a trajectory with qd1..qd",
                     model.num_joints(),
                     " and qdd1..qdd",
                     model.num_joints(),
                     " columns, got positions only");
  ModelLoadOptions load = LoadOptions(options.chain);
  const RobotModel nominal = options.nominal.empty()
                                 ? model
                                 : LoadRobotModel(options.nominal, load);
  IDENT_THROW_UNLESS(
      nominal.parameters() && nominal.num_joints() == model.num_joints(),
      options.nominal.empty() ? setup.model_path : options.nominal,
      ": parameters: expected the controller's computed-torque parameters "
      "for ",
      model.num_joints(),
      " joints (--nominal MODEL), got none");
  controller.nominal = *nominal.parameters();
  controller.kp = Eigen::Map<const Eigen::VectorXd>(options.kp.data(),
                                                    options.kp.size());
  controller.kd = Eigen::Map<const Eigen::VectorXd>(options.kd.data(),
                                                    options.kd.size());
  controller.substeps = options.substeps;
  return controller;
}

}  // namespace

IdentifyTaskResult RunClosedLoopIdentify(const IdentifyTaskOptions& options,
                                         const IdentifySetup& setup) {
  const RobotModel& model = setup.model;
  const std::string& log_path = options.logs.front();
  const std::string& out_dir = options.output;
  const PreparationOptions& preparation = options.estimation.preparation;
  CheckOutputs(out_dir,
               {},
               {log_path,
                setup.model_path,
                options.reference,
                options.nominal,
                options.validate,
                options.format.torque_path,
                options.log_format});
  ClosedLoopOptions cl;
  cl.method = options.method == "tls"  ? ClosedLoopMethod::kTls
              : options.method == "iv" ? ClosedLoopMethod::kIv
                                       : ClosedLoopMethod::kDidim;
  cl.preparation = preparation;
  if (!options.reference.empty()) cl.controller = ReadController(options, setup);
  const JointLog log = ReadJointLog(log_path, model, options.format);
  if (cl.controller) {
    const JointLog& ref = cl.controller->reference;
    // The reference is what the controller was asked to track: the log's
    // own positions are what it did (the same file, or the same samples).
    std::error_code ec;
    IDENT_THROW_UNLESS(
        !fs::equivalent(options.reference, log_path, ec) &&
            !(ref.num_samples() == log.num_samples() && ref.q == log.q),
        options.reference,
        ": expected the trajectory the controller tracked (as given to "
        "simulate or the robot), got the measured log's own positions");
    const double span = ref.t(ref.num_samples() - 1) - ref.t(0);
    const double needed = log.t(log.num_samples() - 1) - log.t(0);
    IDENT_THROW_UNLESS(
        ref.num_samples() >= 2 && needed <= span + 0.5 * (ref.t(1) - ref.t(0)),
        options.reference,
        ": expected a trajectory covering the log's ",
        needed,
        " s, got ",
        span,
        " s");
  }
  const ClosedLoopResult estimate = WithLogPath(
      log_path, [&] { return IdentifyClosedLoop(model, log, cl); });
  const IdentificationResult result =
      ToIdentificationResult(estimate, cl.method);
  std::optional<ValidationResult> validation;
  if (!options.validate.empty()) {
    validation = Validate(model,
                          result,
                          ReadJointLog(options.validate, model, options.format),
                          preparation);
  }
  IdentifyTaskResult out;
  out.output = out_dir;
  out.report = IdentificationReport(
      model, options.logs, result, validation, preparation);
  CommitReport(out_dir, out.report, IdentificationHtml(out.report), {});
  out.summary =
      IdentificationSummary(out.report) +
      (estimate.converged ? "" : "  NOT CONVERGED: " + estimate.message + "\n");
  return out;
}

}  // namespace internal
}  // namespace ident
