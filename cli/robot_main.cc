// robot: inspect a model's kinematics and dynamics at a state, or list its
// base parameters.
#include <iostream>

#include "cli/cli_common.h"
#include "ident/model/model_file.h"
#include "reports/robot_inspection.h"

namespace {

Eigen::VectorXd StateVector(const std::vector<double>& values,
                            int n,
                            const char* name) {
  if (values.empty()) return Eigen::VectorXd::Zero(n);
  IDENT_THROW_UNLESS(static_cast<int>(values.size()) == n,
                     "--",
                     name,
                     ": expected ",
                     n,
                     " values, got ",
                     values.size());
  return Eigen::Map<const Eigen::VectorXd>(values.data(), n);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Inspect a robot model: DH table, transforms, Jacobians, M, C, G, "
      "inverse and forward dynamics at a state (--q/--qd/--qdd, default 0), "
      "or its base parameters (--base)."};
  std::string model_path;
  std::vector<double> q, qd, qdd;
  bool json = false, base = false;
  ident::ModelLoadOptions load;
  ident::BaseParametersOptions base_options;
  app.add_option("model", model_path, "model YAML or URDF")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--q", q, "joint positions [rad or m], comma separated")
      ->delimiter(',')
      ->allow_extra_args(false);
  app.add_option("--qd", qd, "joint velocities")
      ->delimiter(',')
      ->allow_extra_args(false);
  app.add_option("--qdd", qdd, "joint accelerations")
      ->delimiter(',')
      ->allow_extra_args(false);
  app.add_flag("--base", base, "print the base parameters instead");
  app.add_option(
      "--seed", base_options.seed, "seed of the random states used for --base");
  app.add_flag("--json", json, "print JSON instead of text");
  app.add_option("--root", load.root_link, "URDF root link");
  app.add_option("--tip", load.tip_link, "URDF tip link");
  if (const int code = ident::ParseCommandLine(app, argc, argv); code >= 0) {
    return code;
  }
  return ident::RunFrontEnd("robot", [&] {
    const ident::RobotModel model = ident::LoadRobotModel(model_path, load);
    if (base) {
      const nlohmann::json r = ident::DescribeBaseParameters(
          model, ident::ComputeBaseParameters(model, base_options));
      std::cout << (json ? r.dump(2) + "\n" : ident::FormatBaseParameters(r));
      return 0;
    }
    const int n = model.num_joints();
    const ident::RobotState state{StateVector(q, n, "q"),
                                  StateVector(qd, n, "qd"),
                                  StateVector(qdd, n, "qdd")};
    const nlohmann::json r = ident::InspectRobot(model, state);
    std::cout << (json ? r.dump(2) + "\n" : ident::FormatRobotInspection(r));
    return 0;
  });
}
