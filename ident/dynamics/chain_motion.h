#pragma once

#include <Eigen/Core>
#include <vector>

#include "ident/model/robot_model.h"

namespace ident {

/// Placement and spatial motion of one link, all in link frame i.
struct LinkMotion {
  Eigen::Matrix3d E;   // rotation link i -> parent: x_parent = E x_i + r
  Eigen::Vector3d r;   // origin of link i in the parent frame
  Eigen::Vector3d w;   // angular velocity
  Eigen::Vector3d v;   // velocity of the origin of frame i
  Eigen::Vector3d dw;  // angular acceleration
  Eigen::Vector3d dv;  // spatial linear acceleration (not d/dt of v)
};

/// The forward pass shared by inverse dynamics and the regressor:
/// placements, velocities and spatial accelerations of every link (each
/// from its parent's: a chain or a tree), with the base accelerating at -gravity so that gravity enters as an inertial load
/// [Featherstone 2008, sec. 5.3].
/// @pre q, qd, qdd have num_joints() entries; links has num_joints() entries.
void ComputeChainMotion(const RobotModel& model,
                        const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qd,
                        const Eigen::Ref<const Eigen::VectorXd>& qdd,
                        const Eigen::Vector3d& gravity,
                        std::vector<LinkMotion>* links);

/// Checks sizes and finiteness of a state; throws InputError naming it.
void CheckState(const RobotModel& model,
                const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& qd,
                const Eigen::Ref<const Eigen::VectorXd>& qdd);

}  // namespace ident
