// excite: an excitation trajectory for a robot, or the quality of one.
// The options are bound to the task's struct; the task does the rest.
#include <iostream>

#include "cli/cli_common.h"
#include "tasks/excite_task.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Write an excitation trajectory (finite Fourier series, at rest at both "
      "ends, inside the q, qd, qdd limits) as a CSV at the controller rate "
      "and its coefficients as JSON beside it, optimised for the condition "
      "number (or log det) of the column-scaled base regressor, or random "
      "and feasible with --random."};
  ident::ExciteTaskOptions task;
  ident::ExcitationOptions& design = task.design;
  app.add_option("model", task.model, "model YAML or URDF")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("-o,--output", task.output, "trajectory CSV to write");
  app.add_option("--evaluate",
                 task.evaluate,
                 "report the condition number and limit margins of an "
                 "existing trajectory (CSV t,q,qd,qdd, or a coefficients "
                 "JSON sampled at --rate) instead")
      ->check(CLI::ExistingFile);
  app.add_option("--harmonics", task.harmonics, "harmonics per joint (>= 2)");
  app.add_option("--period", task.period, "period 2 pi / omega_f [s]");
  app.add_option("--rate", task.rate, "controller rate of the CSV [Hz]");
  app.add_option("--start",
                 task.start,
                 "start (and end) configuration q1,..,qn, at rest; default: "
                 "free (the offset q0 is optimised)")
      ->delimiter(',');
  app.add_option("--home",
                 task.home,
                 "start and end the CSV at q1,..,qn: quintic moves (at rest, "
                 "within the limits) from there to the trajectory and back")
      ->delimiter(',');
  app.add_option("--seed", task.seed, "seed of the coefficients (and restarts)");
  app.add_flag("--random",
               task.random,
               "write a random feasible trajectory, not an optimised one");
  app.add_option("--criterion", task.criterion, "cond or logdet")
      ->check(CLI::IsMember({"cond", "logdet"}));
  app.add_option("--grid",
                 design.grid,
                 "states per period on which the criterion is evaluated");
  app.add_option("--restarts", design.restarts, "optimisation restarts");
  app.add_option(
      "--iterations", design.max_iterations, "L-BFGS iterations per restart");
  app.add_option("--floor",
                 task.floor,
                 "keep the link origins (from --workspace-from-link on) and "
                 "the flange at z >= H in the world frame [m]");
  app.add_flag("--no-floor",
               task.no_floor,
               "no floor for a model from a URDF (by default its link origins "
               "past the first moving link and the flange stay above the "
               "mounting plane of its root link)");
  app.add_option("--box",
                 task.box,
                 "keep them inside xmin,ymin,zmin,xmax,ymax,zmax (world "
                 "frame) [m]")
      ->delimiter(',');
  app.add_option("--workspace-from-link",
                 design.workspace.first_link,
                 "first link frame (1-based) that --floor and --box "
                 "constrain (default 1: every link origin past the base)");
  app.add_option("--clearance",
                 design.workspace_clearance,
                 "distance kept from the floor and the box during the "
                 "design [m]");
  app.add_flag("--self-collision",
               task.self_collision,
               "keep the model's collision capsules (YAML or URDF collision "
               "geometry) of links that are not neighbours apart");
  app.add_option("--allow-pair",
                 task.allow_pair,
                 "with --self-collision: leave the pair LINK1,LINK2 out "
                 "(URDF link or joint names, 'base'); repeatable")
      ->allow_extra_args(false);
  app.add_option("--srdf",
                 task.srdf,
                 "with --self-collision: leave out the link pairs this MoveIt "
                 "SRDF disables (<disable_collisions>); default: the "
                 "robot's SRDF beside its URDF, if there is one")
      ->check(CLI::ExistingFile);
  app.add_flag("--no-srdf", task.no_srdf,
               "with --self-collision: use no SRDF, not even one found "
               "beside the URDF");
  app.add_option("--link-distance",
                 task.link_distance,
                 "with --self-collision: the smallest surface distance "
                 "allowed between two such links [m]");
  app.add_option("--torque-margin",
                 design.torque_margin,
                 "keep |tau| <= tau_max / F under the nominal parameters "
                 "(F >= 1 leaves room for their uncertainty)");
  app.add_option("--export",
                 task.exports,
                 "also write the trajectory for a controller beside the CSV: "
                 "ros2 (TRAJ.ros2.yaml, a FollowJointTrajectory goal for ros2 "
                 "action send_goal), urscript (TRAJ.script: movej to the "
                 "start, servoj at --rate); csv is the CSV itself "
                 "(repeatable)")
      ->check(CLI::IsMember({"csv", "ros2", "urscript"}));
  app.add_option("--lookahead-time",
                 task.lookahead_time,
                 "urscript: servoj's lookahead_time [s]")
      ->check(CLI::Range(0.03, 0.2));
  app.add_option("--servo-gain", task.servo_gain, "urscript: servoj's gain")
      ->check(CLI::Range(100.0, 2000.0));
  app.add_flag("--html",
               task.html,
               "also write TRAJ.html beside the CSV: a page to look at the "
               "trajectory (joints against their limits, the flange's path "
               "with the floor and the box) before running it");
  app.add_flag("--ignore-torque-limits",
               task.ignore_torque_limits,
               "do not keep the torque limits during the design");
  app.add_option("--velocity-scale",
                 task.velocity_scale,
                 "scale every joint's velocity limit by this factor (0, 1], "
                 "as MoveIt's velocity scaling")
      ->check(CLI::Range(ident::ExciteTaskOptions::kSmallestLimitScale, 1.0));
  app.add_option("--acceleration-scale",
                 task.acceleration_scale,
                 "scale every joint's acceleration limit by this factor "
                 "(0, 1], as MoveIt's acceleration scaling")
      ->check(CLI::Range(ident::ExciteTaskOptions::kSmallestLimitScale, 1.0));
  ident::AddModelChoice(app, &task.chain);
  if (const int code = ident::ParseCommandLine(app, argc, argv); code >= 0) {
    return code;
  }
  if (task.evaluate.empty() && task.output.empty()) {
    return ident::UsageError(
        argv[0], "expected -o TRAJ.csv or --evaluate TRAJ.csv, got neither");
  }
  task.given = ident::GivenOptions(app);
  return ident::RunFrontEnd("excite", [&] {
    const ident::ExciteTaskResult result =
        ident::RunExciteTask(task, [](const std::string& line) {
          std::cerr << "excite: " << line << "\n";
        });
    if (!task.evaluate.empty()) {
      std::cout << result.json.dump(2) << "\n";
      return 0;
    }
    const std::vector<std::string>& w = result.written;
    std::cerr << "excite: wrote ";
    for (size_t k = 0; k < w.size(); ++k) {
      std::cerr << (k == 0 ? "" : k + 1 == w.size() ? " and " : ", ") << w[k];
    }
    std::cerr << " (margins " << result.margins << ")\n";
    return 0;
  });
}
