#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "excitation/excitation_design.h"
#include "ident/logs/log_reader.h"
#include "ident/model/robot_model.h"

namespace ident {

/// A self-contained HTML page to look at a trajectory before running it:
/// its numbers (period, rate, conditioning, each constraint's margin); the
/// arm in 3D along it (PreviewSceneData, drawn by three.js: play, slider,
/// orbit, the closest pair, names on hover); q, qd, qdd and (with nominal
/// parameters) tau per joint against their limits; each path seen from
/// above and from the side with the floor and the box; with self-collision
/// the closest link pairs' distances. The samples are embedded as JSON
/// (every row up to 2000 rows, else evenly strided rows) and drawn by the
/// inlined scripts of reports/web, so the page needs no network. Each
/// plot's <svg> carries its series name, axis ranges and ticks as data-*
/// attributes, so that what it draws can be read back. `samples` are the
/// CSV's rows, `excitation` the JSON excite writes beside them.
std::string ExcitationPreviewHtml(const RobotModel& model,
                                  const ExcitationOptions& design,
                                  const JointLog& samples,
                                  const nlohmann::json& excitation);

}  // namespace ident
