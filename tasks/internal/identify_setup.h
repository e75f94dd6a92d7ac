#pragma once

// What every path of identify (robot, payload and gains, closed loop) sets
// up the same way: the model, the log format, the output folder, the
// checks of the outputs against the inputs.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ident/model/robot_model.h"
#include "ident/support/error.h"
#include "ident/support/internal/atomic_file.h"
#include "tasks/identify_task.h"

namespace ident {
namespace internal {

/// The model the options name, or model.yaml beside the log, or the model
/// its simulation sidecar (log.json) names.
/// @throws InputError when there is none.
std::string FindModel(const std::string& given, const std::string& log_path);

/// The model (`loaded`, or the one FindModel names, loaded) with the
/// options completed for it: the log format's preset or file applied under
/// the options given, the Savitzky-Golay window parsed.
struct IdentifySetup {
  std::string model_path;
  RobotModel model;
};
IdentifySetup SetUpIdentify(IdentifyTaskOptions* options,
                            const RobotModel* loaded);

/// Writes the report folder (unless no output is asked) and the files
/// together, as one commit.
void CommitReport(const std::string& output_folder,
                  const nlohmann::json& report,
                  const std::string& html,
                  const std::vector<AtomicFileWriter*>& files);

/// Refuses outputs (the report folder's files, the exports) that are
/// inputs, and an output folder that is a file.
void CheckOutputs(const std::string& output_folder,
                  const std::vector<std::string>& exports,
                  const std::vector<std::string>& inputs);

/// The errors of an estimate name the log they come from.
template <typename Fit>
auto WithLogPath(const std::string& log_path, const Fit& fit) {
  try {
    return fit();
  } catch (const InputError& e) {
    ThrowInputError(log_path + ": " + e.what());
  }
}

/// The closed-loop and the payload or gains paths of RunIdentifyTask.
IdentifyTaskResult RunClosedLoopIdentify(const IdentifyTaskOptions& options,
                                         const IdentifySetup& setup);
IdentifyTaskResult RunPayloadIdentify(const IdentifyTaskOptions& options,
                                      const IdentifySetup& setup);

}  // namespace internal
}  // namespace ident
