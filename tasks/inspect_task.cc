#include "tasks/inspect_task.h"

#include "ident/estimation/base_parameters.h"
#include "ident/model/model_file.h"
#include "ident/support/error.h"
#include "reports/robot_inspection.h"

namespace ident {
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

InspectTaskResult RunInspectTask(const InspectTaskOptions& options) {
  ModelLoadOptions load = LoadOptions(options.chain);
  const RobotModel model = LoadRobotModel(options.model, load);
  InspectTaskResult result;
  if (options.base) {
    BaseParametersOptions base_options;
    base_options.seed = options.seed;
    result.json = DescribeBaseParameters(
        model, ComputeBaseParameters(model, base_options));
    result.text = FormatBaseParameters(result.json);
    return result;
  }
  const int n = model.num_joints();
  const RobotState state{StateVector(options.q, n, "q"),
                         StateVector(options.qd, n, "qd"),
                         StateVector(options.qdd, n, "qdd")};
  try {
    result.json = InspectRobot(model, state);
  } catch (const InputError& e) {
    // The dynamics of the model's own parameters: the file says them.
    throw InputError(options.model + ": " + e.what());
  }
  result.text = FormatRobotInspection(result.json);
  return result;
}

}  // namespace ident
