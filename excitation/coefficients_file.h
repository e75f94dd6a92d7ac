#pragma once

#include <string>

#include "excitation/fourier_trajectory.h"

namespace ident {

/// The coefficients JSON that `excite` writes beside its CSV: "omega_f"
/// [rad/s], "q0" (n numbers) and "a", "b" (n rows of L numbers each); other
/// fields are ignored.
/// @throws InputError naming the file and the field for a missing, mistyped,
/// wrongly sized or non-finite entry, or when `num_joints` differs.
FourierTrajectory ReadFourierCoefficients(const std::string& path,
                                          int num_joints);

}  // namespace ident
