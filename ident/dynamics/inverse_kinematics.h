#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "ident/model/robot_model.h"

namespace ident {

/// The lecture's closed-form inverse kinematics of the planar 2-link arm:
/// \f$ c_2 = (x^2 + y^2 - a_1^2 - a_2^2) / (2 a_1 a_2) \f$,
/// \f$ \theta_2 = \mathrm{atan2}(\pm\sqrt{1 - c_2^2}, c_2) \f$,
/// \f$ \theta_1 = \mathrm{atan2}(y, x) - \mathrm{atan2}(a_2 s_2, a_1 + a_2 c_2)
/// \f$.
struct TwoLinkIkResult {
  /// False when |c2| > 1: the point lies outside the workspace
  /// |a1 - a2| <= r <= a1 + a2, and no angles are given.
  bool reachable = false;
  double c2 = 0.0;
  Eigen::Vector2d elbow_up = Eigen::Vector2d::Zero();    // s2 < 0
  Eigen::Vector2d elbow_down = Eigen::Vector2d::Zero();  // s2 > 0
};
TwoLinkIkResult TwoLinkInverseKinematics(double a1,
                                         double a2,
                                         double x,
                                         double y);

/// Which components of the end-effector pose the numeric solver matches.
enum class IkTask {
  kPose,        // position and orientation (6)
  kPosition,    // position (3)
  kPlanarPose,  // x, y and the rotation about z0 (3)
};

enum class IkMethod {
  kDampedLeastSquares,  // dq = J^T (J J^T + lambda^2 1)^-1 e
  kJacobianInverse,     // the lecture's Euler step q += J^-1 K e dt
};

struct IkOptions {
  IkTask task = IkTask::kPose;
  IkMethod method = IkMethod::kDampedLeastSquares;
  int max_iterations = 500;
  double tolerance = 1e-10;  // on the task error norm [m, rad]
  double damping = 1e-2;     // lambda of damped least squares
  double gain = 1.0;         // K * dt of the Euler step (<= 1 is stable)
  double singular_value_threshold = 1e-6;
};

struct IkResult {
  Eigen::VectorXd q;
  bool converged = false;
  /// True when the task Jacobian was singular (smallest singular value below
  /// the threshold) at the final configuration.
  bool singular = false;
  int iterations = 0;
  double error = 0.0;
  std::string message;
};

/// Numeric inverse kinematics for any chain, from the start configuration q0.
/// The result is wrapped into the joint limits only through the solution
/// found; limits are not enforced.
IkResult SolveInverseKinematics(const RobotModel& model,
                                const Eigen::Isometry3d& target,
                                const Eigen::Ref<const Eigen::VectorXd>& q0,
                                const IkOptions& options = {});

}  // namespace ident
