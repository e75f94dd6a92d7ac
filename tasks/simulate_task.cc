#include "tasks/simulate_task.h"

#include <Eigen/LU>
#include <cmath>

#include "ident/estimation/payload.h"
#include "ident/model/model_file.h"
#include "ident/support/error.h"
#include "ident/support/internal/atomic_file.h"
#include "reports/simulation_sidecar.h"

namespace ident {
namespace {

Eigen::VectorXd ToVector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), v.size());
}

// Joint-side torques back to the motors (tau = Nq^T tau_motor), then
// currents.
void TorquesToCurrents(const RobotModel& model,
                       const std::vector<double>& torque_constants,
                       JointLog* log) {
  const Eigen::MatrixXd& Nq = model.motor_from_joint();
  Eigen::MatrixXd tau_motor = log->tau;
  if (Nq.size() > 0) {
    tau_motor = Nq.transpose().lu().solve(log->tau.transpose()).transpose();
  }
  for (int j = 0; j < model.num_joints(); ++j) {
    log->tau.col(j) = tau_motor.col(j) / torque_constants[j];
  }
}

}  // namespace

std::string UsageProblem(const SimulateTaskOptions& options) {
  const std::vector<double>& gaps = options.time_gaps;
  if (gaps.size() == 2) {
    return "--time-gaps: expected FRACTION or FRACTION,MIN,MAX, got 2 values";
  }
  const auto whole = [](double x) {
    return std::floor(x) == x && std::abs(x) <= 1e9;
  };
  if (gaps.size() == 3 && !(whole(gaps[1]) && whole(gaps[2]))) {
    return "--time-gaps: expected whole numbers of missed samples";
  }
  return "";
}

SimulateTaskResult RunSimulateTask(SimulateTaskOptions o) {
  SimulationOptions& options = o.simulation;
  MeasurementNoise& noise = o.noise;
  if (!o.time_gaps.empty()) {
    options.clock.gap_fraction = o.time_gaps[0];
    if (o.time_gaps.size() == 3) {
      options.clock.gap_min = static_cast<int>(o.time_gaps[1]);
      options.clock.gap_max = static_cast<int>(o.time_gaps[2]);
    }
  }
  ModelLoadOptions load = LoadOptions(o.chain);
  const RobotModel model = LoadRobotModel(o.model, load);
  IDENT_THROW_UNLESS(model.parameters().has_value(),
                     o.model,
                     ": parameters: expected the true parameters to "
                     "simulate with, got none");
  if (!o.nominal.empty()) {
    const RobotModel nominal = LoadRobotModel(o.nominal, load);
    IDENT_THROW_UNLESS(nominal.parameters().has_value() &&
                           nominal.num_joints() == model.num_joints(),
                       o.nominal,
                       ": expected parameters for ",
                       model.num_joints(),
                       " joints");
    options.nominal = *nominal.parameters();
  }
  options.kp = ToVector(o.kp);
  options.kd = ToVector(o.kd);
  noise.position_sigma = ToVector(o.q_noise);
  noise.torque_sigma = ToVector(o.tau_noise);
  noise.encoder_step.resize(o.encoder_counts.size());
  for (size_t i = 0; i < o.encoder_counts.size(); ++i) {
    IDENT_THROW_UNLESS(o.encoder_counts[i] > 0,
                       "--encoder-counts: expected ",
                       "positive counts per revolution, got ",
                       o.encoder_counts[i]);
    noise.encoder_step(i) = 2.0 * M_PI / o.encoder_counts[i];
  }
  const JointLog trajectory = ReadJointLog(o.trajectory, model);
  IDENT_THROW_UNLESS(trajectory.has_velocity && trajectory.has_acceleration,
                     o.trajectory,
                     ": expected columns qd1..qd",
                     model.num_joints(),
                     " and qdd1..qdd",
                     model.num_joints(),
                     " (a trajectory), got positions only");
  DynamicParameters truth = *model.parameters();
  if (!o.payload.empty()) {
    truth.links.col(model.payload_carrier()) +=
        PayloadToCarrier(model) *
        LoadPayloadFile(o.payload, model.payload_frame_name());
  }
  const std::vector<double>& k = o.torque_constants;
  IDENT_THROW_UNLESS(
      k.empty() || static_cast<int>(k.size()) == model.num_joints(),
      "--torque-constants: expected ",
      model.num_joints(),
      " values, got ",
      k.size());
  for (const double kj : k) {
    IDENT_THROW_UNLESS(std::isfinite(kj) && kj > 0,
                       "--torque-constants: expected positive values, got ",
                       kj);
  }
  SimulatedLog simulated =
      SimulateMeasurements(model, truth, trajectory, options, noise);
  if (!k.empty()) TorquesToCurrents(model, k, &simulated.log);
  SimulateTaskResult result;
  result.sidecar = SimulationSidecar(
      o.output, o.model, o.trajectory, model, truth, options, noise, simulated);
  if (!o.output.empty()) {
    // The log and its sidecar are committed together: a failure or a
    // signal leaves neither.
    const std::string sidecar_path = SidecarPath(o.output);
    for (const std::string& out : {o.output, sidecar_path}) {
      CheckNotAnInput(out, {o.model, o.trajectory, o.nominal, o.payload});
    }
    AtomicFileWriter json_file(sidecar_path);
    json_file.stream() << result.sidecar.dump(2) << "\n";
    AtomicFileWriter csv_file(o.output);
    WriteLogCsv(csv_file.stream(), simulated.log, k.empty() ? "tau" : "i");
    CommitTogether({&csv_file, &json_file});
    result.written = {o.output, sidecar_path};
  }
  result.log = std::move(simulated.log);
  return result;
}

}  // namespace ident
