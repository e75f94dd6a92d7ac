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

/// The URDF behind a model (the file itself, or the `urdf:` a model YAML
/// names, with its `root:` and `tip:`) with the chain's inertials replaced
/// by `parameters.links` and the joints' damping and friction by the
/// viscous and Coulomb terms `drive` has (see UrdfWithDynamics).
/// @throws InputError if the model is a DH table, or as UrdfWithDynamics.
std::string UrdfWithParameters(const std::string& model_path,
                               const DynamicParameters& parameters,
                               const DriveModel& drive);

}  // namespace ident
