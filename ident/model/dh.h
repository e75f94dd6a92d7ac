#pragma once

#include <string>

#include "ident/model/robot_model.h"

namespace ident {

/// The joint that a DH row describes, in the one internal representation:
/// placement * Motion(z, q + offset) * link_offset, where the offset is theta
/// (revolute) or d (prismatic) of the row.
Joint JointFromDh(DhConvention convention,
                  JointType type,
                  const DhRow& row,
                  const std::string& name);

/// H_{i-1}^i of one DH row at joint value q (seed formula, standard or
/// modified), written out directly; used to display tables and to check the
/// internal chain against the textbook product.
Eigen::Matrix4d DhTransform(DhConvention convention,
                            JointType type,
                            const DhRow& row,
                            double q);

}  // namespace ident
