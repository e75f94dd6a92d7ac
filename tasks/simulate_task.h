#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "tasks/model_choice.h"
#include <vector>

#include "ident/logs/measurement_simulation.h"
#include "tasks/identify_task.h"

namespace ident {

/// Everything `simulate` is asked, one field per option of the CLI (its
/// name in snake_case, its default).
struct SimulateTaskOptions {
  std::string model;       // YAML or URDF with the true parameters
  ModelChoice chain;  // --root, --tip, --hold, --package-path
  std::string trajectory;  // CSV t, q, qd, qdd
  std::string output;      // log CSV (sidecar JSON beside it); "": none
  /// --closed-loop, --substeps, --log-every, --positions-only,
  /// --time-jitter, --seed (and --time-gaps, --nominal, --kp, --kd, set
  /// from the fields below).
  SimulationOptions simulation;
  MeasurementNoise noise;  // --outliers, --outlier-size
  std::string nominal;     // the controller's model (closed loop)
  std::vector<double> kp, kd;
  std::vector<double> q_noise, tau_noise, encoder_counts;  // one or per joint
  std::vector<double> time_gaps;  // FRACTION[,MIN,MAX]
  std::string payload;            // payload YAML on the flange
  std::vector<double> torque_constants;  // log currents instead of torques
  std::set<std::string> given;  // the options given, by their CLI names
};

/// The reason the options cannot be run as given, or "".
std::string UsageProblem(const SimulateTaskOptions& options);

/// What a run of simulate gives.
struct SimulateTaskResult {
  JointLog log;             // as written (currents where asked)
  nlohmann::json sidecar;   // the truth, the options, the seed
  std::vector<std::string> written;
};

/// Simulates the log a robot would record along the trajectory and writes
/// it with its sidecar as one commit.
/// @pre UsageProblem(options) is "".
/// @throws InputError naming the file and what was wrong.
SimulateTaskResult RunSimulateTask(SimulateTaskOptions options);

}  // namespace ident
