#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

#include "ident/estimation/base_parameters.h"
#include "ident/model/robot_model.h"

namespace ident {

/// A joint state at which to inspect a model.
struct RobotState {
  Eigen::VectorXd q, qd, qdd;
};

/// Kinematics and dynamics of a model at a state, as the JSON document of
/// `robot --json`: dh, transforms, T, pose (ZYZ, RPY), jacobian,
/// analytic_jacobian, det_J, singular_values, singular, and, when the model
/// carries parameters, M, C, G, friction, tau, qdd and the property checks.
/// @throws InputError if the state does not fit the model.
nlohmann::json InspectRobot(const RobotModel& model, const RobotState& state);

/// The human-readable view of InspectRobot's document.
std::string FormatRobotInspection(const nlohmann::json& report);

/// `robot --base --json`: rank, num_standard_parameters, base_parameters
/// ({name, combination}), identifiability and the singular-value gap.
nlohmann::json DescribeBaseParameters(const RobotModel& model,
                                      const BaseParameters& base);
std::string FormatBaseParameters(const nlohmann::json& report);

/// Matrix as a list of rows; vector as a list.
nlohmann::json ToJson(const Eigen::MatrixXd& M);
nlohmann::json ToJson(const Eigen::VectorXd& v);

}  // namespace ident
