#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "tasks/model_choice.h"
#include <vector>

#include "ident/estimation/base_parameters.h"

namespace ident {

/// Everything `robot` is asked, one field per option of the CLI (its name
/// in snake_case, its default).
struct InspectTaskOptions {
  std::string model;                // YAML or URDF
  std::vector<double> q, qd, qdd;   // the state; empty: zero
  bool base = false;                // the base parameters instead
  std::uint32_t seed = BaseParametersOptions{}.seed;  // of its random states
  ModelChoice chain;  // --root, --tip, --hold, --package-path
  std::set<std::string> given;      // the options given, by their CLI names
};

/// What `robot` prints: `json` (its --json) and `text`.
struct InspectTaskResult {
  nlohmann::json json;
  std::string text;
};

/// Kinematics and dynamics of the model at the state, or its base
/// parameters.
/// @throws InputError naming the file or the option and what was wrong.
InspectTaskResult RunInspectTask(const InspectTaskOptions& options);

}  // namespace ident
