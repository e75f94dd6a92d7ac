#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "ident/model/robot_model.h"
#include "ident/model/rotations.h"

namespace ident {

/// Poses of all frames at a configuration.
struct ForwardKinematicsResult {
  /// H_{i-1}^i, i = 1..n (index i-1); in a tree, link i in its parent's
  /// frame.
  std::vector<Eigen::Isometry3d> joint_transforms;
  /// T_0^i, i = 1..n (index i-1): link frame i in the base frame.
  std::vector<Eigen::Isometry3d> link_poses;
  /// Joint axis i (unit) and a point on it, in the base frame.
  std::vector<Eigen::Vector3d> axes;
  std::vector<Eigen::Vector3d> axis_points;
  /// Base to end effector: T_0^n * tool (in a tree, the last joint's link
  /// carries the tool).
  Eigen::Isometry3d end_effector = Eigen::Isometry3d::Identity();
};

/// Forward kinematics of every frame.
/// @param[in] q joint positions [rad or m] (size num_joints())
/// @throws InputError if q has the wrong size or is not finite.
ForwardKinematicsResult ForwardKinematics(
    const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q);

/// Geometric Jacobian J (6 x n) of the end effector in the base frame,
/// rows [linear velocity; angular velocity]: column i is
/// [z_i x (p_e - p_i); z_i] for a revolute joint and [z_i; 0] for a prismatic
/// one.
Eigen::MatrixXd GeometricJacobian(const RobotModel& model,
                                  const Eigen::Ref<const Eigen::VectorXd>& q);

/// Geometric Jacobian of the origin of link frame `link` (0-based) in the
/// base frame; columns of joints that do not carry `link` are zero.
Eigen::MatrixXd LinkJacobian(const ForwardKinematicsResult& fk,
                             const RobotModel& model,
                             int link,
                             const Eigen::Vector3d& point_in_base);

/// The rows of the geometric Jacobian that describe the chain's task space:
/// for a planar arm (all joints revolute about parallel axes u) the in-plane
/// velocity and, from three joints on, the rotation rate about u (the
/// lecture's 2x2 and 3x3 Jacobians, whose determinant vanishes at
/// singularities); otherwise the position rows for up to three joints and
/// all six rows from four on.
struct TaskJacobian {
  Eigen::MatrixXd J;
  std::string
      space;  // "planar (x, y)", "planar (x, y, phi)", "position", "pose"
};
TaskJacobian TaskSpaceJacobian(const RobotModel& model,
                               const ForwardKinematicsResult& fk,
                               const Eigen::MatrixXd& J);

enum class EulerConvention { kZyz, kRpy };

/// Analytic Jacobian and the matrix relating it to the geometric one.
struct AnalyticJacobianResult {
  Eigen::MatrixXd J_A;              // 6 x n: [p_dot; phi_dot] per qd
  Eigen::Matrix<double, 6, 6> T_A;  // J = T_A(phi) J_A, T_A = diag(1, T(phi))
  EulerAngles phi;                  // orientation of the end effector
  /// False at a representation singularity (det T(phi) = 0), where J_A does
  /// not exist; J_A is then left at zero.
  bool valid = false;
};

/// J_A = T_A(phi)^-1 J for the given Euler convention.
AnalyticJacobianResult AnalyticJacobian(
    const RobotModel& model,
    const Eigen::Ref<const Eigen::VectorXd>& q,
    EulerConvention convention);

}  // namespace ident
