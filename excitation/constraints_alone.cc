#include "excitation/constraints_alone.h"

#include <cmath>

namespace ident {
namespace {

bool TorquesLimited(const RobotModel& model, const ExcitationOptions& options) {
  if (!options.torque_limits || !model.parameters()) return false;
  for (const Joint& j : model.joints()) {
    if (std::isfinite(j.limits.tau_max)) return true;
  }
  return false;
}

}  // namespace

std::vector<ConstraintAlone> ConstraintsOnTheirOwn(
    const RobotModel& model,
    const ExcitationOptions& options,
    const std::function<void(const std::string&)>& trying) {
  // Each constraint with the others lifted.
  ExcitationOptions none = options;
  none.workspace = WorkspaceLimits();
  none.workspace.first_link = options.workspace.first_link;
  none.torque_limits = false;
  std::vector<std::pair<std::string, ExcitationOptions>> alone;
  if (options.workspace.floor) {
    alone.push_back({"the floor", none});
    alone.back().second.workspace.floor = options.workspace.floor;
  }
  if (options.workspace.box) {
    alone.push_back({"the box", none});
    alone.back().second.workspace.box = options.workspace.box;
  }
  if (options.workspace.self_collision) {
    alone.push_back({"self-collision", none});
    alone.back().second.workspace.self_collision =
        options.workspace.self_collision;
  }
  if (TorquesLimited(model, options)) {
    alone.push_back({"the torque limits", none});
    alone.back().second.torque_limits = true;
  }
  std::vector<ConstraintAlone> out;
  for (const auto& [name, o] : alone) {
    ConstraintAlone c;
    c.name = name;
    if (alone.size() > 1) {
      if (trying) trying(name);
      c.tried = true;
      try {
        DesignExcitation(model, o);
        c.met = true;
      } catch (const InfeasibleExcitation&) {
        c.met = false;
      }
    }
    out.push_back(c);
  }
  return out;
}

}  // namespace ident
