#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "ident/logs/measurement_simulation.h"
#include "ident/model/robot_model.h"

namespace ident {

/// The JSON written beside a simulated log: the model, the true parameters
/// (by name), the noise and simulation settings and the seed, so that an
/// accuracy test can score an estimate against the truth.
/// Paths are written relative to the log's folder, so that a shipped log
/// and its sidecar move together (to the current folder when `log_path` is
/// empty: nothing is written).
nlohmann::json SimulationSidecar(const std::string& log_path,
                                 const std::string& model_path,
                                 const std::string& trajectory_path,
                                 const RobotModel& model,
                                 const DynamicParameters& truth,
                                 const SimulationOptions& options,
                                 const MeasurementNoise& noise,
                                 const SimulatedLog& result);

/// The sidecar's path for a log: log.csv -> log.json.
std::string SidecarPath(const std::string& log_path);

}  // namespace ident
