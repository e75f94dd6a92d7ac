#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ident/estimation/identification.h"
#include "ident/model/robot_model.h"

namespace ident {

/// The report of an identification: the machine-readable truth, with the
/// keys of DESIGN.md (model, samples, method, num_standard_parameters, rank,
/// condition_number, base_parameters {name, combination, value, std,
/// std_percent}, residual_rms, relative_error) and the plot series.
/// With several logs, `log` names the first and `logs` gives each one's
/// samples, residuals, relative error and preparation; `preparation` says
/// what was done to them (filters, resampling, segments, largest gap).
nlohmann::json IdentificationReport(
    const RobotModel& model,
    const std::vector<std::string>& log_paths,
    const IdentificationResult& result,
    const std::optional<ValidationResult>& validation,
    const PreparationOptions& preparation = {});

/// A self-contained HTML page made from the report, which it embeds: the
/// numbers; the data's health (each log's clock and the stretches not
/// fitted, by reason); per joint (by name) measured against predicted
/// torque, the residual, its histogram against the noise model and its
/// autocorrelation, and the validation log's torques; the base parameters
/// as a sortable table with value, sigma, %sigma and a bar. Drawn by
/// reports/web/report_page.js, inlined: it opens offline.
std::string IdentificationHtml(const nlohmann::json& report);

/// A few lines for the terminal.
std::string IdentificationSummary(const nlohmann::json& report);

/// The base parameters the log cannot determine, as one line.
std::string UndeterminedMessage(const IdentificationResult& result);

}  // namespace ident
