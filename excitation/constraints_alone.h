#pragma once

#include <functional>
#include <string>
#include <vector>

#include "excitation/excitation_design.h"
#include "ident/model/robot_model.h"

namespace ident {

/// A constraint of a design beyond the joint limits, tried on its own.
struct ConstraintAlone {
  std::string name;  // "the floor", "the box", "self-collision", "the torque limits"
  bool met = false;  // a design with the joint limits and it alone ends inside
  bool tried = false;  // false: it was the design's only one, which failed
};

/// For each constraint `options` keeps beyond the joint limits (floor,
/// box, self-collision, torque limits): whether a design with it alone
/// (and the joint limits) ends inside, after a design with all of them did
/// not. A design's only constraint is not tried again. `trying` is told
/// the name of each before its design.
std::vector<ConstraintAlone> ConstraintsOnTheirOwn(
    const RobotModel& model,
    const ExcitationOptions& options,
    const std::function<void(const std::string&)>& trying = {});

}  // namespace ident
