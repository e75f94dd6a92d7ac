#pragma once

#include <string>

#include "ident/model/robot_model.h"

namespace ident {

/// The model YAML at `model_path` with its `parameters:` replaced by
/// `parameters` (links as [m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] at
/// the link frame origin, drive rows [Ia, fv, fc, fo]), every number with 17
/// significant digits so that it reads back exactly. Comments are not kept.
/// @throws InputError if the model is not a YAML file.
std::string ModelYamlWithParameters(const std::string& model_path,
                                    const DynamicParameters& parameters);

/// The URDF the model was read from (the file itself, or the `urdf:` a
/// model YAML names) with the inertials of the model's links (its chain or
/// tree, as chosen) replaced by `parameters.links` and the joints' damping
/// and friction by the viscous and Coulomb terms `drive` has (see
/// UrdfWithDynamics).
/// @throws InputError if the model is not from a URDF, or as
/// UrdfWithDynamics.
std::string UrdfWithParameters(const RobotModel& model,
                               const DynamicParameters& parameters,
                               const DriveModel& drive);

}  // namespace ident
