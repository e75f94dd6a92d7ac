#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ident/model/robot_model.h"

namespace ident {

/// The URDF at `path` with the inertials of the model's moving `joints`
/// (a chain's or a tree's, by name, in model order) replaced: the child
/// link of joint i gets the inertial of `links` column i (in that link's
/// frame, as ReadUrdf returns them), and the links fixed to it (up to the
/// next moving joints) lose theirs, so that the file read back gives
/// `links`, plus the held branches (fingers), which keep theirs
/// (RobotDescription::kept_in_file).
/// Everything else is as urdfdom writes it.
/// @throws InputError as ReadUrdf, or for a column count that differs from
/// the moving joints or a link that is not physically valid.
std::string UrdfWithInertials(
    const std::string& path,
    const std::vector<std::string>& joints,
    const Eigen::Matrix<double, 10, Eigen::Dynamic>& links);

/// As UrdfWithInertials, and each chain joint's <dynamics> damping and
/// friction set to the viscous and Coulomb terms of `parameters` that
/// `drive` has (the others as the file gives them); rotor inertias and
/// offsets, which URDF cannot hold, are listed in a comment.
/// @throws InputError as UrdfWithInertials, or for a negative damping or
/// friction.
std::string UrdfWithDynamics(const std::string& path,
                             const std::vector<std::string>& joints,
                             const DynamicParameters& parameters,
                             const DriveModel& drive);

}  // namespace ident
