// simulate: turn a trajectory into the log a real robot would record.
// The options are bound to the task's struct; the task does the rest.
#include <iostream>
#include <utility>

#include "cli/cli_common.h"
#include "tasks/simulate_task.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Simulate the log a robot would record along a trajectory (t, q, qd, "
      "qdd), with the model's true parameters: open loop (inverse dynamics "
      "at each row) or closed loop (PD + computed torque), plus sensor "
      "noise. Writes the log CSV and a JSON sidecar beside it."};
  ident::SimulateTaskOptions task;
  ident::SimulationOptions& options = task.simulation;
  ident::MeasurementNoise& noise = task.noise;
  app.add_option("model", task.model, "model YAML with parameters (the truth)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("trajectory", task.trajectory, "trajectory CSV")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("-o,--output", task.output, "log CSV to write")->required();
  app.add_flag("--closed-loop",
               options.closed_loop,
               "integrate forward dynamics under a tracking controller");
  app.add_option("--kp", task.kp, "PD stiffness per joint [N m/rad]")
      ->delimiter(',');
  app.add_option("--kd", task.kd, "PD damping per joint [N m s/rad]")
      ->delimiter(',');
  app.add_option("--substeps",
                 options.substeps,
                 "RK4 steps per trajectory row (closed loop)");
  app.add_option("--nominal",
                 task.nominal,
                 "model whose parameters the controller uses (closed loop)")
      ->check(CLI::ExistingFile);
  app.add_option("--log-every",
                 options.log_every,
                 "write every k-th sample (logging below simulation rate)");
  app.add_option("--q-noise",
                 task.q_noise,
                 "sigma of position noise, one or per "
                 "joint [rad]")
      ->delimiter(',');
  app.add_option("--tau-noise",
                 task.tau_noise,
                 "sigma of torque noise, one or per joint [N m]")
      ->delimiter(',');
  app.add_option("--encoder-counts",
                 task.encoder_counts,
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
  app.add_option("--time-gaps",
                 task.time_gaps,
                 "missed cycles: FRACTION of samples followed by a run of "
                 "MIN..MAX missed ones (FRACTION[,MIN,MAX], default 1,8)")
      ->delimiter(',')
      ->expected(1, 3);
  app.add_option("--seed", options.seed, "seed of the noise");
  app.add_option("--payload",
                 task.payload,
                 "payload YAML fixed to the flange (as identify "
                 "--export-payload writes): part of the truth")
      ->check(CLI::ExistingFile);
  app.add_option("--payload-link", task.chain.payload_link,
                 "URDF link the payload is fixed to, in its frame (default: "
                 "the flange)");
  app.add_option("--torque-constants",
                 task.torque_constants,
                 "log motor currents i1..in = tau_motor / k instead of "
                 "torques [N m/A per joint]")
      ->delimiter(',');
  ident::AddModelChoice(app, &task.chain);
  if (const int code = ident::ParseCommandLine(app, argc, argv); code >= 0) {
    return code;
  }
  if (const std::string why = ident::UsageProblem(task); !why.empty()) {
    return ident::UsageError(argv[0], why);
  }
  return ident::RunFrontEnd("simulate", [&] {
    const ident::SimulateTaskResult result =
        ident::RunSimulateTask(std::move(task));
    std::cerr << "simulate: wrote " << result.log.num_samples()
              << " samples to " << result.written[0] << " and "
              << result.written[1] << "\n";
    return 0;
  });
}
