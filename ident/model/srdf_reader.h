#pragma once

#include <string>
#include <utility>
#include <vector>

namespace ident {

/// The link pairs a MoveIt SRDF tells planners never to check
/// (`<disable_collisions link1="a" link2="b" reason="..."/>`), in order.
/// @throws InputError naming the file (and the element) for a file that is
/// not an SRDF or a pair without both links.
std::vector<std::pair<std::string, std::string>> ReadSrdfDisabledPairs(
    const std::string& path);

/// The SRDF of the robot named `robot_name` beside its URDF, as
/// description and MoveIt packages place it: *.srdf in the URDF's folder,
/// its parent, or the parent's srdf/ or config/ folders, whose <robot
/// name> is the URDF's (the first by path when several are). Empty when
/// none is.
std::string FindSrdfBeside(const std::string& urdf_path,
                           const std::string& robot_name);

}  // namespace ident
