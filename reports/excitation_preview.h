#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "excitation/excitation_design.h"
#include "ident/logs/log_reader.h"
#include "ident/model/robot_model.h"

namespace ident {

/// A self-contained HTML page to look at a trajectory before running it:
/// q, qd, qdd and (with nominal parameters) tau per joint against their
/// limits, and the flange's path in the world frame seen from above (x-y)
/// and from the side (x-z) with the floor and the box. The samples are
/// embedded as JSON (every row up to 2000 rows, else evenly strided rows)
/// and drawn into SVG by a short script, so the page needs no network.
/// Each plot's <svg> carries its series name and axis ranges as data-*
/// attributes, so that what it draws can be read back. `samples` are the
/// CSV's rows, `excitation` the JSON excite writes beside them (its period,
/// rate and dense-grid margins are shown).
std::string ExcitationPreviewHtml(const RobotModel& model,
                                  const ExcitationOptions& design,
                                  const JointLog& samples,
                                  const nlohmann::json& excitation);

}  // namespace ident
