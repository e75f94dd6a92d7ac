// robot: inspect a model's kinematics and dynamics at a state, or list its
// base parameters.
#include <iostream>

#include "cli/cli_common.h"
#include "tasks/inspect_task.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Inspect a robot model: DH table, transforms, Jacobians, M, C, G, "
      "inverse and forward dynamics at a state (--q/--qd/--qdd, default 0), "
      "or its base parameters (--base)."};
  ident::InspectTaskOptions task;
  bool json = false;
  app.add_option("model", task.model, "model YAML or URDF")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--q", task.q, "joint positions [rad or m], comma separated")
      ->delimiter(',')
      ->allow_extra_args(false);
  app.add_option("--qd", task.qd, "joint velocities")
      ->delimiter(',')
      ->allow_extra_args(false);
  app.add_option("--qdd", task.qdd, "joint accelerations")
      ->delimiter(',')
      ->allow_extra_args(false);
  app.add_flag("--base", task.base, "print the base parameters instead");
  app.add_option(
      "--seed", task.seed, "seed of the random states used for --base");
  app.add_flag("--json", json, "print JSON instead of text");
  ident::AddModelChoice(app, &task.chain);
  if (const int code = ident::ParseCommandLine(app, argc, argv); code >= 0) {
    return code;
  }
  return ident::RunFrontEnd("robot", [&] {
    const ident::InspectTaskResult result = ident::RunInspectTask(task);
    std::cout << (json ? result.json.dump(2) + "\n" : result.text);
    return 0;
  });
}
