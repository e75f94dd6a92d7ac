#pragma once

#include <string>

#include "ident/model/robot_model.h"

namespace ident {

/// The model with `parameters` as an MJCF file that MuJoCo loads as it is.
///
/// For a model read from an MJCF (model.mjcf() not empty): that file, with
/// only these values changed: each chain body's <inertial> (the link's
/// parameters less those of the bodies merged into it, which keep theirs),
/// and the chain joints' armature, damping and frictionloss for the drive
/// terms the model has; relative asset folders are made absolute so that
/// the file can be written anywhere.
///
/// For any other model (DH, URDF): a new file of nested bodies at the link
/// frames, hinge and slide joints with their ranges, armature, damping and
/// frictionloss, inertials (mass, centre of mass, full inertia), the
/// collision capsules as geoms, a site at the tool frame, a motor per joint
/// limited to its torque limit, and the gravity.
///
/// Torque offsets fo, which MJCF cannot hold, are listed in a comment.
/// @throws InputError for a transmission that couples joints, a link that
/// is not physically valid with a positive mass, a negative drive term, an
/// MJCF with <include>.
std::string MjcfWithParameters(const RobotModel& model,
                               const DynamicParameters& parameters);

/// What MjcfWithParameters can refuse before any parameters exist (a
/// coupled transmission, an MJCF with <include>), so that a fit is not run
/// for an export that cannot be written.
/// @throws InputError as MjcfWithParameters.
void CheckMjcfExport(const RobotModel& model);

}  // namespace ident
