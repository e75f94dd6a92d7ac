#pragma once

#include <string>

#include "reports/excitation_run.h"

namespace ident {

/// A self-contained HTML page to look at a trajectory before running it:
/// q, qd, qdd and (with nominal parameters) tau per joint against their
/// limits, and the flange's path in the world frame seen from above (x-y)
/// and from the side (x-z) with the floor and the box. The samples are
/// embedded as JSON (every row up to 2000 rows, else evenly strided rows)
/// and drawn into SVG by a short script, so the page needs no network.
/// Each plot's <svg> carries its series name and axis ranges as data-*
/// attributes, so that what it draws can be read back.
std::string ExcitationPreviewHtml(const RobotModel& model,
                                  const ExcitationOptions& design,
                                  const ExcitationRun& run);

}  // namespace ident
