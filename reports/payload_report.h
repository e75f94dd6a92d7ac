#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ident/estimation/payload.h"
#include "ident/model/robot_model.h"

namespace ident {

/// The report of `identify --payload`: `payload` {mass, mass_std, com,
/// com_std, inertia, inertia_std, determined, parameters, frame}, and
/// when fitted `consistent_payload`; with the log's figures (samples,
/// method, rank, condition_number, residual_rms, relative_error).
nlohmann::json PayloadReport(const RobotModel& model,
                             const std::string& log_path,
                             const std::string& unloaded_path,
                             bool weighted,
                             const PayloadResult& result);

/// The report of `identify --known-payload-mass`: `drive_gains` (list of
/// {joint, value, std, scale, scale_std, nominal}), `base_parameters` in
/// N m units, the payload's unknown parameters, and the fit's figures.
/// `nominal` is the torque constant the log was read with per joint (1 for
/// a log of torques): value = scale * nominal.
nlohmann::json DriveGainReport(const RobotModel& model,
                               const std::string& log_path,
                               const std::string& unloaded_path,
                               bool weighted,
                               double known_mass,
                               const std::vector<double>& nominal,
                               const DriveGainResult& result);

/// A payload file (LoadPayloadFile reads it back).
std::string PayloadYaml(const RobotModel& model,
                        const Vector10d& payload,
                        const std::string& source);

/// A URDF fragment: the payload as a link on a fixed joint at the flange
/// of the model's last link, to paste into the robot's URDF.
std::string PayloadUrdf(const RobotModel& model, const Vector10d& payload);

/// A self-contained HTML page of a payload or drive-gain report.
std::string PayloadHtml(const nlohmann::json& report);

/// A few lines for the terminal.
std::string PayloadSummary(const nlohmann::json& report);

}  // namespace ident
