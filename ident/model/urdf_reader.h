#pragma once

#include <string>

#include "ident/model/robot_model.h"

namespace ident {

/// Reads the serial chain of a URDF from `root_link` (empty: the URDF's root)
/// to `tip_link` (empty: the single leaf, when the tree does not branch).
/// Fixed joints are merged: their placement into the next moving joint (or
/// the tool frame past the last one), their links' inertia into the moving
/// link they hang from. Each moving link's inertial becomes its nominal
/// parameters. Gravity defaults to (0, 0, -9.81); no drive parameters.
/// @throws InputError naming the file and the element that is wrong.
RobotDescription ReadUrdf(const std::string& path,
                          const std::string& root_link,
                          const std::string& tip_link);

}  // namespace ident
