// simulate: turn a trajectory into the log a real robot would record.
#include <Eigen/LU>
#include <cmath>
#include <iostream>

#include "cli/cli_common.h"
#include "ident/estimation/payload.h"
#include "ident/model/model_file.h"
#include "ident/support/internal/atomic_file.h"
#include "reports/simulation_sidecar.h"

namespace {

Eigen::VectorXd ToVector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), v.size());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Simulate the log a robot would record along a trajectory (t, q, qd, "
      "qdd), with the model's true parameters: open loop (inverse dynamics "
      "at each row) or closed loop (PD + computed torque), plus sensor "
      "noise. Writes the log CSV and a JSON sidecar beside it."};
  std::string model_path, trajectory_path, output, nominal_path;
  std::vector<double> kp, kd, q_noise, tau_noise, encoder_counts;
  ident::SimulationOptions options;
  ident::MeasurementNoise noise;
  app.add_option("model", model_path, "model YAML with parameters (the truth)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("trajectory", trajectory_path, "trajectory CSV")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("-o,--output", output, "log CSV to write")->required();
  app.add_flag("--closed-loop",
               options.closed_loop,
               "integrate forward dynamics under a tracking controller");
  app.add_option("--kp", kp, "PD stiffness per joint [N m/rad]")
      ->delimiter(',');
  app.add_option("--kd", kd, "PD damping per joint [N m s/rad]")
      ->delimiter(',');
  app.add_option("--substeps",
                 options.substeps,
                 "RK4 steps per trajectory row (closed loop)");
  app.add_option("--nominal",
                 nominal_path,
                 "model whose parameters the controller uses (closed loop)")
      ->check(CLI::ExistingFile);
  app.add_option("--log-every",
                 options.log_every,
                 "write every k-th sample (logging below simulation rate)");
  app.add_option("--q-noise",
                 q_noise,
                 "sigma of position noise, one or per "
                 "joint [rad]")
      ->delimiter(',');
  app.add_option("--tau-noise",
                 tau_noise,
                 "sigma of torque noise, one or per joint [N m]")
      ->delimiter(',');
  app.add_option("--encoder-counts",
                 encoder_counts,
                 "encoder counts per revolution, one or per joint")
      ->delimiter(',');
  app.add_option("--outliers",
                 noise.outlier_fraction,
                 "fraction of samples with a torque outlier");
  app.add_option(
      "--outlier-size", noise.outlier_size, "outlier size in torque sigmas");
  app.add_flag("--positions-only",
               options.positions_only,
               "omit qd and qdd from the log");
  app.add_option("--time-jitter",
                 options.clock.jitter,
                 "each sample taken late by |N(0, SIGMA)| [s], time-stamped "
                 "when taken, as on a real controller PC")
      ->check(ident::AtLeastZero());
  std::vector<double> gaps;
  app.add_option("--time-gaps",
                 gaps,
                 "missed cycles: FRACTION of samples followed by a run of "
                 "MIN..MAX missed ones (FRACTION[,MIN,MAX], default 1,8)")
      ->delimiter(',')
      ->expected(1, 3);
  app.add_option("--seed", options.seed, "seed of the noise");
  std::string payload_path;
  app.add_option("--payload",
                 payload_path,
                 "payload YAML fixed to the flange (as identify "
                 "--export-payload writes): part of the truth")
      ->check(CLI::ExistingFile);
  std::vector<double> torque_constants;
  app.add_option("--torque-constants",
                 torque_constants,
                 "log motor currents i1..in = tau_motor / k instead of "
                 "torques [N m/A per joint]")
      ->delimiter(',');
  if (const int code = ident::ParseCommandLine(app, argc, argv); code >= 0) {
    return code;
  }
  if (!gaps.empty()) {
    if (gaps.size() == 2) {
      return ident::UsageError(
          argv[0], "--time-gaps: expected FRACTION or FRACTION,MIN,MAX, got 2 values");
    }
    options.clock.gap_fraction = gaps[0];
    if (gaps.size() == 3) {
      options.clock.gap_min = static_cast<int>(gaps[1]);
      options.clock.gap_max = static_cast<int>(gaps[2]);
      if (gaps[1] != options.clock.gap_min || gaps[2] != options.clock.gap_max) {
        return ident::UsageError(
            argv[0], "--time-gaps: expected whole numbers of missed samples");
      }
    }
  }
  return ident::RunFrontEnd("simulate", [&] {
    const ident::RobotModel model = ident::LoadRobotModel(model_path);
    IDENT_THROW_UNLESS(model.parameters().has_value(),
                       model_path,
                       ": parameters: expected the true parameters to "
                       "simulate with, got none");
    if (!nominal_path.empty()) {
      const ident::RobotModel nominal = ident::LoadRobotModel(nominal_path);
      IDENT_THROW_UNLESS(nominal.parameters().has_value() &&
                             nominal.num_joints() == model.num_joints(),
                         nominal_path,
                         ": expected parameters for ",
                         model.num_joints(),
                         " joints");
      options.nominal = *nominal.parameters();
    }
    options.kp = ToVector(kp);
    options.kd = ToVector(kd);
    noise.position_sigma = ToVector(q_noise);
    noise.torque_sigma = ToVector(tau_noise);
    noise.encoder_step.resize(encoder_counts.size());
    for (size_t i = 0; i < encoder_counts.size(); ++i) {
      IDENT_THROW_UNLESS(encoder_counts[i] > 0,
                         "--encoder-counts: expected ",
                         "positive counts per revolution, got ",
                         encoder_counts[i]);
      noise.encoder_step(i) = 2.0 * M_PI / encoder_counts[i];
    }
    const ident::JointLog trajectory =
        ident::ReadJointLog(trajectory_path, model);
    IDENT_THROW_UNLESS(trajectory.has_velocity && trajectory.has_acceleration,
                       trajectory_path,
                       ": expected columns qd1..qd",
                       model.num_joints(),
                       " and qdd1..qdd",
                       model.num_joints(),
                       " (a trajectory), got positions only");
    ident::DynamicParameters truth = *model.parameters();
    if (!payload_path.empty()) {
      const int n = model.num_joints();
      truth.links.col(n - 1) += ident::PayloadToLastLink(model) *
                                ident::LoadPayloadFile(payload_path);
    }
    IDENT_THROW_UNLESS(torque_constants.empty() ||
                           static_cast<int>(torque_constants.size()) ==
                               model.num_joints(),
                       "--torque-constants: expected ",
                       model.num_joints(),
                       " values, got ",
                       torque_constants.size());
    for (const double k : torque_constants) {
      IDENT_THROW_UNLESS(std::isfinite(k) && k > 0,
                         "--torque-constants: expected positive values, got ",
                         k);
    }
    ident::SimulatedLog result = ident::SimulateMeasurements(
        model, truth, trajectory, options, noise);
    if (!torque_constants.empty()) {
      // Joint-side torques back to the motors (tau = Nq^T tau_motor), then
      // currents.
      const Eigen::MatrixXd& Nq = model.motor_from_joint();
      Eigen::MatrixXd tau_motor = result.log.tau;
      if (Nq.size() > 0) {
        tau_motor = Nq.transpose().lu().solve(result.log.tau.transpose())
                        .transpose();
      }
      for (int j = 0; j < model.num_joints(); ++j) {
        result.log.tau.col(j) = tau_motor.col(j) / torque_constants[j];
      }
    }
    // The log and its sidecar are committed together: a failure or a
    // signal leaves neither.
    const nlohmann::json sidecar = ident::SimulationSidecar(output,
                                                            model_path,
                                                            trajectory_path,
                                                            model,
                                                            truth,
                                                            options,
                                                            noise,
                                                            result);
    for (const std::string& out : {output, ident::SidecarPath(output)}) {
      ident::CheckNotAnInput(
          out, {model_path, trajectory_path, nominal_path, payload_path});
    }
    ident::AtomicFileWriter json_file(ident::SidecarPath(output));
    json_file.stream() << sidecar.dump(2) << "\n";
    ident::AtomicFileWriter csv_file(output);
    ident::WriteLogCsv(
        csv_file.stream(), result.log, torque_constants.empty() ? "tau" : "i");
    ident::CommitTogether({&csv_file, &json_file});
    std::cerr << "simulate: wrote " << result.log.num_samples()
              << " samples to " << output << " and "
              << ident::SidecarPath(output) << "\n";
    return 0;
  });
}
