// identify: base parameters, their uncertainty and a report from a log.
// The options are bound to the task's struct; the task does the rest.
#include <filesystem>
#include <iostream>
#include <utility>

#include "cli/cli_common.h"
#include "tasks/identify_task.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Identify the base parameters of a robot from a log CSV (t, q, [qd, "
      "qdd,] tau): OLS or WLS by QR, their standard deviations, the "
      "condition number, residuals per joint; writes report.json and "
      "report.html into the output folder."};
  ident::IdentifyTaskOptions task;
  ident::IdentificationOptions& options = task.estimation;
  ident::LogFormat& format = task.format;
  bool json = false;
  app.add_option("log",
                 task.logs,
                 "log CSV(s) or ROS 2 bags (a bag folder, .db3 or .mcap): "
                 "several logs (experiments) are prepared each on its own "
                 "and identified together")
      ->required()
      ->check(CLI::ExistingPath);
  app.add_option("--topic",
                 format.topic,
                 "for a ROS 2 bag: the sensor_msgs/msg/JointState topic "
                 "(default: the bag's one topic of that type)");
  app.add_option("--model", task.model, "model YAML or URDF")
      ->check(CLI::ExistingFile);
  app.add_option("-o,--output",
                 task.output,
                 "output folder (default: <log stem>_identification beside "
                 "the log)");
  app.add_option("--method",
                 task.method,
                 "ols, wls, a robust loss (huber, cauchy, tukey) fitted by "
                 "Ceres from the OLS estimate, or for closed-loop logs tls, "
                 "iv, didim (iv and didim need --reference)")
      ->check(CLI::IsMember(
          {"ols", "wls", "huber", "cauchy", "tukey", "tls", "iv", "didim"}));
  app.add_option("--std",
                 task.std_source,
                 "standard deviations of ols and wls: white (residuals taken "
                 "as uncorrelated: one pass), correlated (batch means of the "
                 "residuals' scores: a second pass), auto (correlated where "
                 "the residuals are)")
      ->check(CLI::IsMember({"auto", "white", "correlated"}));
  app.add_option("--reference",
                 task.reference,
                 "iv, didim: the trajectory CSV the controller tracked")
      ->check(CLI::ExistingFile);
  app.add_option("--nominal",
                 task.nominal,
                 "iv, didim: model whose parameters the controller's "
                 "computed torque used (default: --model's)")
      ->check(CLI::ExistingFile);
  app.add_option("--kp", task.kp, "iv, didim: the controller's PD stiffness per "
                 "joint (default as simulate --closed-loop)")->delimiter(',');
  app.add_option("--kd", task.kd, "iv, didim: its PD damping per joint")
      ->delimiter(',');
  app.add_option("--substeps",
                 task.substeps,
                 "iv, didim: RK4 steps per reference row (default: steps "
                 "of at most 2 ms)")
      ->check(ident::AboveZero());
  app.add_flag("--json", json, "also print the report on stdout");
  app.add_option("--validate",
                 task.validate,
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
                 task.savitzky_golay,
                 "derive with a Savitzky-Golay filter: WINDOW,DEGREE");
  app.add_option("--decimate",
                 options.preparation.decimation,
                 "keep every k-th sample after parallel filtering")
      ->check(ident::AboveZero());
  app.add_option(
         "--margin",
         options.preparation.margin,
         "samples dropped at each end of each segment (default: as many "
         "as the filters' transients reach)")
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
  app.add_option("--log-format",
                 task.log_format,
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
  app.add_option("--export-model",
                 task.export_model,
                 "write the model YAML with the physically consistent "
                 "parameters (implies --physically-consistent)");
  app.add_option("--friction",
                 task.friction,
                 "also fit per-joint friction curves jointly with the base "
                 "parameters: stribeck or sigmoid (Ceres)")
      ->check(CLI::IsMember({"linear", "stribeck", "sigmoid"}));
  app.add_option("--export-urdf",
                 task.export_urdf,
                 "write the model's URDF with the physically consistent "
                 "inertials (implies --physically-consistent)");
  app.add_option("--export-mjcf",
                 task.export_mjcf,
                 "write the model as MJCF (MuJoCo) with the physically "
                 "consistent inertials, armature, damping and frictionloss "
                 "(implies --physically-consistent)");
  app.add_option("--robust-scale",
                 task.robust_scale,
                 "noise scale of the robust loss, one or per joint [N m] "
                 "(default: 1.4826 MAD of the OLS residuals)")
      ->delimiter(',');
  app.add_flag("--ignore-unknown-columns",
               format.ignore_unknown_columns,
               "skip columns that match no pattern");
  app.add_flag("--payload",
               task.payload,
               "identify the payload on the flange instead of the robot, "
               "whose parameters the model gives");
  app.add_option("--payload-link", task.chain.payload_link,
                 "URDF link the payload is fixed to, in its frame (default: "
                 "the flange, the last link's tool frame)");
  app.add_option("--unloaded",
                 task.unloaded,
                 "log of the same trajectory without the payload: robot "
                 "model errors cancel (--payload), or the second log of "
                 "--known-payload-mass")
      ->check(CLI::ExistingFile);
  app.add_option("--known-payload-mass",
                 task.known_payload_mass,
                 "identify the joint drive gains (tau = k u) with the robot's "
                 "base parameters, from a log with this payload [kg] and "
                 "--unloaded");
  app.add_option("--known-payload-com",
                 task.known_payload_com,
                 "the known payload's centre of mass x,y,z in the flange "
                 "frame [m]")
      ->delimiter(',')
      ->expected(3);
  app.add_option("--export-payload",
                 task.export_payload,
                 "write the physically consistent payload: FILE.yaml (for "
                 "simulate --payload) or FILE.urdf (a link to paste)");
  app.add_option("--current-columns",
                 format.current_pattern,
                 "pattern of motor current columns (e.g. i{i}), read through "
                 "--torque-constants");
  ident::AddModelChoice(app, &task.chain);
  if (const int code = ident::ParseCommandLine(app, argc, argv); code >= 0) {
    return code;
  }
  task.given = ident::GivenOptions(app);
  // Every option acts or is refused: one with no effect here is bad usage.
  if (const std::string why = ident::UsageProblem(task); !why.empty()) {
    return ident::UsageError(argv[0], why);
  }
  if (task.output.empty()) {
    const std::filesystem::path log(task.logs.front());
    task.output = (log.parent_path() / (log.stem().string() + "_identification"))
                      .string();
  }
  return ident::RunFrontEnd("identify", [&] {
    const ident::IdentifyTaskResult result = ident::RunIdentifyTask(
        std::move(task), [](const std::string& line) {
          std::cerr << "identify: " << line << "\n";
        });
    std::cout << (json ? result.report.dump(2) + "\n"
                       : result.summary + "report: " + result.output +
                             "/report.json, " + result.output +
                             "/report.html\n");
    return 0;
  });
}
