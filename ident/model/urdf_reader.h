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

/// The URDF at `path` with the inertials of its chain from `root_link` to
/// `tip_link` (empty: as ReadUrdf) replaced: the child link of each moving
/// joint gets the inertial of `links` (column i, in that link's frame, as
/// ReadUrdf returns them), and the links merged into it (fixed children and
/// fixed chain links up to the next moving joint) lose theirs, so that the
/// file read back gives `links`. Everything else is as urdfdom writes it.
/// @throws InputError as ReadUrdf, or for a column count that differs from
/// the moving joints or a link that is not physically valid.
std::string UrdfWithInertials(
    const std::string& path,
    const std::string& root_link,
    const std::string& tip_link,
    const Eigen::Matrix<double, 10, Eigen::Dynamic>& links);

}  // namespace ident
